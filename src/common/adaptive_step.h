// Whether fix pdem/adapt limits the time step by one of its criteria ("pd" or "contact"), asked
// through Fix::extract so that the pair styles need not know the fix's class. The pair styles warn
// about a step too large for their bonds or contacts only when no fix limits it.
#ifndef PDEM_COMMON_ADAPTIVE_STEP_H
#define PDEM_COMMON_ADAPTIVE_STEP_H

#include "fix.h"
#include "modify.h"

namespace PDEM {

// A fixed step this many times above a style's own limit cannot be meant (a typo such as 1e300, a
// unit mix-up): the styles stop with an error naming the timestep instead of warning and letting
// the first steps end in "Non-numeric atom coords".
constexpr double absurd_step_factor = 1e3;

inline bool adaptive_step_limits(LAMMPS_NS::Modify *modify, const char *criterion)
{
  for (LAMMPS_NS::Fix *fix : modify->get_fix_by_style("^pdem/adapt$")) {
    int dim = 0;
    const auto *value = static_cast<const double *>(fix->extract(criterion, dim));
    if (value && *value > 0.0) return true;
  }
  return false;
}

}    // namespace PDEM

#endif
