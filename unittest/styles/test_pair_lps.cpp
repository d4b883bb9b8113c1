// pair_style pdem/lps against formulas that do not come from the code under test: linear
// elasticity (wave speeds, the stress of a homogeneous expansion), finite differences of the
// style's own energy, conservation laws, pdem/pmb at nu = 1/4, and rank and restart invariance.
// Reference formulas: Silling et al. 2007 (J. Elasticity 88:151), doc/theory.md section 7.
#include "lammps_session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

using PDEM::test::LammpsSession;
using PDEM::test::scratch_path;
using PDEM::test::SiteSnapshot;

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double E = 70e9, rho = 2500.0;    // a glass

double bulk_of(double nu) { return E / (3.0 * (1.0 - 2.0 * nu)); }
double shear_of(double nu) { return E / (2.0 * (1.0 + nu)); }

// A simple cubic block of PD points, nx*ny*nz cells of spacing dx, real masses rho*dx^3.
std::string block(double dx, int nx, int ny, int nz, const std::string &pair_style, const std::string &pair_coeff,
                  const std::string &boundary = "s s s", const std::string &preamble = "")
{
  return fmt::format(R"(
{8}
units si
atom_style peri
atom_modify map array
boundary {6}
lattice sc {0}
region box block 0 {1} 0 {2} 0 {3}
create_box 2 box
create_atoms 1 box
set group all volume {4}
set group all mass {5}
pair_style {7}
{9}
)",
                     dx, nx, ny, nz, dx * dx * dx, rho * dx * dx * dx, boundary, pair_style, preamble, pair_coeff);
}

std::string lps_coeff(double nu, double s0 = 0.5)
{
  return fmt::format("pair_coeff * * E {} nu {} rho {} s0 {}", E, nu, rho, s0);
}

// The partial-volume factor of a lattice partner at distance xi (the fraction of its cell inside
// the horizon, taken along the bond: doc/theory.md 2.9), and omega = delta / xi.
double beta(double xi, double delta, double dx)
{
  if (xi <= delta - 0.5 * dx) return 1.0;
  if (xi > delta + 0.5 * dx) return 0.0;
  return (delta + 0.5 * dx - xi) / dx;
}

// Lattice sums of a complete family (omega = delta/xi, partial volumes): its weighted volume m and
// A = (1/m) sum omega beta V xi^2 n_x^4, the fourth moment that sets the lattice's moduli.
void lattice_moments(double delta, double dx, double &m, double &a)
{
  m = 0.0;
  double m4 = 0.0;
  const int n = static_cast<int>(delta / dx) + 2;
  for (int i = -n; i <= n; i++)
    for (int j = -n; j <= n; j++)
      for (int k = -n; k <= n; k++) {
        if (i == 0 && j == 0 && k == 0) continue;
        const double xi = dx * std::sqrt(double(i * i + j * j + k * k)), nx = dx * i / xi;
        const double w = (delta / xi) * beta(xi, delta, dx) * dx * dx * dx;
        m += w * xi * xi;
        m4 += w * xi * xi * nx * nx * nx * nx;
      }
  a = m4 / m;
}

// Whether point i of a lattice block (positions x) has partners whose families are all complete:
// it lies two partner reaches from every face, where a partner is at most 3 spacings away along an
// axis (horizon 3 dx, partial volumes to 3.5 dx). The block's faces are its extreme positions.
bool two_families_deep(const std::vector<double> &x, size_t i, double dx)
{
  for (int d = 0; d < 3; d++) {
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (size_t k = d; k < x.size(); k += 3) lo = std::min(lo, x[k]), hi = std::max(hi, x[k]);
    if (x[3 * i + d] - lo < 5.99 * dx || hi - x[3 * i + d] < 5.99 * dx) return false;
  }
  return true;
}

}    // namespace

