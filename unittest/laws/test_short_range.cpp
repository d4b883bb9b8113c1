// Short-range repulsive force (laws/short_range.h): the force is the potential's slope, it vanishes
// at the short-range distance, and the distance rule.
#include "laws/short_range.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace PDEM::laws;

TEST(ShortRange, ForceIsMinusTheSlopeOfTheEnergy)
{
  // Central differences of U(r) at h = 1e-9 of d: error O(h^2) relative, 1e-6 allowed.
  const double k = 3.7e20, Vi = 1e-9, Vj = 2e-9, d = 1.35e-3;
  for (double r : {0.2e-3, 0.9e-3, 1.3e-3}) {
    const double h = 1e-9 * d;
    const double slope = (short_range_energy(k, Vi, Vj, d, r + h) - short_range_energy(k, Vi, Vj, d, r - h)) / (2 * h);
    EXPECT_NEAR(short_range_force(k, Vi, Vj, d, r), -slope, 1e-6 * short_range_force(k, Vi, Vj, d, r)) << r;
  }
  EXPECT_EQ(short_range_force(k, Vi, Vj, d, d), 0.0);
  EXPECT_EQ(short_range_force(k, Vi, Vj, d, 2 * d), 0.0);
  EXPECT_EQ(short_range_energy(k, Vi, Vj, d, 2 * d), 0.0);
  // Linear: half the gap, half the force.
  EXPECT_DOUBLE_EQ(short_range_force(k, Vi, Vj, d, 0.5 * d), 0.5 * short_range_force(k, Vi, Vj, d, 0.0));
}

TEST(ShortRange, DistanceRuleAndStockStiffness)
{
  const ShortRangeRule rule;
  // Lattice neighbours (reference distance one spacing): 0.9 of it; far points: 1.35 spacings.
  EXPECT_DOUBLE_EQ(short_range_distance(rule, 1e-3, 1e-3), 0.9e-3);
  EXPECT_DOUBLE_EQ(short_range_distance(rule, 1.0, 1e-3), 1.35e-3);
  // k = 15 c / delta: for c = 12 E / (pi delta^4) with E = 1e9 Pa, delta = 3e-3 m.
  const double delta = 3e-3, c = 12 * 1e9 / (3.14159265358979323846 * std::pow(delta, 4));
  EXPECT_DOUBLE_EQ(stock_short_range_stiffness(c, delta), 15 * c / delta);
}
