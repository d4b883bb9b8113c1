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

  int *ncontact = nullptr;
  LAMMPS_NS::tagint **partner = nullptr;
  double **values = nullptr;    // ncontact[i] * nvalues doubles per atom
  int width = 0;                // contacts per atom the arrays can hold

 private:
  int nvalues = 0, nmax_local = 0;
  void reallocate(int new_width, int new_nvalues);
};

}    // namespace PDEM

#endif
