// Contact geometry of a sphere against a rigid wall (fix pdem/wall), header-only: the plane and
// the inside of a cylinder, in the conventions of laws/hertz_mindlin.h (n from the wall to the
// sphere's centre, D the overlap, a_i the lever arm to the contact point). The wall is flat at the
// contact: R* = r and m* = m (the curvature of a cylinder is neglected, as in stock LAMMPS
// fix wall/gran; its contact is elliptical for r/R_c not small). Tests: unittest/laws/test_wall_geometry.cpp.
#pragma once

#include "laws/hertz_mindlin.h"

#include <cmath>

namespace PDEM {
namespace laws {

// How a sphere stands against a wall. CROSSED: its centre lies on or beyond the wall's surface,
// where no contact normal exists (the step let it pass, or the wall was placed through atoms).
enum class WallContact { APART, TOUCHING, CROSSED };

inline WallContact finish_wall_geometry(double distance, double r, ContactGeometry &g)
{
  g.dist = distance;
  if (!(distance > 0.0)) return WallContact::CROSSED;
  g.D = r - distance;
  if (!(g.D > 0.0)) return WallContact::APART;
  g.a_i = r - 0.5 * g.D;
  g.a_j = 0.0;
  return WallContact::TOUCHING;
}

// A plane normal to axis `axis` (0, 1, 2) at coordinate `at`; the body lies on side `side`: +1
// above it (a floor, a `lo` wall), −1 below it (a ceiling, a `hi` wall).
inline WallContact plane_wall_geometry(const double x[3], double r, int axis, double at, int side, ContactGeometry &g)
{
  g.n[0] = g.n[1] = g.n[2] = 0.0;
  g.n[axis] = side;
  return finish_wall_geometry(side * (x[axis] - at), r, g);
}

// The inside of a cylinder of radius R_c about the z axis through (cx, cy).
inline WallContact zcylinder_wall_geometry(const double x[3], double r, double cx, double cy, double R_c,
                                           ContactGeometry &g)
{
  const double dx = x[0] - cx, dy = x[1] - cy;
  const double rho = std::sqrt(dx * dx + dy * dy);
  g.n[2] = 0.0;
  if (rho > 0.0) {
    g.n[0] = -dx / rho;
    g.n[1] = -dy / rho;
  } else {
    g.n[0] = g.n[1] = 0.0;
    // On the axis every direction is the normal: touching the wall there needs r > R_c.
    if (r > R_c) return WallContact::CROSSED;
  }
  return finish_wall_geometry(R_c - rho, r, g);
}

}  // namespace laws
}  // namespace PDEM
