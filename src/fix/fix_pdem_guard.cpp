#include "fix/fix_pdem_guard.h"

#include "common/parse.h"

#include "atom.h"
#include "error.h"
#include "update.h"

#include <cmath>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace PDEM {

FixGuard::FixGuard(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  nevery = narg == 4 ? positive_int(arg[3]) : 0;
  if (nevery < 1)
    error->all(FLERR, "Illegal fix pdem/guard command: expected 'fix ID group pdem/guard N' with N a positive "
                      "integer (check every N steps)");
}

int FixGuard::setmask() { return POST_INTEGRATE | END_OF_STEP; }

void FixGuard::check()
{
  // Cheap: 9 comparisons per atom every N steps. The first bad value stops the run where it arose.
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    for (const auto &[what, a] : {std::pair<const char *, double **>{"position", x}, {"velocity", v}, {"force", f}})
      for (int k = 0; k < 3; k++)
        if (!std::isfinite(a[i][k]))
          error->one(FLERR, "fix pdem/guard: step {}: atom {} has a non-finite {} ({} component {}); the run "
                            "became unstable (time step too large for the stiffest bond or contact?)",
                     update->ntimestep, atom->tag[i], what, a[i][k], "xyz"[k]);
  }
}

}    // namespace PDEM
