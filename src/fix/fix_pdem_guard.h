// fix ID group pdem/guard N: every N steps stop the run with an error naming the atom, the
// quantity and the step when a position, velocity or force is not finite. Doc: doc/fix_pdem_guard.md.
#ifndef PDEM_FIX_GUARD_H
#define PDEM_FIX_GUARD_H

#include "fix.h"
#include "update.h"

namespace PDEM {

class FixGuard : public LAMMPS_NS::Fix {
 public:
  FixGuard(LAMMPS_NS::LAMMPS *, int, char **);
  int setmask() override;
  void setup(int) override { check(); }
  // After the integrators moved atoms (before LAMMPS's own re-neighbouring checks) and at the end
  // of the step (forces of this step).
  void post_integrate() override
  {
    if (update->ntimestep % nevery == 0) check();
  }
  void end_of_step() override { check(); }

 private:
  void check();
};

}    // namespace PDEM

#endif