// F = -dE/dx by central differences of the style's energy (thermo pe), on a cut 5 x 5 x 5 block
// deformed at random (~1% strain), for nu = 0.33 and both influence functions. h = 1e-6 dx: the
// truncation error h^2 f''' is far below the round-off of the energy difference, ~1e-16 pe / h.
TEST(PairLPS, ForcesAreMinusTheEnergyGradient)
{
  const double dx = 0.001, delta = 3.0001 * dx;
  for (const std::string influence : {"inverse", "uniform"}) {
    SCOPED_TRACE("influence " + influence);
    LammpsSession lmp;
    lmp.run(block(dx, 5, 5, 5, fmt::format("pdem/lps {} influence {}", delta, influence), lps_coeff(0.33)));
    lmp.run("thermo_style custom step pe\nrun 0");
    lmp.run("displace_atoms all random 1e-5 1e-5 1e-5 4711 units box\nrun 0");
    const auto x = lmp.gather("x", 3);
    const auto f = lmp.gather("f", 3);
    double largest = 0.0;
    for (double v : f) largest = std::max(largest, std::fabs(v));
    ASSERT_GT(largest, 0.0);
    const double h = 1e-9;
    for (int atom : {1, 31, 63, 125})
      for (int d = 0; d < 3; d++) {
        const double fd = PDEM::test::central_difference_force(lmp, atom, d, x[3 * (atom - 1) + d], h);
        EXPECT_NEAR(f[3 * (atom - 1) + d], fd, 1e-6 * largest) << "atom " << atom << " axis " << d;
      }
  }
}

// Stock LAMMPS peri/lps is an independent implementation of the same law in force densities, with
// omega = 1/xi (a constant factor of omega cancels in omega / m) and the family |xi| <= delta: on
// the same deformed block its force density times V is pdem/lps's force (influence inverse,
// partial_volume no). Stock scales partners within half a lattice constant of the horizon and adds
// a short-range force below 1.35 lattice constants: a lattice command of 1 nm after the atoms are
// made turns both off. Tolerance 1e-9 of the largest force: the two sum each point's ~120 bonds in
// another order (round-off ~1e-14 of a bond force).
TEST(PairLPS, ForcesAreStockPeriLpsForceDensitiesTimesTheVolume)
{
  const double dx = 0.0005, delta = 3.0001 * dx, V = dx * dx * dx, nu = 0.3;
  const std::string deform = "run 0\ndisplace_atoms all random 1e-5 1e-5 1e-5 4711 units box\nrun 0";
  const std::string lattice = fmt::format(R"(units si
atom_style peri
atom_modify map array
boundary s s s
lattice sc {0}
region box block 0 7 0 7 0 7
create_box 1 box
create_atoms 1 box
set group all volume {1}
)",
                                          dx, V);
  std::vector<double> stock, ours;
  {
    LammpsSession lmp("");
    lmp.run(lattice + fmt::format("set group all density {}\nlattice sc 1e-9\npair_style peri/lps\n"
                                  "pair_coeff * * {} {} {} 0.5 0.0\nthermo_style custom step pe\n",
                                  rho, bulk_of(nu), shear_of(nu), delta) +
            deform);
    stock = lmp.gather("f", 3);
  }
  {
    LammpsSession lmp;
    lmp.run(lattice + fmt::format("set group all mass {}\npair_style pdem/lps {} partial_volume no\n"
                                  "pair_coeff * * E {} nu {} rho {} s0 0.5\nthermo_style custom step pe\n",
                                  rho * V, delta, E, nu, rho) +
            deform);
    ours = lmp.gather("f", 3);
  }
  ASSERT_EQ(stock.size(), ours.size());
  double largest = 0.0;
  for (double f : ours) largest = std::max(largest, std::fabs(f));
  ASSERT_GT(largest, 0.0);
  for (size_t k = 0; k < ours.size(); k++)
    EXPECT_NEAR(ours[k], V * stock[k], 1e-9 * largest) << "atom " << k / 3 + 1 << " component " << k % 3;
}

