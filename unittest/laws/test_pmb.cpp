// Unit tests for src/laws/pmb.h (no LAMMPS): the PMB constants against the continuum quantities
// they are derived from, integrated here by quadrature over the horizon (Silling & Askari 2005,
// Comput. Struct. 83:1526, sections 2-3), and the bond law's plastic and breaking rules against
// hand-worked loading paths. Quadrature tolerances: a midpoint rule with n cells per axis errs
// by O(1/n^2); n = 2000 gives ~1e-7, so 1e-5 bounds it with room.
#include "laws/pmb.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace PDEM::laws;

namespace {
constexpr double youngs = 72e9, horizon = 1.5e-3;
constexpr int cells = 2000;
}    // namespace

// Under an isotropic stretch s every bond has stretch s, and the PD energy density
// W = 1/2 int_H w(xi) dV_xi, with w = 1/2 c s^2 xi the energy of a bond per unit volume squared,
// must equal the elastic W = 1/2 K (3 s)^2 = 9/2 K s^2 with K = 2E/3 (nu = 1/4).
TEST(PmbLaw, MicromodulusGivesTheElasticEnergyOfAnIsotropicStretch)
{
  const double c = micromodulus(youngs, horizon), s = 1e-3;
  double integral = 0.0;
  for (int k = 0; k < cells; k++) {
    const double xi = (k + 0.5) * horizon / cells;
    // bond_energy takes k xi; per unit volumes squared k = c.
    integral += bond_energy(c * xi, s) * 4.0 * pi * xi * xi * (horizon / cells);
  }
  const double pd = 0.5 * integral;
  const double elastic = 4.5 * (2.0 * youngs / 3.0) * s * s;
  EXPECT_NEAR(pd / elastic, 1.0, 1e-5);
}

// The fracture energy is the work to break every bond that crosses a plane, per unit area:
// G0 = int_0^delta dz int_z^delta dxi int_0^acos(z/xi) w0(xi) 2 pi xi^2 sin(phi) dphi, with
// w0 = 1/2 c s0^2 xi and the phi integral 1 - z/xi done by hand.
TEST(PmbLaw, CriticalStretchGivesTheFractureEnergyOfAPlane)
{
  const double c = micromodulus(youngs, horizon), s0 = 5e-4;
  const int n = 1000;
  const double h = horizon / n;
  double g0 = 0.0;
  for (int a = 0; a < n; a++) {
    const double z = (a + 0.5) * h;
    for (int b = 0; b < n; b++) {
      const double xi = (b + 0.5) * h;
      if (xi <= z) continue;
      g0 += 0.5 * c * s0 * s0 * xi * 2.0 * pi * xi * xi * (1.0 - z / xi) * h * h;
    }
  }
  // The triangle z < xi is cut along its diagonal by the cells: O(h) there, 1/n = 1e-3.
  EXPECT_NEAR(fracture_energy_from_critical_stretch(s0, youngs, horizon) / g0, 1.0, 2e-3);
  EXPECT_NEAR(critical_stretch_from_fracture_energy(g0, youngs, horizon) / s0, 1.0, 1e-3);
}

