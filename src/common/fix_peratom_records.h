// Base of PDEM's internal per-atom storage fixes (bond families, contact history): variable-length
// records per atom that migrate with atoms and go into restart files. A derived fix packs one
// atom's record in pack_exchange()/unpack_exchange(); this base reuses them for restarts.
#ifndef PDEM_FIX_PERATOM_RECORDS_H
#define PDEM_FIX_PERATOM_RECORDS_H

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix.h"

#include "common/global_restart.h"

#include <cstdio>

namespace PDEM {

class FixPerAtomRecords : public LAMMPS_NS::Fix {
 public:
  FixPerAtomRecords(LAMMPS_NS::LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
  {
    if (narg != 3) error->all(FLERR, "Illegal fix {} command: it takes no arguments", style);
    restart_global = 1;
    restart_peratom = 1;
    create_attribute = 1;       // atoms created later start with an empty record
    maxexchange_dynamic = 1;    // record sizes are known only once the run has started
    atom->add_callback(LAMMPS_NS::Atom::GROW);
    atom->add_callback(LAMMPS_NS::Atom::RESTART);
  }
  ~FixPerAtomRecords() override
  {
    atom->delete_callback(id, LAMMPS_NS::Atom::GROW);
    atom->delete_callback(id, LAMMPS_NS::Atom::RESTART);
  }
  int setmask() override { return 0; }    // storage only: no per-step work

  // LAMMPS per-atom restart layout: a count of all values of this fix, then the record.
  int pack_restart(int i, double *buf) override
  {
    const int m = pack_exchange(i, buf + 1);
    buf[0] = m + 1;
    return m + 1;
  }
  void unpack_restart(int nlocal, int nth) override
  {
    double **extra = atom->extra;
    int m = 0;
    for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
    const int stored = static_cast<int>(extra[nlocal][m]);
    // A record of another length was written by a PDEM with another layout (e.g. before the
    // alpha raise was stored): reading on would shift every value after the difference.
    const int read = 1 + unpack_exchange(nlocal, &extra[nlocal][m + 1]);
    if (read != stored)
      error->one(FLERR, "fix {}: a restart record of {} values where this PDEM version reads {}: the restart "
                        "file was written by another version of PDEM and cannot be continued", style, stored, read);
  }

 protected:
  // Global restart state: n doubles (common/global_restart.h).
  void write_global(FILE *fp, const double *values, int n) const { write_global_restart(comm->me, fp, values, n); }
};

}    // namespace PDEM

#endif