// At nu = 1/4 (G = 3K/5) the force state is t = 9 K omega e / m: bond-based. With omega = delta/xi
// a bond between two points of weighted volume m pulls with 18 K delta / m * beta V V s, and
// pdem/pmb's with c beta V V s, c = 18 K / (pi delta^4): in the bulk, where every point's m is the
// lattice sum m_bulk, pdem/lps's force on a point is pdem/pmb's times pi delta^5 / m_bulk. Checked
// on the points of a 13^3 block deformed at random whose partners all have complete families
// (two partner reaches, 6 dx, from every face), to round-off.
TEST(PairLPS, AtAQuarterPoissonRatioItIsPmbInTheBulk)
{
  const double dx = 0.001, delta = 3.0001 * dx;
  auto forces_of = [&](const std::string &style, const std::string &coeff) {
    LammpsSession lmp;
    lmp.run(block(dx, 15, 15, 15, style, coeff));
    lmp.run("run 0\ndisplace_atoms all random 1e-5 1e-5 1e-5 4711 units box\nrun 0");
    return std::make_pair(lmp.gather("x", 3), lmp.gather("f", 3));
  };
  const auto [x, f_lps] = forces_of(fmt::format("pdem/lps {}", delta), lps_coeff(0.25));
  const auto pmb = forces_of(fmt::format("pdem/pmb {}", delta), fmt::format("pair_coeff * * E {} rho {} s0 0.5", E, rho));
  double m_bulk = 0.0, a = 0.0;
  lattice_moments(delta, dx, m_bulk, a);
  const double ratio = pi * std::pow(delta, 5) / m_bulk;
  int deep = 0;
  for (size_t i = 0; i < f_lps.size() / 3; i++) {
    if (!two_families_deep(x, i, dx)) continue;
    deep++;
    for (int d = 0; d < 3; d++)
      EXPECT_NEAR(f_lps[3 * i + d], ratio * pmb.second[3 * i + d], 1e-9 * std::fabs(pmb.second[3 * i + d]) + 1e-12)
          << "point at " << x[3 * i] << " " << x[3 * i + 1] << " " << x[3 * i + 2];
  }
  EXPECT_GT(deep, 0);
  std::printf("m_bulk / (pi delta^5) = %.6f over %d deep points\n", 1.0 / ratio, deep);
}

// The patch test: under x -> (1 + eps) x every bond's extension is eps xi, so theta = 3 eps at
// every point (cut families too) and the deviatoric extensions vanish. A point whose partners all
// have complete families then carries the stress of linear elasticity exactly, sigma = 3 K eps I
// (cubic symmetry of the lattice family: sum omega beta V xi^2 n (x) n = m/3 I), whatever nu is.
// compute stress/atom gives V sigma per point (the negative of its pressure tensor), formed from
// the deformed bond vectors (1 + eps) xi: 3 K eps (1 + eps) exactly; checked to 1e-9 (round-off).
TEST(PairLPS, AHomogeneousExpansionGivesTheStressOfTheBulkModulus)
{
  const double dx = 0.001, delta = 3.0001 * dx, eps = 1e-4;
  for (const double nu : {0.25, 0.33, 0.45}) {
    SCOPED_TRACE(fmt::format("nu {}", nu));
    LammpsSession lmp;
    lmp.run(block(dx, 15, 15, 15, fmt::format("pdem/lps {}", delta), lps_coeff(nu)));
    const auto x0 = lmp.gather("x", 3);
    lmp.run(fmt::format("run 0\nvariable ux atom {0}*x\nvariable uy atom {0}*y\nvariable uz atom {0}*z\n"
                        "displace_atoms all move v_ux v_uy v_uz units box\n"
                        "compute s all stress/atom NULL pair\nthermo_style custom step pe\nrun 0",
                        eps));
    const auto s = lmp.gather("c_s", 6);
    const double expected = 3.0 * bulk_of(nu) * eps * (1.0 + eps), V = dx * dx * dx;
    int deep = 0;
    for (size_t i = 0; i < x0.size() / 3; i++) {
      if (!two_families_deep(x0, i, dx)) continue;
      deep++;
      for (int k = 0; k < 3; k++) EXPECT_NEAR(s[6 * i + k] / V, expected, 1e-9 * expected) << "normal " << k;
      for (int k = 3; k < 6; k++) EXPECT_NEAR(s[6 * i + k] / V, 0.0, 1e-9 * expected) << "shear " << k;
    }
    EXPECT_GT(deep, 0);
  }
}

