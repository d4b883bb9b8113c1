// Contact history of each atom, keyed by the partner's atom ID (internal fix PDEM/CONTACTS).
//
// Created by pair pdem/hertz/mindlin only when a deck asks for an effect that needs history
// (friction, rolling). Each atom keeps its own record of every partner it touches, with that
// contact's history values (i's view; the partner keeps the mirror image). Records migrate with
// atoms and go into restart files.
//
// The records of all atoms lie in one pool, each atom's contacts contiguous: a sphere among PD
// points touches hundreds of them while a point touches a few, so a per-atom array as wide as the
// widest record would give every point the sphere's width (256 contacts: 7 kB per atom, read at
// every step; doc/performance.md section 7.4). The pair style rewrites the records of every atom
// at each step into a second pool (begin_rewrite / rewrite / end_rewrite), which also drops the
// space of records that moved away.
#ifndef PDEM_FIX_CONTACTS_H
#define PDEM_FIX_CONTACTS_H

#include "common/fix_peratom_records.h"

#include <vector>

namespace PDEM {

class FixContacts : public FixPerAtomRecords {
 public:
  FixContacts(LAMMPS_NS::LAMMPS *, int, char **);
  ~FixContacts() override;

  // Number of doubles per contact; set by the pair style before the first run.
  void set_values_per_contact(int n);
  int values_per_contact() const { return nvalues; }

  // History of atom i with partner `tag`, or nullptr, for partners asked in the order of i's
  // records (the pair style writes them in the order of its candidate list, which lasts until the
  // next re-neighbouring): `next` is the record after the last one found, so that a walk through
  // the candidates reads each record once instead of searching i's records for every partner; a
  // partner elsewhere is searched for.
  double *find_from(int i, LAMMPS_NS::tagint tag, int &next)
  {
    double *r = records_of(i);
    if (next < ncontact[i] && partner_of(r + next * stride()) == tag) return r + (next++) * stride() + 1;
    for (int k = 0; k < ncontact[i]; k++)
      if (partner_of(r + k * stride()) == tag) {
        next = k + 1;
        return r + k * stride() + 1;
      }
    return nullptr;
  }

  // The per-step rewrite: between begin_rewrite() and end_rewrite(), start_records(i) gives local
  // atom i an empty record anew and add_record(i, ...) appends a contact to it (the partner and
  // values_per_contact() values), straight into the pool being written; atoms not started keep
  // theirs. Records read in between (find_from) are the old ones.
  void begin_rewrite();
  void start_records(int i)
  {
    next_first[i] = static_cast<LAMMPS_NS::bigint>(next_pool.size());
    next_ncontact[i] = 0;
  }
  void add_record(int i, LAMMPS_NS::tagint partner, const double *values)
  {
    next_pool.push_back(LAMMPS_NS::ubuf(partner).d);
    next_pool.insert(next_pool.end(), values, values + nvalues);
    next_ncontact[i]++;
  }
  void end_rewrite();

  // No per-step work; at re-neighbourings it bounds the exchange buffer by the widest record of any
  // rank, at a run's end it prints the plugin's section timers when they are on.
  int setmask() override;
  void pre_exchange() override;
  void setup_pre_exchange() override { pre_exchange(); }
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

 private:
  int nvalues = 0, nmax_local = 0;
  int stride() const { return 1 + nvalues; }    // a record: the partner's ID (as bits), then its values
  static LAMMPS_NS::tagint partner_of(const double *record)
  {
    return static_cast<LAMMPS_NS::tagint>(LAMMPS_NS::ubuf(record[0]).i);
  }
  double *records_of(int i) { return pool.data() + first[i]; }
  // Appends atom i's records (from buf, in the exchange layout) to the pool.
  int append(int i, const double *buf);
  void update_maxexchange(int most_contacts);
  int most_contacts_here() const;    // the widest record of this rank's atoms
  int *ncontact = nullptr;                 // per atom
  LAMMPS_NS::bigint *first = nullptr;      // per atom: where its records start in the pool
  std::vector<double> pool, next_pool;     // the records; the pool being rewritten
  std::vector<LAMMPS_NS::bigint> next_first;    // per local atom during a rewrite, -1: not rewritten
  std::vector<int> next_ncontact;               // per local atom during a rewrite
  double **last_force = nullptr;    // nmax x 7, or nullptr
  int last_force_values() const { return last_force ? 7 : 0; }
};

}    // namespace PDEM

#endif
