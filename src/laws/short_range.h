// Short-range repulsive force between PD points (the "PD-SRRFM" baseline of Walayat et al. 2023,
// Table 1; the contact force of stock LAMMPS peri styles after Silling's EMU theory manual), header-only.
//
// Two points closer than a short-range distance d repel each other along their line of centres
// like a linear spring, with no damping and no friction:
//   F = k V_i V_j (d − r)  for r < d, else 0          (N; k in N/m^7)
//   U = ½ k V_i V_j (d − r)²                          (its potential)
//   d = min(a |x0_i − x0_j|, b l)                     (a = 0.9, b = 1.35, l the lattice spacing)
// The distance rule keeps neighbours of one body repelling only when pressed to 0.9 of their
// reference distance, and points of different bodies at 1.35 spacings. The stock stiffness is
// k = 15 c / delta with c the PMB micromodulus and delta the horizon (EMU's factor 15). In force
// per unit volume of i, F / V_i = 15 c (d − r) V_j / delta, stock peri/pmb's expression.
// Tests: unittest/laws/test_short_range.cpp.
#pragma once

#include <algorithm>

namespace PDEM {
namespace laws {

struct ShortRangeRule {
  double bond_reach = 0.9;       // a: share of the reference distance
  double lattice_reach = 1.35;   // b: spacings
};

inline double short_range_distance(const ShortRangeRule &rule, double reference_distance, double spacing)
{
  return std::min(rule.bond_reach * reference_distance, rule.lattice_reach * spacing);
}

// EMU's stiffness from the PMB micromodulus c and horizon delta, with its factor (15).
inline double stock_short_range_stiffness(double c, double delta, double factor = 15.0) { return factor * c / delta; }

// Repulsive force magnitude on each point (along the line of centres, pushing apart).
inline double short_range_force(double k, double V_i, double V_j, double d, double r)
{
  return r < d ? k * V_i * V_j * (d - r) : 0.0;
}

inline double short_range_energy(double k, double V_i, double V_j, double d, double r)
{
  return r < d ? 0.5 * k * V_i * V_j * (d - r) * (d - r) : 0.0;
}

}  // namespace laws
}  // namespace PDEM