namespace {

// The lowest standing wave of a periodic bar of 96 x 8 x 8 points: u = A sin(k x) along x (P) or
// y (S), released from rest. Its modal amplitude goes as cos(omega t); the time of its first zero,
// interpolated between samples, is a quarter period. Returns the phase speed omega / k.
double standing_wave_speed(double nu, bool longitudinal)
{
  const double dx = 0.0005, delta = 3.0001 * dx;
  const int nx = 96;
  const double length = nx * dx, k = 2.0 * pi / length, amplitude = 1e-7;
  LammpsSession lmp;
  lmp.run(block(dx, nx, 8, 8, fmt::format("pdem/lps {}", delta), lps_coeff(nu), "p p p"));
  const auto x0 = lmp.gather("x", 3);    // the lattice, before the wave is put on it
  lmp.run(fmt::format(R"(
run 0
compute u all displace/atom
variable u atom {0}*sin({1}*x)
displace_atoms all move {2} {3} 0 units box
fix nve all nve
timestep 1e-8
thermo_style custom step pe
run 0
)",
                      amplitude, k, longitudinal ? "v_u" : "0", longitudinal ? "0" : "v_u"));
  auto modal = [&]() {
    const auto u = lmp.gather("c_u", 4);
    double num = 0.0, den = 0.0;
    for (size_t i = 0; i < x0.size() / 3; i++) {
      const double phase = std::sin(k * x0[3 * i]);
      num += u[4 * i + (longitudinal ? 0 : 1)] * phase;
      den += phase * phase;
    }
    return num / den;
  };
  // Sampled every 10 steps (0.1 us, a 75th of the P period): across the zero the cosine is
  // straight to (omega h)^2 / 6 ~ 1e-3 of the interval, so the interpolated zero errs by ~1e-4.
  const double h = 10 * 1e-8;
  double previous = modal(), t = 0.0;
  for (int sample = 0; sample < 200; sample++) {
    lmp.run("run 10 pre no post no");
    const double now = modal();
    if (now <= 0.0) {
      const double zero = t + h * previous / (previous - now);
      return (pi / (2.0 * zero)) / k;
    }
    previous = now, t += h;
  }
  ADD_FAILURE() << "the standing wave did not reach its first zero in 2000 steps";
  return 0.0;
}

}    // namespace

// P and S waves along a cubic axis, for nu = 0.25 and 0.33, against linear elasticity with the
// lattice family's moduli: C11 = K + 15 G (A - 1/9) and C44 = 15 G (1/3 - A) / 2 with A the
// family's fourth moment (lattice_moments(); a continuum family has A = 1/5, C11 = K + 4G/3,
// C44 = G). Tolerance 0.3%: the PD dispersion lowers omega^2 by O((k delta)^2 / 10) = 0.4% at
// k delta = 0.196 (a tenth of the k^2 <xi_x^4> / (12 <xi_x^2>) expansion), the speed by half that;
// velocity Verlet's frequency error is (omega dt)^2 / 24 ~ 3e-6, the interpolated zero's ~1e-4.
// (Measured: 0.05-0.13% below; the continuum speeds differ from the lattice's by 0.2-0.6%.)
TEST(PairLPS, WaveSpeedsMatchElasticityForAnyPoissonRatio)
{
  const double dx = 0.0005, delta = 3.0001 * dx;
  double m = 0.0, a = 0.0;
  lattice_moments(delta, dx, m, a);
  for (const double nu : {0.25, 0.33}) {
    const double K = bulk_of(nu), G = shear_of(nu);
    const double c11 = K + 15.0 * G * (a - 1.0 / 9.0), c44 = 7.5 * G * (1.0 / 3.0 - a);
    const double cp = std::sqrt(c11 / rho), cs = std::sqrt(c44 / rho);
    const double p = standing_wave_speed(nu, true), s = standing_wave_speed(nu, false);
    EXPECT_NEAR(p / cp, 1.0, 3e-3) << "P wave, nu " << nu;
    EXPECT_NEAR(s / cs, 1.0, 3e-3) << "S wave, nu " << nu;
    std::printf("nu %.2f: A = %.5f (continuum 0.2); P %.1f m/s (lattice elasticity %.1f, continuum %.1f), S %.1f "
                "m/s (%.1f, %.1f)\n",
                nu, a, p, cp, std::sqrt((K + 4.0 * G / 3.0) / rho), s, cs, std::sqrt(G / rho));
  }
}

