// Contact history of each atom, keyed by the partner's atom ID (internal fix PDEM/CONTACTS).
//
// Created by pair pdem/hertz/mindlin only when a deck asks for an effect that needs history
// (friction, rolling). Each atom keeps its own record of every partner it touches, with that
// contact's history values (i's view; the partner keeps the mirror image). Records migrate with
// atoms and go into restart files; their width grows on demand.
#ifndef PDEM_FIX_CONTACTS_H
#define PDEM_FIX_CONTACTS_H

#include "common/fix_peratom_records.h"

namespace PDEM {

class FixContacts : public FixPerAtomRecords {
 public:
  FixContacts(LAMMPS_NS::LAMMPS *, int, char **);
  ~FixContacts() override;

  // Number of doubles per contact; set by the pair style before the first run.
  void set_values_per_contact(int n);
  int values_per_contact() const { return nvalues; }
  // Makes room for `n` contacts per atom (rarely: widths only grow).
  void ensure_width(int n);

  // History of atom i with partner `tag`, or nullptr.
  double *find(int i, LAMMPS_NS::tagint tag) const
  {
    for (int k = 0; k < ncontact[i]; k++)
      if (partner[i][k] == tag) return &values[i][k * nvalues];
    return nullptr;
  }

  // No per-step work; at a run's end it prints the plugin's section timers when they are on.
  int setmask() override;
  void post_run() override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;

  // The pair style's force and torque on each atom at its last force evaluation, when it keeps them
  // (damped contacts): the set-up after read_restart uses them in place of a force recomputed with
  // full-step velocities, so that the continued run repeats the straight one. Per atom: the step
  // the values belong to (as a double), then F (3) and T (3).
  void keep_last_force(bool keep);
  bool keeps_last_force() const { return last_force != nullptr; }
  void add_last_force(int i, LAMMPS_NS::bigint step, const double F[3], const double T[3])
  {
    double *r = last_force[i];
    if (r[0] != static_cast<double>(step)) {
      r[0] = static_cast<double>(step);
      for (int k = 1; k < 7; k++) r[k] = 0.0;
    }
    for (int k = 0; k < 3; k++) r[1 + k] += F[k], r[4 + k] += T[k];
  }
  const double *last_force_of(int i, LAMMPS_NS::bigint step) const
  {
    return last_force && last_force[i][0] == static_cast<double>(step) ? last_force[i] + 1 : nullptr;
  }
  bool read_from_restart = false;    // set when a restart file filled the records; the pair clears it

  int *ncontact = nullptr;
  LAMMPS_NS::tagint **partner = nullptr;
  double **values = nullptr;    // ncontact[i] * nvalues doubles per atom
  int width = 0;                // contacts per atom the arrays can hold

 private:
  int nvalues = 0, nmax_local = 0;
  double **last_force = nullptr;    // nmax x 7, or nullptr
  int last_force_values() const { return last_force ? 7 : 0; }
  void reallocate(int new_width, int new_nvalues);
};

}    // namespace PDEM

#endif