// A lattice family's volume approaches the horizon sphere's (less the point's own cell). The
// error of either count is made in the cells the sphere's surface cuts, a shell of relative
// volume 3 dx / delta: the plain count is off by a fraction of it, and the partial volumes, which
// weight each cut cell by its share along the bond, must be within a tenth of it and better.
TEST(PmbLaw, PartialVolumesBringTheLatticeFamilyToTheSphereVolume)
{
  const double dx = 1.0;
  for (const double m : {3.0, 4.0, 6.0, 9.0, 12.0}) {
    const double delta = m * dx;
    const double sphere = 4.0 / 3.0 * pi * delta * delta * delta - dx * dx * dx;
    const double with = lattice_family_volume(delta, dx, true) / sphere - 1.0;
    const double without = lattice_family_volume(delta, dx, false) / sphere - 1.0;
    SCOPED_TRACE(m);
    EXPECT_LT(std::fabs(with), 0.1 * 3.0 * dx / delta);
    EXPECT_LT(std::fabs(with), std::fabs(without));
  }
  // The factor is 1 inside, 0 outside and the share of a cell cut in the middle at the horizon.
  EXPECT_EQ(partial_volume_factor(2.4, 3.0, 1.0), 1.0);
  EXPECT_EQ(partial_volume_factor(3.6, 3.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(partial_volume_factor(3.0, 3.0, 1.0), 0.5);
}

// Load to twice the yield stretch and back to zero total stretch. The work put in,
// int f ds = k (s_y^2 / 2 + s_y^2) on loading and 0 on the elastic unloading, less the elastic
// energy left (k s_y^2 / 2, the bond ends compressed by s_y), is the plastic work: the yield force
// k s_y times the permanent set s_y.
TEST(PmbLaw, PlasticBondDissipatesTheYieldForceTimesItsPermanentSet)
{
  const double k = 3.0, s_y = 1e-3;
  double set = 0.0, work = 0.0, s_prev = 0.0, f_prev = 0.0;
  const int n = 20000;
  auto step_to = [&](double s) {
    const double f = bond_force(k, elastic_stretch_with_yield(s, s_y, set));
    work += 0.5 * (f + f_prev) * (s - s_prev);    // trapezoid: exact on the linear pieces
    s_prev = s, f_prev = f;
  };
  for (int t = 1; t <= n; t++) step_to(2.0 * s_y * t / n);
  EXPECT_NEAR(set, s_y, 1e-15);
  for (int t = n - 1; t >= 0; t--) step_to(2.0 * s_y * t / n);
  const double left = bond_energy(k, elastic_stretch_with_yield(0.0, s_y, set));
  EXPECT_NEAR(set, s_y, 1e-15) << "unloading within the elastic range keeps the set";
  // One trapezoid straddles the yield kink: error <= k (2 s_y / n)^2.
  EXPECT_NEAR((work - left) / (k * s_y * s_y), 1.0, 1e-6);
}

// Silling & Askari's rule s0 = s00 - alpha s_min: compression raises the limit, and the end whose
// family is less compressed decides; a bond exactly at its limit holds, one past it breaks.
TEST(PmbLaw, CompressionRaisesTheLimitAndTheLessCompressedEndDecides)
{
  const double s00 = 5e-4, alpha = 0.25;
  const double raise_i = compression_raise(alpha, -4e-3), raise_j = compression_raise(alpha, -2e-3);
  EXPECT_GT(raise_i, raise_j);
  const double limit = raised_limit(s00, raise_i, raise_j);
  EXPECT_DOUBLE_EQ(limit, s00 + alpha * 2e-3);
  EXPECT_FALSE(bond_breaks(limit, limit));
  EXPECT_TRUE(bond_breaks(std::nextafter(limit, 1.0), limit));
  // Stretched families lower it.
  EXPECT_LT(raised_limit(s00, compression_raise(alpha, 1e-4), compression_raise(alpha, 3e-4)), s00);
}

// The single-precision stretch: r / xi - 1 loses the digits of a small stretch to cancellation
// (float keeps 6e-8 of 1, i.e. 6% of s = 1e-6); the form from r^2 - xi^2 keeps them.
TEST(PmbLaw, StretchFromGrowthKeepsTheDigitsOfASmallStretchInSinglePrecision)
{
  const double xi = 1.7e-3, s = 1.234567e-6;
  const double eta[3] = {xi * s * 0.6, xi * s * 0.8 * 0.5, -xi * s * 0.8 * std::sqrt(0.75)};    // |eta| = s xi
  const double e[3] = {xi, 0.0, 0.0};
  double r2 = 0.0, grown = 0.0;
  for (int d = 0; d < 3; d++) r2 += (e[d] + eta[d]) * (e[d] + eta[d]), grown += eta[d] * (2 * e[d] + eta[d]);
  const double exact = stretch_from_inverse(std::sqrt(r2), 1.0 / xi);
  float grown_f = 0.0f, r2_f = 0.0f;
  for (int d = 0; d < 3; d++) {
    const float ed = static_cast<float>(e[d]), hd = static_cast<float>(eta[d]);
    grown_f += hd * (2 * ed + hd), r2_f += (ed + hd) * (ed + hd);
  }
  const float r_f = std::sqrt(r2_f), xi_f = static_cast<float>(xi);
  const float from_growth = stretch_from_growth(grown_f, 1.0f / xi_f, r_f, xi_f);
  const float from_ratio = stretch_from_inverse(r_f, 1.0f / xi_f);
  EXPECT_NEAR(stretch_from_growth(grown, 1.0 / xi, std::sqrt(r2), xi) / exact, 1.0, 1e-9);
  // A few float roundings of s itself: 1e-6 relative bounds them.
  EXPECT_NEAR(from_growth / exact, 1.0, 1e-6);
  EXPECT_GT(std::fabs(from_ratio / exact - 1.0), 1e-3) << "the ratio form should lose digits here";
}