// The global virial (from sum_i x_i (x) f_i over local points, with the bonds to ghosts corrected
// per bond) equals the sum of the per-atom virials (tallied per bond), on a deformed block on 1 or
// 2 ranks: compute pressure's tensor times the box volume is minus the sum of compute stress/atom.
// Tolerance 1e-10 of the largest component: the two sum the same bond terms in another order.
TEST(PairLPS, GlobalVirialIsTheSumOfThePerAtomVirials)
{
  const double dx = 0.0005, delta = 3.0001 * dx;
  LammpsSession lmp;
  lmp.run(block(dx, 9, 7, 6, fmt::format("pdem/lps {}", delta), lps_coeff(0.33)));
  lmp.run("run 0\ndisplace_atoms all random 1e-5 1e-5 1e-5 4711 units box\n"
          "compute p all pressure NULL virial\nthermo_style custom step vol c_p[1] c_p[2] c_p[3] c_p[4] c_p[5] c_p[6]\n"
          "run 0");
  const double volume = lmp.thermo("vol");
  double global[6], largest = 0.0;
  for (int k = 0; k < 6; k++) global[k] = lmp.global_compute("p", k) * volume, largest = std::max(largest, std::fabs(global[k]));
  lmp.run("compute s all stress/atom NULL pair\ncompute sum all reduce sum c_s[1] c_s[2] c_s[3] c_s[4] c_s[5] c_s[6]\n"
          "thermo_style custom step c_sum[1] c_sum[2] c_sum[3] c_sum[4] c_sum[5] c_sum[6]\nrun 0");
  ASSERT_GT(largest, 0.0);
  for (int k = 0; k < 6; k++) EXPECT_NEAR(-lmp.global_compute("sum", k), global[k], 1e-10 * largest) << "component " << k;
}

// Momentum to round-off and energy to velocity Verlet's error, in an elastic run of a cut block
// with random velocities (~1 m/s: strains ~3e-4, far below s0) at about a tenth of the stable step.
TEST(PairLPS, MomentumAndEnergyAreConserved)
{
  const double dx = 0.0005, delta = 3.0002 * dx;
  LammpsSession lmp;
  lmp.run(block(dx, 8, 8, 8, fmt::format("pdem/lps {}", delta), lps_coeff(0.33, 0.02)));
  lmp.run(R"(
velocity all create 1.0 12345 dist gaussian mom yes units box
fix nve all nve
compute pe all pe
compute ke all ke
compute dmg all pdem/damage/atom
compute most all reduce max c_dmg
thermo_style custom step c_pe c_ke c_most
thermo_modify norm no
)");
  lmp.run("velocity all scale 2e16\ntimestep 1.0e-8\nrun 0");
  const double e0 = lmp.global_compute("pe") + lmp.global_compute("ke");
  lmp.run("run 2000");
  EXPECT_EQ(lmp.global_compute("most"), 0.0) << "the elastic run must break no bond";
  const auto v = lmp.gather("v", 3);
  const double mass = rho * dx * dx * dx;
  double p[3] = {0, 0, 0}, pscale = 0.0;
  for (size_t k = 0; k < v.size(); k++) p[k % 3] += mass * v[k], pscale += mass * std::fabs(v[k]);
  for (double pk : p) EXPECT_NEAR(pk, 0.0, 1e-11 * pscale);
  const double e1 = lmp.global_compute("pe") + lmp.global_compute("ke");
  // velocity Verlet at dt ~ dt_crit / 10: energy error ~(omega dt)^2 / 24 ~ 1e-3.
  EXPECT_NEAR(e1, e0, 2e-3 * e0);
  std::printf("energy drift %.2e, |p| / sum |m v| = %.1e %.1e %.1e\n", (e1 - e0) / e0, std::fabs(p[0]) / pscale,
              std::fabs(p[1]) / pscale, std::fabs(p[2]) / pscale);
}

// A bond breaks when its stretch exceeds s0 and never heals: two points 0.8 delta apart.
TEST(PairLPS, BondBreaksOnlyAboveCriticalStretchAndNeverHeals)
{
  const double r0 = 0.001, delta = 0.00125, s0 = 1e-3, V = 1e-9;
  auto damage_at = [&](double stretch) {
    LammpsSession lmp;
    lmp.run(PDEM::test::pd_deck_header() + fmt::format(R"(region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_box 1 box
create_atoms 1 single 0 0 0 units box
create_atoms 1 single {0} 0 0 units box
set group all volume {1}
set group all mass {2}
pair_style pdem/lps {3} partial_volume no
pair_coeff 1 1 E {4} nu 0.3 rho {5} s0 {6}
compute dmg all pdem/damage/atom
compute most all reduce max c_dmg
thermo_style custom step c_most
run 0
set atom 2 x {7:.17g}
run 0
set atom 2 x {0}
run 0
)",
                                                       r0, V, rho * V, delta, E, rho, s0, r0 * (1.0 + stretch)));
    return lmp.global_compute("most");
  };
  EXPECT_EQ(damage_at(0.999 * s0), 0.0);
  EXPECT_EQ(damage_at(1.001 * s0), 1.0) << "broken, and still broken back at its reference length";
}

namespace {

// A block hit by a fast punch of its top-centre points (nu = 0.33): bonds break, damage spreads.
std::string punched_block(const std::string &preamble)
{
  const double dx = 0.0005, delta = 3.0002 * dx;
  return block(dx, 16, 8, 8, fmt::format("pdem/lps {}", delta), lps_coeff(0.33, 5e-4), "s s s", preamble) + R"(
compute dmg all pdem/damage/atom
region punch block 6 10 2 6 6 INF
group punch region punch
velocity punch set 0 0 -20 units box
fix nve all nve
timestep 1e-8
thermo_style custom step pe
)";
}

// Tolerance of the comparisons below: forces are summed in another order, so positions differ by
// round-off (~1e-16 of the 8 mm block per step, amplified by the breaking dynamics); 1e-13 m is
// ~2e-10 of the spacing.
constexpr double same_run_tolerance = 1e-13;

}    // namespace

// The same breaking run on 1 and on 2 ranks (split across the bonds, so the ghosts' dilatations
// travel), newton on and off.
TEST(PairLPS, OneAndTwoRanksAgree)
{
  if (LammpsSession::world_size() != 2) GTEST_SKIP() << "runs under mpirun -np 2 (ctest test_pair_lps_np2)";
  PDEM::test::compare_one_and_all_ranks(
      [](LammpsSession &lmp, const std::string &preamble) {
        return PDEM::test::run_and_snapshot(lmp, punched_block(preamble), "run 300");
      },
      [](const SiteSnapshot &serial, const SiteSnapshot &parallel, const std::string &newton) {
        PDEM::test::expect_same_sites(serial, parallel, same_run_tolerance, newton);
      });
}

// 150 steps, a restart file, 150 more, against 300 straight: the file holds the style's
// coefficients and influence, the families with their broken bonds and each point's weighted
// volume (whose partners may be gone by then), so the continued run is the straight one.
TEST(PairLPS, RestartFileContinuesTheRun)
{
  const std::string file = scratch_path("lps.restart");
  SiteSnapshot straight, continued;
  std::vector<double> x0;
  {
    LammpsSession lmp;
    lmp.run(punched_block(""));
    x0 = lmp.gather("x", 3);
    lmp.run("run 150\nwrite_restart " + file + "\nrun 150");
    straight = PDEM::test::site_snapshot(lmp, x0);
  }
  {
    LammpsSession lmp;
    lmp.run(PDEM::test::pd_deck_header() + "read_restart " + file +
            "\ncompute dmg all pdem/damage/atom\nfix nve all nve\ntimestep 1e-8\nrun 150");
    continued = PDEM::test::site_snapshot(lmp, x0);
  }
  PDEM::test::expect_same_sites(straight, continued, same_run_tolerance, "continued from the restart file");
}

TEST(PairLPS, BadInputGivesClearErrors)
{
  const double dx = 0.001;
  const std::string scene = block(dx, 3, 3, 3, "pdem/lps 0.003", "");
  const std::string good = fmt::format("E {} nu 0.3 rho {} s0 1e-3", E, rho);
  PDEM::test::expect_errors(scene, {
      {"pair_style pdem/lps", "expected 'pair_style pdem/lps <horizon>"},
      {"pair_style pdem/lps -1", "horizon (first argument) must be a positive length"},
      {"pair_style pdem/lps 0.003 influence gaussian", "keyword influence expects inverse (omega = delta/xi) or uniform"},
      {"pair_style pdem/lps 0.003 influence", "keyword influence needs a value"},
      {"pair_style pdem/lps 0.003 surface_correction yes", "keyword surface_correction is pdem/pmb's"},
      {"pair_style pdem/lps 0.003 partial_volume maybe", "keyword partial_volume expects yes or no"},
      {"pair_style pdem/lps 0.003 lattice_rows yes", "unknown keyword 'lattice_rows'"},
      {"pair_coeff 1 1 E 1e9 nu 0.5 rho 2200 s0 1e-3", "keyword nu expects Poisson's ratio in (-1, 0.5), got 0.5"},
      {"pair_coeff 1 1 E 1e9 nu -1 rho 2200 s0 1e-3", "keyword nu expects Poisson's ratio in (-1, 0.5)"},
      {"pair_coeff 1 1 E 1e9 nu abc rho 2200 s0 1e-3", "keyword nu expects a number"},
      {"pair_coeff 1 1 E -1 nu 0.3 rho 2200 s0 1e-3", "keyword E expects a positive number"},
      {"pair_coeff 1 1 E 1e9 rho 2200 s0 1e-3", "needs E, nu, rho and s0"},
      {"pair_coeff 1 1 E 1e9 nu 0.3 rho 2200", "needs E, nu, rho and s0"},
      {"pair_coeff 1 1 " + good + " G0 10", "keyword G0 is pdem/pmb's and not supported by pdem/lps"},
      {"pair_coeff 1 1 " + good + " alpha 0.25", "keyword alpha is pdem/pmb's"},
      {"pair_coeff 1 1 " + good + " spin 1", "unknown keyword 'spin' (known: E nu rho s0)"},
      {"pair_coeff 1 2 " + good, "E, nu and rho belong to one type"},
      {"pair_coeff 1 1 " + good + "\nrun 0", "All pair coeffs are not set"},
      {"pair_coeff * * " + good + "\nset group all mass 1.0\nrun 0", "has mass 1 but rho*volume"},
  });
  // A restart file of pdem/pmb holds families without weighted volumes: continued under pdem/lps,
  // the families come back from the file and are refused.
  const std::string file = scratch_path("pmb.restart");
  {
    LammpsSession pmb;
    pmb.run(block(dx, 4, 4, 4, "pdem/pmb 0.003", fmt::format("pair_coeff * * E {} rho {} s0 1e-3", E, rho)) +
            "run 0\nwrite_restart " + file);
  }
  LammpsSession lmp;
  const std::string err = lmp.error_of(PDEM::test::pd_deck_header() + "read_restart " + file +
                                       "\npair_style pdem/lps 0.003\npair_coeff * * " + good + "\nrun 0");
  EXPECT_NE(err.find("were built by another bonded style and hold no weighted volumes"), std::string::npos) << err;
}
