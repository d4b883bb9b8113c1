// pair_style pdem/pmb against formulas that do not come from the code under test.
// Reference formulas: doc/theory.md section 2 (Silling 2000, Silling & Askari 2005).
#include "lammps_session.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <algorithm>
#include <numeric>
#include <tuple>
#include <string>
#include <utility>
#include <vector>

using PDEM::test::LammpsSession;
using PDEM::test::scratch_path;
using Snapshot = PDEM::test::SiteSnapshot;
using PDEM::test::run_and_snapshot;
using PDEM::test::site_snapshot;

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double E = 22.35e9, rho = 2200.0;    // the stock PERI example material (K = 14.9 GPa)

// c = 12 E / (pi delta^4): bond-based PD with nu = 1/4 (doc/theory.md 2.2).
double micromodulus(double delta) { return 12.0 * E / (pi * std::pow(delta, 4)); }

// A simple cubic block of PD points, nx*ny*nz cells of spacing dx, real masses rho*dx^3.
std::string block(double dx, int nx, int ny, int nz, const std::string &pair_style,
                  const std::string &pair_coeff, const std::string &boundary = "s s s", int ntypes = 1)
{
  return fmt::format(R"(
units si
atom_style peri
atom_modify map array
boundary {6}
lattice sc {0}
region box block 0 {1} 0 {2} 0 {3}
create_box {7} box
create_atoms 1 box
set group all volume {4}
set group all mass {5}
pair_style {8}
{9}
)",
                     dx, nx, ny, nz, dx * dx * dx, rho * dx * dx * dx, boundary, ntypes, pair_style, pair_coeff);
}

// PD points on the x axis at the given positions, each of volume V (the stock material).
std::string points_on_x(const std::vector<double> &xs, double V, double delta, const std::string &coeff_extra)
{
  std::string atoms;
  for (double x : xs) atoms += fmt::format("create_atoms 1 single {} 0 0 units box\n", x);
  return PDEM::test::pd_deck_header() + fmt::format(R"(region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_box 1 box
{0}set group all volume {1}
set group all mass {2}
pair_style pdem/pmb {3} partial_volume no
pair_coeff 1 1 E {4} rho {5} {6}
thermo_style custom step pe
)",
                     atoms, V, rho * V, delta, E, rho, coeff_extra);
}

// Two PD points at distance r0 along x, each of volume V.
std::string two_points(double r0, double V, double delta, const std::string &coeff_extra)
{
  return points_on_x({0.0, r0}, V, delta, coeff_extra);
}

// Share of point i's family (reference positions x0, horizon delta, equal volumes, no partial
// volumes) whose partner j satisfies lost(j): what its damage must be when those bonds are gone.
template <class Lost> double family_share(const std::vector<double> &x0, int i, double delta, Lost lost)
{
  int family = 0, gone = 0;
  const int N = static_cast<int>(x0.size() / 3);
  for (int j = 0; j < N; j++) {
    if (j == i) continue;
    double r2 = 0.0;
    for (int d = 0; d < 3; d++) r2 += std::pow(x0[3 * j + d] - x0[3 * i + d], 2);
    if (std::sqrt(r2) > delta) continue;
    family++;
    gone += lost(j) ? 1 : 0;
  }
  EXPECT_GT(family, 0) << "atom " << i + 1;
  return family ? double(gone) / family : 0.0;
}

// The 6 x 6 x 6-cell brittle block of the damage tests, horizon 2.0001 dx, damage computed.
std::string damage_block(double dx)
{
  return block(dx, 6, 6, 6, fmt::format("pdem/pmb {} partial_volume no", 2.0001 * dx),
               fmt::format("pair_coeff 1 1 E {} rho {} s0 1e-3", E, rho)) +
      "compute dmg all pdem/damage/atom\n";
}

double total(const std::vector<double> &v, int col, int ncol)
{
  double s = 0.0;
  for (size_t k = col; k < v.size(); k += ncol) s += v[k];
  return s;
}

}    // namespace

// Force and energy of one bond: f = c s V_i V_j, w = 1/2 c s^2 xi V_i V_j.
TEST(PairPMB, SingleBondForceAndEnergyMatchTheFormula)
{
  const double r0 = 0.001, V = 1e-9, delta = 0.0015, s = 2.0e-4;
  LammpsSession lmp;
  lmp.run(two_points(r0, V, delta, "s0 1e-3"));
  lmp.run("run 0");    // builds the family from this reference configuration
  EXPECT_NEAR(lmp.thermo("pe"), 0.0, 1e-30);
  lmp.run(fmt::format("set atom 2 x {}\nrun 0", r0 * (1.0 + s)));
  const double c = micromodulus(delta);
  const auto f = lmp.gather("f", 3);
  // Tolerance: round-off only (a handful of operations on numbers of order 1).
  EXPECT_NEAR(f[0], c * s * V * V, 1e-12 * c * s * V * V);    // atom 1 pulled towards atom 2 (+x)
  EXPECT_NEAR(f[3], -c * s * V * V, 1e-12 * c * s * V * V);
  EXPECT_NEAR(f[1], 0.0, 1e-20);
  const double w = 0.5 * c * s * s * r0 * V * V;
  EXPECT_NEAR(lmp.thermo("pe"), w, 1e-9 * w);
  // Compression pushes the points apart.
  lmp.run(fmt::format("set atom 2 x {}\nrun 0", r0 * (1.0 - s)));
  EXPECT_NEAR(lmp.gather("f", 3)[0], -c * s * V * V, 1e-9 * c * s * V * V);
}

// Forces are minus the gradient of the energy: central differences on a perturbed lattice.
TEST(PairPMB, ForcesAreMinusTheEnergyGradient)
{
  const double dx = 0.001, delta = 3.0001 * dx;
  LammpsSession lmp;
  lmp.run(block(dx, 5, 5, 5, fmt::format("pdem/pmb {}", delta),
                fmt::format("pair_coeff 1 1 E {} rho {} s0 0.5", E, rho)));
  lmp.run("thermo_style custom step pe\nrun 0");
  // A random deformation of about 1% strain, well inside the unbroken range (s0 = 0.5).
  lmp.run("displace_atoms all random 1e-5 1e-5 1e-5 4711 units box\nrun 0");
  const auto x = lmp.gather("x", 3);
  const auto f = lmp.gather("f", 3);
  const double h = 1e-9;    // 1e-6 dx: truncation error ~h^2 f''' is far below round-off here
  for (int atom : {1, 31, 63, 125}) {
    for (int d = 0; d < 3; d++) {
      const char *coord = d == 0 ? "x" : d == 1 ? "y" : "z";
      const double fd = PDEM::test::central_difference_force(lmp, atom, d, x[3 * (atom - 1) + d], h);
      const double analytic = f[3 * (atom - 1) + d];
      // Round-off of the energy difference: ~1e-16 * pe / h relative to forces of order 1e-2 N.
      EXPECT_NEAR(analytic, fd, 1e-5 * std::fabs(analytic) + 1e-9)
          << "atom " << atom << " component " << coord;
    }
  }
}

// Linear momentum is conserved to round-off, in an elastic run and in one where every bond
// breaks; total energy is conserved in the elastic run (velocity Verlet at 1/10 of the
// Silling-Askari limit). Random velocities from `velocity create 1.0` (1 K: k_B T per dof in "si"
// units) rescaled with `velocity scale T`: speeds sqrt(k_B T / m) with m = 2.75e-7 kg, so
// T = 2e16 K gives ~1 m/s (strains ~v / c_P ~ 3e-4, below s0 = 0.02: elastic) and T = 1e23 K
// ~2,200 m/s (every bond broken within 100 steps).
TEST(PairPMB, MomentumAndEnergyAreConserved)
{
  const int np = LammpsSession::world_size();
  for (const std::string precision : {"double", "mixed"})
    for (const bool elastic : {true, false}) {
      SCOPED_TRACE("precision " + precision + (elastic ? ", elastic" : ", every bond breaks"));
      const double dx = 0.0005, delta = 3.0002 * dx;
      LammpsSession lmp;
      lmp.run(block(dx, 8, 8, 8, fmt::format("pdem/pmb {} precision {}", delta, precision),
                    fmt::format("pair_coeff 1 1 E {} rho {} s0 0.02", E, rho)));
      lmp.run(R"(
velocity all create 1.0 12345 dist gaussian mom yes units box
fix nve all nve
compute pe all pe
compute ke all ke
compute rows all pair pdem/pmb
compute dmg all pdem/damage/atom
compute most all reduce max c_dmg
thermo_style custom step c_pe c_ke c_rows[2] c_most
thermo_modify norm no
)");
      lmp.run(fmt::format("velocity all scale {}\ntimestep 1.0e-8\nrun 0", elastic ? 2e16 : 1e23));
      const double e0 = lmp.global_compute("pe") + lmp.global_compute("ke");
      lmp.run("run 2000");
      const double most_damaged = lmp.global_compute("most");
      if (elastic) EXPECT_EQ(most_damaged, 0.0) << "the elastic run must break no bond";
      else EXPECT_GT(most_damaged, 1.0 - 1e-12) << "every bond must break";
      const auto v = lmp.gather("v", 3);
      const double m = rho * dx * dx * dx;    // every point has the same mass
      double p[3] = {0, 0, 0}, pscale = 0.0;
      for (size_t k = 0; k < v.size(); k++) p[k % 3] += m * v[k], pscale += m * std::fabs(v[k]);
      // Round-off of a sum of N terms over N_steps steps: well below 1e-11 of sum |m v| in double
      // (measured 1e-16). Mixed precision sums each point's row forces in single precision: each
      // bond's force is added to its two ends as the same float, but the two sums round apart, by
      // up to ~6e-8 of a point's bond forces per step; these roundings largely cancel between
      // points and steps (measured: 2e-9 of sum |m v| in the elastic run, where the speeds are
      // small against the forces, 3e-11 in the breaking one). Allow 1e-7, single precision's own
      // scale. The breaking run re-lists a broken block, whose rows no longer pay on 2 ranks; the
      // elastic one keeps its rows on 1 and 2 ranks.
      const double p_tol = precision == "double" ? 1e-11 : 1e-7;
      if (precision == "mixed" && (elastic || np == 1))
        EXPECT_GT(lmp.global_compute("rows", 1), 0.0) << "bonds in single-precision rows";
      for (double pk : p) EXPECT_NEAR(pk, 0.0, p_tol * pscale);
      const double e1 = lmp.global_compute("pe") + lmp.global_compute("ke");
      // Energy: velocity Verlet at dt ~ dt_crit/10 keeps the energy error to ~(omega dt)^2/24 ~ 1e-3.
      if (elastic) EXPECT_NEAR(e1, e0, 2e-3 * e0);
      std::printf("precision %s, %s: |p| / sum |m v| = %.2e %.2e %.2e, energy drift %.2e\n", precision.c_str(),
                  elastic ? "elastic" : "breaking", std::fabs(p[0]) / pscale, std::fabs(p[1]) / pscale,
                  std::fabs(p[2]) / pscale, (e1 - e0) / e0);
    }
}

// A bond breaks when and only when s > s0, and never heals; damage is the broken volume share.
TEST(PairPMB, BondBreaksOnlyAboveCriticalStretchAndNeverHeals)
{
  const double r0 = 0.001, V = 1e-9, delta = 0.0015, s0 = 1e-3;
  LammpsSession lmp;
  lmp.run(two_points(r0, V, delta, fmt::format("s0 {}", s0)));
  lmp.run("compute dmg all pdem/damage/atom\nrun 0");
  const double c = micromodulus(delta);
  // Just below s0 (by 1e-6 relative, far above round-off of the stretch, ~1e-16/s0): intact.
  lmp.run(fmt::format("set atom 2 x {:.17g}\nrun 0", r0 * (1.0 + s0 * (1.0 - 1e-6))));
  EXPECT_NEAR(lmp.gather("f", 3)[0], c * s0 * V * V, 1e-5 * c * s0 * V * V);
  EXPECT_EQ(lmp.gather("c_dmg", 1)[0], 0.0);
  // Just above: broken, no force, both points fully damaged (their only bond is gone).
  lmp.run(fmt::format("set atom 2 x {:.17g}\nrun 0", r0 * (1.0 + s0 * (1.0 + 1e-6))));
  EXPECT_EQ(lmp.gather("f", 3)[0], 0.0);
  EXPECT_EQ(lmp.gather("c_dmg", 1)[0], 1.0);
  EXPECT_EQ(lmp.gather("c_dmg", 1)[1], 1.0);
  // Back to a small stretch: still broken.
  lmp.run(fmt::format("set atom 2 x {:.17g}\nrun 0", r0 * (1.0 + 0.5 * s0)));
  EXPECT_EQ(lmp.gather("f", 3)[0], 0.0);
  EXPECT_EQ(lmp.thermo("pe"), 0.0);
}

// Pull the top half of a block away: every bond crossing the cut breaks, and the damage of each
// point equals the share of its family (counted here by brute force) that crossed the cut.
TEST(PairPMB, DamageIsTheBrokenShareOfTheFamily)
{
  const double dx = 0.001, delta = 2.0001 * dx;
  LammpsSession lmp;
  lmp.run(damage_block(dx) + "run 0");
  const auto x0 = lmp.gather("x", 3);
  const double cut = 2.5 * dx;    // between lattice planes z = 2 dx and z = 3 dx
  lmp.run(fmt::format("region top block INF INF INF INF {} INF units box\ngroup top region top\n"
                      "displace_atoms top move 0 0 {} units box\nrun 0", cut, 0.1 * dx));
  const auto damage = lmp.gather("c_dmg", 1);
  const int N = lmp.natoms();
  for (int i = 0; i < N; i++) {
    const double crossing = family_share(x0, i, delta, [&](int j) { return (x0[3 * i + 2] < cut) != (x0[3 * j + 2] < cut); });
    // Equal volumes, no partial volumes: the broken volume share is a count ratio (round-off only).
    EXPECT_NEAR(damage[i], crossing, 1e-12) << "atom " << i + 1;
  }
}

// Longitudinal plane wave in a periodic box. Prediction: the linearised bond-based PD dispersion
// relation on this very lattice (Silling 2000; e.g. Bobaru et al., "Handbook of Peridynamic
// Modeling", ch. on waves): rho w^2 = sum_j c beta_j V_j (xi_x^2/|xi|^3) (1 - cos(k xi_x)),
// evaluated here by summing over the lattice family, independently of the pair style. Its long-wave
// limit is the continuum P-wave speed sqrt((lambda + 2 mu)/rho) = sqrt(1.2 E / rho) (nu = 1/4).
TEST(PairPMB, PlaneWaveSpeedMatchesThePeridynamicDispersionRelation)
{
  const double dx = 0.001, delta = 3.0 * dx;
  const int nx = 40, ny = 8, nz = 8;    // periodic images need more than twice the reach (3.5 dx)
  const double L = nx * dx, k = 2.0 * pi / L, amplitude = 1e-7;
  LammpsSession lmp;
  lmp.run(block(dx, nx, ny, nz, fmt::format("pdem/pmb {}", delta),
                fmt::format("pair_coeff 1 1 E {} rho {} s0 0.1", E, rho), "p p p"));
  lmp.run("fix nve all nve\nrun 0");
  const auto X = lmp.gather("x", 3);

  // Prediction from the lattice sum with the documented partial-volume factor.
  const double c = micromodulus(delta), V = dx * dx * dx;
  double rho_w2 = 0.0;
  for (int a = -4; a <= 4; a++)
    for (int b = -4; b <= 4; b++)
      for (int e = -4; e <= 4; e++) {
        const double r = dx * std::sqrt(double(a * a + b * b + e * e));
        if (r == 0.0) continue;
        const double beta = r <= delta - 0.5 * dx ? 1.0 : r > delta + 0.5 * dx ? 0.0 : (delta + 0.5 * dx - r) / dx;
        const double xi_x = a * dx;
        rho_w2 += c * beta * V * (xi_x * xi_x / (r * r * r)) * (1.0 - std::cos(k * xi_x));
      }
  const double omega = std::sqrt(rho_w2 / rho), speed_pd = omega / k;
  const double speed_continuum = std::sqrt(1.2 * E / rho);
  // The lattice model is within a few percent of the continuum at this resolution.
  EXPECT_NEAR(speed_pd, speed_continuum, 0.05 * speed_continuum);

  // Standing wave u = A sin(kX) released from rest: the modal amplitude goes as cos(w t).
  lmp.run(fmt::format("variable ux atom {}*sin({}*x)\ndisplace_atoms all move v_ux 0 0 units box", amplitude, k));
  const double period = 2.0 * pi / omega, dt = period / 1000.0;
  lmp.run(fmt::format("timestep {}", dt));
  auto modal = [&]() {
    const auto x = lmp.gather("x", 3);
    double q = 0.0;
    for (size_t i = 0; i < x.size() / 3; i++) {
      double u = x[3 * i] - X[3 * i];
      u -= L * std::round(u / L);
      q += u * std::sin(k * X[3 * i]);
    }
    return q;
  };
  std::vector<double> crossings;
  double q_prev = modal(), t = 0.0;
  while (t < 1.3 * period) {
    lmp.run("run 5 pre no post no");
    const double q = modal();
    if ((q_prev > 0.0) != (q > 0.0)) crossings.push_back(t + 5 * dt * q_prev / (q_prev - q));
    q_prev = q;
    t += 5 * dt;
  }
  ASSERT_GE(crossings.size(), 3u);
  const double measured_period = crossings[2] - crossings[0];
  if (lmp.rank() == 0)
    std::printf("plane wave: lattice PD speed %.2f m/s, continuum %.2f m/s, measured %.2f m/s\n", speed_pd,
                speed_continuum, L / measured_period);
  // Linear interpolation of the crossings over 5-step intervals and Verlet's phase error
  // ((w dt)^2/24 ~ 2e-6) keep the period error near 1e-4; 0.2% leaves room for the small
  // nonlinearity of the finite amplitude (strain 1.6e-5).
  EXPECT_NEAR(measured_period, period, 2e-3 * period);
}

// Elastic-perfectly-plastic bond (Walayat et al. 2023, eq. 6): loaded past the yield stretch and
// unloaded, the bond keeps the permanent set s_max - s_y.
TEST(PairPMB, PlasticBondKeepsItsPermanentSet)
{
  const double r0 = 0.001, V = 1e-9, delta = 0.0015, sy = 2e-4, smax = 5e-4;
  LammpsSession lmp;
  lmp.run(two_points(r0, V, delta, fmt::format("s0 1e-2 yield {}", sy)));
  lmp.run("run 0");
  const double c = micromodulus(delta), k = c * V * V, tol = 1e-6 * k * sy;
  auto force_at = [&](double s) {
    lmp.run(fmt::format("set atom 2 x {:.17g}\nrun 0", r0 * (1.0 + s)));
    return lmp.gather("f", 3)[0];
  };
  EXPECT_NEAR(force_at(0.5 * sy), k * 0.5 * sy, tol);      // elastic branch
  EXPECT_NEAR(force_at(smax), k * sy, tol);                // capped at c s_y
  EXPECT_NEAR(force_at(smax - sy), 0.0, tol);              // unloaded to the permanent set: no force
  EXPECT_NEAR(force_at(smax - 2 * sy), -k * sy, tol);      // elastic unloading down to -s_y
  // The yield is symmetric (the paper's Fig. 2: force non-zero in tension and compression):
  // back at the reference length the bond yields in compression, s_p becomes s_y.
  EXPECT_NEAR(force_at(0.0), -k * sy, tol);
  EXPECT_NEAR(force_at(sy), 0.0, tol);                     // the new permanent set
  EXPECT_NEAR(force_at(1.5 * sy), k * 0.5 * sy, tol);      // elastic again about it
}

// Two types with the same bulk material and a weak interface: a uniform stretch between the two
// critical stretches breaks interface bonds only. Without the interface coefficient (averaged
// properties) nothing breaks. Stock PERI ignores per-type critical stretch (LAMMPS issue #984).
TEST(PairPMB, WeakInterfaceBreaksFirst)
{
  const double dx = 0.001, delta = 3.0001 * dx, s_bulk = 1e-3, s_interface = 2e-4;
  for (bool weak : {true, false}) {
    LammpsSession lmp;
    const std::string coeffs = fmt::format(
        "pair_coeff 1 1 E {0} rho {1} s0 {2}\npair_coeff 2 2 E {0} rho {1} s0 {2}\n{3}", E, rho, s_bulk,
        weak ? fmt::format("pair_coeff 1 2 s0 {}", s_interface) : "");
    lmp.run(block(dx, 12, 4, 4, fmt::format("pdem/pmb {} partial_volume no", delta), "", "s s s", 2));
    lmp.run(fmt::format("region right block 5.5 INF INF INF INF INF\nset region right type 2\n{}", coeffs));
    lmp.run("compute dmg all pdem/damage/atom\nrun 0");
    const auto X = lmp.gather("x", 3);
    // Uniform stretch 5e-4 along x: bonds along x are stretched by exactly that.
    lmp.run("variable ux atom 5e-4*x\ndisplace_atoms all move v_ux 0 0 units box\nrun 0");
    const auto damage = lmp.gather("c_dmg", 1);
    const double interface_x = 5.5 * dx;
    int damaged_near = 0, damaged_far = 0;
    for (size_t i = 0; i < damage.size(); i++) {
      const bool near = std::fabs(X[3 * i] - interface_x) < delta;
      if (damage[i] > 0.0) (near ? damaged_near : damaged_far)++;
    }
    EXPECT_EQ(damaged_far, 0) << "bulk bonds must stay intact";
    if (weak) EXPECT_GT(damaged_near, 0) << "interface bonds must break";
    else EXPECT_EQ(damaged_near, 0) << "with averaged properties nothing breaks at this stretch";
  }
}

namespace {

// A block hit by a fast punch of its top-centre points: bonds break, damage spreads.
// `preamble`: commands that must precede the box (newton, processors).
std::string punched_block(const std::string &preamble, const std::string &coeff_extra = "",
                          const std::string &boundary = "s s s", const std::string &style_extra = "")
{
  const double dx = 0.0005, delta = 3.0002 * dx;
  return preamble + "\n" + block(dx, 16, 8, 8, fmt::format("pdem/pmb {} {}", delta, style_extra),
               fmt::format("pair_coeff 1 1 E {} rho {} s0 5e-4 {}", E, rho, coeff_extra), boundary) +
      R"(
compute dmg all pdem/damage/atom
region punch block 6 10 2 6 6 INF
group punch region punch
velocity punch set 0 0 -20 units box
fix nve all nve
timestep 1e-8
thermo_style custom step pe
)";
}

}    // namespace

// The same breaking run on 1 and on 2 ranks (split across the bonds), newton on and off.
// Tolerance: forces are summed in another order on 2 ranks, so positions differ by round-off,
// ~1e-16 of the 4 mm box per step, amplified by the dynamics; 1e-13 m is ~1e-10 of the spacing.
TEST(PairPMB, OneAndTwoRanksAgree)
{
  const int np = LammpsSession::world_size();
  if (np != 2) GTEST_SKIP() << "runs under mpirun -np 2 (ctest test_pair_pmb_np2)";
  PDEM::test::compare_one_and_all_ranks(
      [](LammpsSession &lmp, const std::string &preamble) {
        return run_and_snapshot(lmp, punched_block(preamble), "run 300");
      },
      [](const Snapshot &serial, const Snapshot &parallel, const std::string &newton) {
        PDEM::test::expect_same_sites(serial, parallel, 1e-13, newton);
      });
  // The same with the compression-raised critical stretch (alpha): per-point raises travel to
  // ghosts with atom style peri's s0.
  PDEM::test::compare_one_and_all_ranks(
      [](LammpsSession &lmp, const std::string &preamble) {
        return run_and_snapshot(lmp, punched_block(preamble, "alpha 0.25"), "run 300");
      },
      [](const Snapshot &serial, const Snapshot &parallel, const std::string &newton) {
        PDEM::test::expect_same_sites(serial, parallel, 1e-13, "alpha 0.25, " + newton);
      });
  // Plastic bonds on a block sliding through its periodic x boundary at 250 m/s (0.75 mm = 1.5
  // spacings in the run): points migrate between the ranks, and all are re-sorted every 10 steps,
  // so each bond's permanent set must travel with its points' family storage.
  PDEM::test::compare_one_and_all_ranks(
      [](LammpsSession &lmp, const std::string &preamble) {
        return run_and_snapshot(lmp, punched_block(preamble, "yield 3e-4", "p s s"),
                                "velocity all set 250 NULL NULL units box\ncompute unwrapped all property/atom xu yu zu\n"
                                "neigh_modify every 10 delay 0 check no\natom_modify sort 10 0.0007\nrun 300",
                                "c_unwrapped");
      },
      [](const Snapshot &serial, const Snapshot &parallel, const std::string &newton) {
        PDEM::test::expect_same_sites(serial, parallel, 1e-13, "yield 3e-4, sliding, " + newton);
      });
}

namespace {

// The punched block's 300-step breaking run with pair_style keywords `style_extra`: its snapshot,
// final energy and compute pair's c_rows[rows_column] (1: bonds in rows, 2: of them in single precision).
Snapshot punched_run(const std::string &coeff, const std::string &style_extra, int rows_column, double &pe,
                     double &row_bonds)
{
  LammpsSession lmp;
  const Snapshot snap = run_and_snapshot(lmp, punched_block("newton on", coeff, "s s s", style_extra),
                                         fmt::format("compute rows all pair pdem/pmb\nthermo_style custom step pe "
                                                     "c_rows[{}]\nrun 300",
                                                     rows_column));
  pe = lmp.thermo("pe");
  row_bonds = lmp.global_compute("rows", rows_column - 1);
  return snap;
}

}    // namespace

// Bonds that lattice points share are evaluated in rows (vectorised, partners at constant offsets)
// and the rest in the general list; `lattice_rows no` puts every bond in the list. Both must give
// the same breaking run: the same damage everywhere and positions equal to round-off (the forces
// are summed in another order; the tolerance of OneAndTwoRanksAgree), and the same energy to 1e-12.
// compute pair's c_rows[1] (bonds in rows) shows that rows carried most of the block's bonds.
TEST(PairPMB, LatticeRowsGiveTheListsRun)
{
  auto punched = [](const std::string &coeff, const std::string &rows, double &pe, double &row_bonds) {
    return punched_run(coeff, "lattice_rows " + rows, 1, pe, row_bonds);
  };
  // Elastic bonds, and with alpha (the rows then keep each point's compression raise too).
  for (const std::string coeff : {"", "alpha 0.25"}) {
    SCOPED_TRACE("coefficients: '" + coeff + "'");
    double pe_rows = 0.0, pe_list = 0.0, in_rows = 0.0, in_rows_off = 0.0;
    const Snapshot rows = punched(coeff, "yes", pe_rows, in_rows);
    const Snapshot list = punched(coeff, "no", pe_list, in_rows_off);
    PDEM::test::expect_same_sites(rows, list, 1e-13, "lattice rows against the list");
    EXPECT_NEAR(pe_rows, pe_list, 1e-12 * std::fabs(pe_list));
    // The block has 1,377 points and 82,841 bonds (sites 0..16 x 0..8 x 0..8): on one rank most must
    // be in rows (73,703; 65,000 needs the points at the block's faces in their lattice rows, with
    // holes where their partners are missing: without holes rows hold 58,166). Split across 2
    // ranks along x, a row's points next to the other rank have holes where their partners are
    // ghosts: rows hold 45,846 bonds (without holes rows were too short to form there).
    int np = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &np);
    EXPECT_GT(in_rows, np == 1 ? 65000.0 : 40000.0) << "bonds in lattice rows";
    EXPECT_EQ(in_rows_off, 0.0) << "lattice_rows no";
  }
}

namespace {

// A precision-mixed breaking run of the punched block against the same run in double, with the
// tolerances MixedPrecisionFollowsTheDoubleRun states: positions to 3e-8 m, at most 1% of the
// damaged points with another damage, energy to 1e-5.
void expect_mixed_follows_double(const Snapshot &mixed, const Snapshot &dbl, double pe_mixed, double pe_double,
                                 const std::string &what)
{
  double worst = 0.0;
  for (size_t k = 0; k < mixed.x.size(); k++) worst = std::max(worst, std::fabs(mixed.x[k] - dbl.x[k]));
  int damaged = 0, differ = 0;
  for (size_t k = 0; k < mixed.damage.size(); k++) {
    damaged += dbl.damage[k] > 0.0;
    differ += std::fabs(mixed.damage[k] - dbl.damage[k]) > 1e-12;
  }
  std::printf("%s: largest position difference %.3g m, %d of %d damaged points differ, pe %.3g relative\n",
              what.c_str(), worst, differ, damaged, (pe_mixed - pe_double) / pe_double);
  EXPECT_GT(damaged, 0) << "the scene must break bonds";
  EXPECT_LE(worst, 3e-8) << "largest position difference";
  EXPECT_LE(differ, damaged / 100) << "points whose damage differs";
  EXPECT_NEAR(pe_mixed, pe_double, 1e-5 * std::fabs(pe_double));
}

}    // namespace

// `precision mixed` evaluates the row bonds in single precision on displacements from x0. The
// punched block's breaking run must follow the double run: forces differ by ~1e-7 of themselves
// (single-precision rounding of the stretch, relative to the deformation), so positions, whose
// displacements here reach ~60 um, differ by ~1e-11 m when no break decision differs; a bond within
// ~1e-7 of its limit may break a step earlier or later, so a few points' damage may differ and
// positions near them by more: a bond force at s0 (c s0 V^2 = 0.13 N) missing for one step (1e-8 s)
// moves a point (2.75e-7 kg) by f dt t / m ~ 5e-9 m over the rest of the run (t ~ 1 us; measured
// with the AVX2 loop 2.4e-9 m without alpha, 2.5e-12 m with it; with the AVX-512 loop 2.0e-12 and
// 2.9e-12 m). Tolerances: 3e-8 m (6e-5 of the spacing: a few breaks a step off; a force error of
// 5e-4 of itself would move the punched points by more), at most 1% of the damaged points with
// another damage, energy to 1e-5. c_rows[2] counts the bonds in single-precision rows.
TEST(PairPMB, MixedPrecisionFollowsTheDoubleRun)
{
  auto punched = [](const std::string &coeff, const std::string &precision, double &pe, double &row_bonds) {
    return punched_run(coeff, "precision " + precision, 2, pe, row_bonds);
  };
  for (const std::string coeff : {"", "alpha 0.25"}) {
    SCOPED_TRACE("coefficients: '" + coeff + "'");
    double pe_mixed = 0.0, pe_double = 0.0, rows_mixed = 0.0, rows_double = 0.0;
    const Snapshot mixed = punched(coeff, "mixed", pe_mixed, rows_mixed);
    const Snapshot dbl = punched(coeff, "double", pe_double, rows_double);
    EXPECT_GT(rows_mixed, 40000.0) << "bonds in single-precision rows";
    EXPECT_EQ(rows_double, 0.0) << "bonds in single-precision rows with precision double";
    expect_mixed_follows_double(mixed, dbl, pe_mixed, pe_double, "coefficients '" + coeff + "'");
  }
}

// PDEM_ROWS_ISA names the row loop to use at most (portable, avx2, avx512). Another value is
// ignored with a warning that names the variable and the loop used, and the run goes on; the log
// line of the built bonds names the loop in either case.
TEST(PairPMB, UnknownRowLoopNameWarns)
{
  const std::string log = scratch_path("rows_isa.log");
  setenv("PDEM_ROWS_ISA", "AVX512", 1);
  {
    LammpsSession lmp;
    lmp.run("log " + log + "\n" + punched_block("newton on") + "run 10\nlog none");
  }
  unsetenv("PDEM_ROWS_ISA");
  if (LammpsSession::world_rank() != 0) return;
  const std::string text = PDEM::test::read_file(log);
  EXPECT_NE(text.find("WARNING: pair_style pdem/pmb: environment variable PDEM_ROWS_ISA=AVX512 is not portable, avx2 "
                      "or avx512; ignored (row loop "),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("bytes per bond; lattice-row loop "), std::string::npos);
}

// Mixed precision takes each row's reference bonds from x0; where x0 is not the configuration
// the families were built from (here the block was stretched by 0.1% in every direction with
// change_box before the first run, x0 stayed, so no bond is as long as its x0 step), no bond can
// join a row and every bond is evaluated in the list in double.
TEST(PairPMB, MixedPrecisionWithoutMatchingReferencePositionsKeepsTheList)
{
  // One session at a time: LAMMPS 4Feb2025 does not register a plugin's styles in a second
  // instance while the first one lives.
  Snapshot mixed, list;
  {
    LammpsSession lmp;
    mixed = run_and_snapshot(
        lmp, punched_block("newton on", "", "s s s", "precision mixed") + "change_box all x scale 1.001 y scale 1.001 z scale 1.001 remap\n",
        "compute rows all pair pdem/pmb\nthermo_style custom step pe c_rows[1] c_rows[2]\nrun 100");
    EXPECT_EQ(lmp.global_compute("rows", 0), 0.0) << "bonds in rows";
    EXPECT_EQ(lmp.global_compute("rows", 1), 0.0) << "bonds in single-precision rows";
  }
  {
    LammpsSession ref;
    list = run_and_snapshot(
        ref, punched_block("newton on", "", "s s s", "lattice_rows no") + "change_box all x scale 1.001 y scale 1.001 z scale 1.001 remap\n",
        "run 100");
  }
  PDEM::test::expect_same_sites(mixed, list, 0.0, "mixed without rows against the list", false);
}

// Mixed precision where x0 matches the families except at a few points: the points of one lattice
// plane through the punch's edge (x = 6, z >= 5: 35 points) are moved by up to 1e-6 m before the
// first run, so their bonds cannot join a row and stay in the list; the rows keep holes in their
// slots. When another bond of such a row and offset breaks, the row loop reports that offset, and
// only the bonds whose row flags went from 1 to 0 may be broken, not the list's bonds behind the
// holes. The breaking run must then follow the double one as MixedPrecisionFollowsTheDoubleRun
// does (the same tolerances; there all bonds are in rows). Breaking the list's bonds behind the
// holes as well gave 105 of the 1,357 damaged points another damage on 1 rank.
TEST(PairPMB, MixedPrecisionBreaksOnlyRowBondsWhenSomeBondsStayInTheList)
{
  auto nudged = [](const std::string &precision, double &pe, double &rows_mixed) {
    LammpsSession lmp;
    const Snapshot snap = run_and_snapshot(
        lmp, punched_block("newton on", "", "s s s", "precision " + precision) +
                 "region plane block 5.9 6.1 INF INF 4.9 INF\ngroup plane region plane\n"
                 "displace_atoms plane random 1e-6 1e-6 1e-6 5 units box\n",
        "compute rows all pair pdem/pmb\nthermo_style custom step pe c_rows[1] c_rows[2]\nrun 300");
    pe = lmp.thermo("pe");
    rows_mixed = lmp.global_compute("rows", 1);
    return snap;
  };
  double pe_mixed = 0.0, pe_double = 0.0, rows_mixed = 0.0, rows_double = 0.0;
  const Snapshot mixed = nudged("mixed", pe_mixed, rows_mixed);
  const Snapshot dbl = nudged("double", pe_double, rows_double);
  const int np = LammpsSession::world_size();
  // Measured: 51,896 on 1 rank (73,703 without the moved plane), 20,248 on 2.
  EXPECT_GT(rows_mixed, np == 1 ? 45000.0 : 15000.0) << "bonds in single-precision rows";
  expect_mixed_follows_double(mixed, dbl, pe_mixed, pe_double, "a plane moved off x0");
}

// Mixed precision through periodic wraps and re-listings. An elastic block (s0 2e-2: nothing
// breaks, so the rows survive every re-listing) slides through its periodic x boundary at 250 m/s
// (0.75 mm = 1.5 spacings in the run) while punched; points wrap and the list and rows are compiled
// again. The mixed run must follow the double one: nothing breaks, so only single-precision
// rounding separates them (~1e-7 of each row bond's force); over the run that moves the punched
// points (60 um) by well under 1e-8 m (measured: 2.4e-11 m on 1 rank). Tolerance 1e-8 m. What this
// does not reach: the anchors' image shift (x0 in the frame of the current image) matters only for
// points that wrapped, and those have their partners across the boundary as ghosts, so few of their
// bonds are in rows here (the same result without the shift). On 2 ranks the block's rows carry
// less than half of each rank's bonds (ghost bonds at both x ends), so there are no rows there.
TEST(PairPMB, MixedPrecisionFollowsPointsThroughAPeriodicBoundary)
{
  auto sliding = [](const std::string &precision, double &row_bonds) {
    LammpsSession lmp;
    const Snapshot snap = run_and_snapshot(
        lmp, punched_block("newton on", "s0 2e-2", "p s s", "precision " + precision),
        "velocity all set 250 NULL NULL units box\ncompute unwrapped all property/atom xu yu zu\n"
        "neigh_modify every 10 delay 0 check no\ncompute rows all pair pdem/pmb\n"
        "thermo_style custom step pe c_rows[2]\nrun 300",
        "c_unwrapped");
    row_bonds = lmp.global_compute("rows", 1);
    return snap;
  };
  double rows_mixed = 0.0, rows_double = 0.0;
  const Snapshot mixed = sliding("mixed", rows_mixed);
  const Snapshot dbl = sliding("double", rows_double);
  const int np = LammpsSession::world_size();
  if (np == 1) EXPECT_GT(rows_mixed, 40000.0) << "bonds in single-precision rows after the wraps";
  double worst = 0.0;
  for (size_t k = 0; k < mixed.x.size(); k++) worst = std::max(worst, std::fabs(mixed.x[k] - dbl.x[k]));
  std::printf("sliding: largest position difference %.3g m\n", worst);
  EXPECT_LE(worst, 1e-8) << "largest position difference";
}

// Single-precision displacements keep ~7 digits of |u| (pd/pmb_rows.h). Here the punched block is
// moved by 1 m along x before its first run (the families are built there; x0 stays where the atoms were
// created), so every displacement from x0 is ~1 m, whose float rounding (6e-8 m) is a quarter of a
// bond's elongation at s0 (0.5 mm x 5e-4 = 2.5e-7 m): counted from x0 the stretches would be off by
// up to 2.4e-4, half of s0 (checked: without the shift 859 of the 1,357 damaged points differ and
// positions by 2.7e-6 m; with it 0 and 2.4e-9 m, as without the move).
// The rows subtract the rank's mean displacement, so the run must follow the double run with the
// tolerances of MixedPrecisionFollowsTheDoubleRun (3e-8 m, 1% of damaged points, energy 1e-5),
// without a warning; in both precisions most bonds must be in rows (along x, 1 m from the origin,
// the lengths of like bonds differ by 7e-12: with a tolerance of 1e-12 no row formed). Moving the
// block's bottom half by 1 m along y instead (two bodies 1 m apart, no bond between them,
// both on each rank where 2 ranks split the block along x) leaves every point ~0.5 m from its rank's
// mean: that run must warn (once) that its stretches may be off.
TEST(PairPMB, MixedPrecisionFollowsABodyFarFromItsReferencePositions)
{
  auto moved = [](const std::string &group, const std::string &precision, double &pe, const std::string &log) {
    LammpsSession lmp;
    const std::string scene = punched_block("newton on", "", "s s s", "precision " + precision) +
        "region half block INF INF INF INF INF 3.5\ngroup half region half\n" +
        fmt::format("displace_atoms {} move {} units box\n", group, group == "all" ? "1.0 0 0" : "0 1.0 0");
    const Snapshot snap = run_and_snapshot(
        lmp, scene, fmt::format("compute rows all pair pdem/pmb\nthermo_style custom step pe c_rows[1] c_rows[2]\n"
                                "log {}\nrun 300\nlog none", log));
    pe = lmp.thermo("pe");
    std::printf("moved %s, %s: %g bonds in rows\n", group.c_str(), precision.c_str(),
                lmp.global_compute("rows", precision == "mixed" ? 1 : 0));
    // Rows form 1 m from the origin too (reference lengths alike to the coordinates' rounding):
    // on 1 rank most of the block's 82,841 bonds (measured: 73,703 moved, 60,427 for the two
    // bodies); on 2 ranks the rows where the ranks meet have holes, and on the rank whose rows
    // start there too few bonds (under half) form rows in this 17-plane block to keep them: 20,248
    // bonds in rows (45,846 unmoved, where the split falls one plane over; 37,665 for the two
    // bodies). Without the tolerance no bond was in a row.
    int np = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &np);
    EXPECT_GT(lmp.global_compute("rows", precision == "mixed" ? 1 : 0), np == 1 ? 60000.0 : 15000.0)
        << "bonds in rows (" << precision << ")";
    return snap;
  };
  auto warnings = [](const std::string &log) {
    const std::string text = PDEM::test::read_file(log);
    size_t count = 0;
    for (size_t at = text.find("precision mixed: step"); at != std::string::npos;
         at = text.find("precision mixed: step", at + 1))
      count++;
    return count;
  };
  const bool root = LammpsSession::world_rank() == 0;
  double pe_mixed = 0.0, pe_double = 0.0;
  const std::string log_mixed = scratch_path("far_mixed.log"), log_apart = scratch_path("far_apart.log");
  const Snapshot mixed = moved("all", "mixed", pe_mixed, log_mixed);
  const Snapshot dbl = moved("all", "double", pe_double, scratch_path("far_double.log"));
  expect_mixed_follows_double(mixed, dbl, pe_mixed, pe_double, "moved 1 m");
  if (root) EXPECT_EQ(warnings(log_mixed), 0u) << "one body moved as a whole needs no warning";
  double pe_apart = 0.0;
  moved("half", "mixed", pe_apart, log_apart);
  if (root) EXPECT_EQ(warnings(log_apart), 1u) << "two bodies 1 m apart: warned once";
}

// The permanent sets of plastic bonds live in the force loop's list during a run and are saved to
// the family storage before atoms move. The block slides through its periodic x boundary at
// 250 m/s (1.5 spacings in the run): re-neighboured every 10 steps, points wrap and the list is
// recompiled from the storage each time; that run must equal one that is never re-neighboured
// (its list compiled once; sliding does not change the bonds' images), to round-off (the
// tolerance of OneAndTwoRanksAgree). The punch is gentle (5 m/s, strain ~1.5e-3 against
// s0 = 1e-2) so that its bonds yield without breaking, then pulls back: unloading is where the
// sets matter.
TEST(PairPMB, PlasticSetsSurviveReneighbouring)
{
  auto punched = [](const std::string &neighbouring, const std::string &coeff = "s0 1e-2 yield 3e-4") {
    LammpsSession lmp;
    return run_and_snapshot(lmp, punched_block("newton on", coeff, "p s s"),
                            "velocity punch set 0 0 -5 units box\nvelocity all set 250 NULL NULL units box\n"
                            "compute unwrapped all property/atom xu yu zu\n" +
                                neighbouring + "\nrun 150\nvelocity punch set NULL NULL 5 units box\nrun 150",
                            "c_unwrapped");
  };
  const Snapshot once = punched("neigh_modify every 1000 delay 0 check no");
  const Snapshot often = punched("neigh_modify every 10 delay 0 check no");
  PDEM::test::expect_same_sites(once, often, 1e-13, "re-neighboured every 10 steps", false);
  // The sets must matter in this scene: without plasticity the punched zone ends elsewhere.
  const Snapshot elastic = punched("neigh_modify every 1000 delay 0 check no", "s0 1e-2");
  double apart = 0.0;
  for (size_t k = 0; k < once.x.size(); k++) apart = std::max(apart, std::fabs(once.x[k] - elastic.x[k]));
  EXPECT_GT(apart, 1e-8) << "plastic and elastic bonds must give different runs";
}

// A run split by write_restart / read_restart continues as the unbroken run: bond states,
// broken bonds and families come back from the restart file (and, with alpha, the per-point
// compression raises and the coefficient).
class PairPMBRestart : public ::testing::TestWithParam<std::string> {};

namespace {

// The punched block run for `total` steps with a restart file written at step `at`, and the same
// run continued from that file in a new session (`after`: commands before its run; `check` sees
// that session after it). Returns (straight, continued), keyed by the reference lattice sites.
std::pair<Snapshot, Snapshot> straight_and_restarted(const std::string &coeff, const std::string &style_extra, int at,
                                                     int total, const std::string &name, const std::string &after = "",
                                                     const std::function<void(LammpsSession &)> &check = {})
{
  const std::string files = scratch_path(name + ".*.restart");
  Snapshot straight;
  {
    LammpsSession lmp;
    straight = run_and_snapshot(lmp, punched_block("newton on", coeff, "s s s", style_extra),
                                fmt::format("restart {} {}\nrun {}", at, files, total));
  }
  // Reference positions of the same atoms (IDs are kept by the restart), from a fresh scene.
  std::vector<double> x0;
  {
    LammpsSession ref;
    ref.run(punched_block("newton on"));
    x0 = ref.gather("x", 3);
  }
  LammpsSession lmp;
  std::string file = files;
  file.replace(file.find('*'), 1, std::to_string(at));
  lmp.run("read_restart " + file + "\ncompute dmg all pdem/damage/atom\nfix nve all nve\n" + after);
  lmp.run(fmt::format("run {}", total - at));
  if (check) check(lmp);
  return {straight, site_snapshot(lmp, x0)};
}

}    // namespace

TEST_P(PairPMBRestart, ContinuesTheRun)
{
  const std::string extra = GetParam();
  // Written at step 150 inside one 300-step run: the straight run keeps its state in memory,
  // the restarted one has only what the file carries (the punch rebounds from ~2.5 us on, so
  // plastic bonds unload after the restart, where their sets matter).
  const auto [straight, continued] = straight_and_restarted(
      extra, "", 150, 300, "pmb" + std::to_string(extra.size()));
  // Atoms come back in another local order, so sums run in another order: round-off only.
  PDEM::test::expect_same_sites(straight, continued, 1e-13, "restart " + extra);
}

// The precision keyword comes back from a restart file: an elastic block (nothing breaks, so the
// rows compiled after read_restart are those of the straight run) keeps its single-precision rows
// (c_rows[2]) and continues as the straight run, to the round-off of the list's summation order.
TEST(PairPMB, MixedPrecisionComesBackFromARestartFile)
{
  const auto [straight, continued] = straight_and_restarted(
      "s0 2e-2", "precision mixed", 50, 100, "pmb_mixed",
      "compute rows all pair pdem/pmb\nthermo_style custom step pe c_rows[2]", [](LammpsSession &lmp) {
        EXPECT_GT(lmp.global_compute("rows", 1), 40000.0) << "bonds in single-precision rows after the restart";
      });
  PDEM::test::expect_same_sites(straight, continued, 1e-13, "restart with precision mixed", false);
}

INSTANTIATE_TEST_SUITE_P(PairPMB, PairPMBRestart,
                         ::testing::Values(std::string(), std::string("alpha 0.25"), std::string("s0 2e-3 yield 3e-4")));

// alpha (Silling & Askari 2005; stock peri/pmb): a bond's critical stretch rises by alpha times the
// compression of its ends' families, from the previous step. A chain A-B-C-D along x (spacing d,
// horizon 1.5 d: nearest-neighbour bonds only): A-B and C-D are first compressed by 1%, then B-C is
// stretched to 1.5 s0. With alpha = 0.25 each end of B-C has the raise 0.25 * 1% = 2.5e-3, so B-C
// must hold up to s0 + 2.5e-3 = 3e-3; without alpha it breaks at s0 = 5e-4.
TEST(PairPMB, CompressionRaisesTheCriticalStretch)
{
  const double d = 0.001, s0 = 5e-4;
  for (const bool with_alpha : {true, false}) {
    LammpsSession lmp;
    lmp.run(points_on_x({0.0, d, 2 * d, 3 * d}, 1e-9, 1.5 * d, fmt::format("s0 {} {}", s0, with_alpha ? "alpha 0.25" : "")) +
            "compute dmg all pdem/damage/atom\ngroup a id 1\ngroup d id 4\ngroup cd id 3 4\nrun 0");
    // Step 1: compress A-B and C-D by 1% (A and D move inwards); the raises are set from this.
    lmp.run(fmt::format("displace_atoms a move {} 0 0 units box\ndisplace_atoms d move {} 0 0 units box\nrun 0",
                        0.01 * d, -0.01 * d));
    // Step 2: stretch B-C to 1.5 s0 by moving C and D together (C-D stays compressed).
    lmp.run(fmt::format("displace_atoms cd move {} 0 0 units box\nrun 0", 1.5 * s0 * d));
    const auto damage = lmp.gather("c_dmg", 1);
    // B (atom 2) has two bonds: B-C intact -> damage 0, broken -> 1/2.
    if (with_alpha) {
      EXPECT_EQ(damage[1], 0.0) << "B-C holds: its critical stretch is raised to 3e-3";
      // Stretching B-C past the raised limit breaks it (A-B and C-D still compressed by 1%).
      lmp.run(fmt::format("displace_atoms cd move {} 0 0 units box\nrun 0\nrun 0", 2.0 * s0 * d + 2.5e-3 * d));
      EXPECT_EQ(lmp.gather("c_dmg", 1)[1], 0.5) << "B-C breaks past s0 + alpha * 1%";
    } else {
      EXPECT_EQ(damage[1], 0.5) << "without alpha B-C breaks at s0";
    }
  }
}

// Every malformed argument gives a LAMMPS error that names what is wrong.
TEST(PairPMB, BadInputGivesClearErrors)
{
  const std::string scene = block(0.001, 3, 3, 3, "pdem/pmb 0.003", "", "s s s", 2);
  const std::string good = fmt::format("E {} rho {} s0 1e-3", E, rho);
  PDEM::test::expect_errors(scene, {
      {"pair_style pdem/pmb", "expected 'pair_style pdem/pmb <horizon>"},
      {"pair_style pdem/pmb -1", "horizon (first argument) must be a positive length"},
      {"pair_style pdem/pmb abc", "horizon (first argument) must be a positive length, got 'abc'"},
      {"pair_style pdem/pmb 0.003 partial_volume maybe", "keyword partial_volume expects yes or no"},
      {"pair_style pdem/pmb 0.003 partial_volume", "keyword partial_volume needs a value"},
      {"pair_style pdem/pmb 0.003 colour red", "unknown keyword 'colour'"},
      {"pair_style pdem/pmb 0.003\npair_coeff 1 1 " + good + " alpha -0.1", "keyword alpha expects a number >= 0"},
      {"pair_style pdem/pmb 0.003 surface_correction maybe", "keyword surface_correction expects yes or no"},
      {"pair_style pdem/pmb 0.003 lattice_rows maybe", "keyword lattice_rows expects yes or no"},
      {"pair_style pdem/pmb 0.003 lattice_rows", "keyword lattice_rows needs a value"},
      {"pair_style pdem/pmb 0.003 precision single", "keyword precision expects double or mixed, got 'single'"},
      {"pair_style pdem/pmb 0.003 precision", "keyword precision needs a value (double or mixed)"},
      {"pair_style pdem/pmb 0.003 precision mixed lattice_rows no", "precision mixed applies to the bonds in lattice rows"},
      {"pair_coeff 1 1 E abc rho 2200 s0 1e-3", "keyword E expects a number (Young's modulus, pressure units), got 'abc'"},
      {"pair_coeff 1 1 E -1 rho 2200 s0 1e-3", "keyword E expects a positive number"},
      {"pair_coeff 1 1 E 1e9 rho 0 s0 1e-3", "keyword rho expects a positive number"},
      {"pair_coeff 1 1 E 1e9 rho 2200", "needs E, rho and one of s0 or G0"},
      {"pair_coeff 1 1 rho 2200 s0 1e-3", "needs E, rho and one of s0 or G0"},
      {"pair_coeff 1 1 E 1e9 rho 2200 s0", "keyword s0 needs a value"},
      {"pair_coeff 1 1 E 1e9 rho 2200 s0 1e-3 G0 10", "s0 or the fracture energy G0, not both"},
      {"pair_coeff 1 1 E 1e9 rho 2200 s0 1e-3 nu 0.3", "fixes Poisson's ratio at 1/4"},
      {"pair_coeff 1 1 E 1e9 rho 2200 s0 1e-3 yield 2e-3", "must be below the critical stretch"},
      {"pair_coeff 1 1 E 1e9 rho 2200 s0 1e-3 spin 1", "unknown keyword 'spin'"},
      {"pair_coeff 1 2 rho 2200", "rho is a property of one type"},
      {"pair_coeff 1 3 " + good, "Numeric index 3 is out of bounds"},
      {"pair_coeff 1 1 " + good + "\nrun 0", "All pair coeffs are not set"},
      {"pair_coeff * * " + good + "\nset group all mass 1.0\nrun 0", "has mass 1 but rho*volume"},
  });
  // Atom style and map.
  {
    LammpsSession lmp;
    const std::string err = lmp.error_of("units si\natom_style atomic\natom_modify map array\nlattice sc 0.001\n"
                                         "region b block 0 2 0 2 0 2\ncreate_box 1 b\ncreate_atoms 1 box\n"
                                         "mass 1 1e-6\npair_style pdem/pmb 0.003\npair_coeff * * " + good + "\nrun 0");
    EXPECT_NE(err.find("needs per-atom mass and volume: use 'atom_style peri'"), std::string::npos) << err;
  }
  {
    LammpsSession lmp;
    const std::string err = lmp.error_of("units si\natom_style peri\nlattice sc 0.001\nregion b block 0 2 0 2 0 2\n"
                                         "create_box 1 b\ncreate_atoms 1 box\npair_style pdem/pmb 0.003\n"
                                         "pair_coeff * * " + good + "\nrun 0");
    EXPECT_NE(err.find("needs an atom map"), std::string::npos) << err;
  }
}

// The bonded model other styles find (pd/bonded_model.h) is the pair style that exists: after
// pdem/pmb is replaced by another pair style, a compute that needs a bonded style says so instead
// of reaching the deleted one; defined again, pdem/pmb is found again.
TEST(PairPMB, BondedModelLeavesWithItsPairStyle)
{
  const double dx = 0.001;
  const std::string scene = block(dx, 4, 4, 4, fmt::format("pdem/pmb {}", 3.0001 * dx),
                                  fmt::format("pair_coeff 1 1 E {} rho {} s0 0.5", E, rho));
  {
    LammpsSession lmp;
    lmp.run(scene + "run 0\npair_style zero 0.001\npair_coeff * *");
    const std::string err = lmp.error_of("compute f all pdem/fragments\nthermo_style custom step c_f[1]\nrun 0");
    EXPECT_NE(err.find("needs pair style pdem/pmb or another bonded PD style"), std::string::npos) << err;
  }
  LammpsSession again;
  again.run(scene + "run 0\npair_style zero 0.001\npair_coeff * *\n" +
            fmt::format("pair_style pdem/pmb {}\npair_coeff 1 1 E {} rho {} s0 0.5\n", 3.0001 * dx, E, rho) +
            "compute f all pdem/fragments\nthermo_style custom step c_f[1]\nrun 0");
  EXPECT_EQ(again.global_compute("f", 0), 1.0) << "one intact body";
}

// A restart file whose pdem/pmb record has another layout version (as one written by another
// plugin version) stops read_restart with an error naming the layouts, instead of reading its
// coefficients shifted. The tag: "PD", style 1, version 1 (src/common/global_restart.h).
TEST(PairPMB, RestartFileOfAnotherLayoutIsRefused)
{
  const double dx = 0.001;
  const std::string err = PDEM::test::error_reading_another_layout(
      block(dx, 4, 4, 4, fmt::format("pdem/pmb {}", 3.0001 * dx), fmt::format("pair_coeff 1 1 E {} rho {} s0 0.5", E, rho)),
      std::int32_t{0x50440101});
  EXPECT_NE(err.find("pair pdem/pmb: the restart file holds this style's settings in layout 0x5044017e, but this "
                     "plugin reads layout 0x50440101"),
            std::string::npos)
      << err;
}

// The same for the bond families' storage (fix PDEM/BONDS), whose global record starts with its
// tag as a double ("PD", 3, version 1): a flipped low byte of the double is another layout.
TEST(PairPMB, BondStorageOfAnotherLayoutIsRefused)
{
  const double dx = 0.001;
  const std::string err = PDEM::test::error_reading_another_layout(
      block(dx, 4, 4, 4, fmt::format("pdem/pmb {}", 3.0001 * dx), fmt::format("pair_coeff 1 1 E {} rho {} s0 0.5", E, rho)),
      double{0x50440301});
  EXPECT_NE(err.find("the restart file holds the bond families in another layout"), std::string::npos) << err;
}

// The virial (pressure tensor) of a deformed block, from the global tally and from the per-atom
// tally (compute stress/atom), against a brute-force sum over bonds in the test:
// W_ab = -sum_bonds c s V^2 d_a d_b / |d|. Periodic, 6 x 6 x 6 points: the general list (f.r over
// local atoms plus ghost-bond corrections). Shrink-wrapped, 12 x 8 x 8: most bonds in lattice
// rows, whose virial is sum x_i f_i over row points, and the rest (and on 2 ranks those to
// ghosts, halved) per bond; and the same with the rows in single precision, whose forces are
// good to ~1e-7 of the bond forces: the f.r form multiplies that by |x| / |xi| (~10 here) and
// sums 1,053 points, so its tolerance is 1e-5 of the virial (measured: a few 1e-6).
TEST(PairPMB, VirialMatchesBruteForceSum)
{
  const double dx = 0.001, delta = 2.0001 * dx;
  const double V = dx * dx * dx, c = micromodulus(delta);
  struct Case {
    const char *boundary;
    int nx, ny, nz;
    const char *style_extra;
    double tolerance;
  };
  for (const Case &scene_case : {Case{"p p p", 6, 6, 6, "", 1e-9}, Case{"s s s", 12, 8, 8, "", 1e-9},
                                 Case{"s s s", 12, 8, 8, "precision mixed", 1e-5}}) {
    SCOPED_TRACE(std::string("boundary ") + scene_case.boundary + " " + scene_case.style_extra);
    const double tol = scene_case.tolerance;
    const bool periodic = scene_case.boundary[0] == 'p';    // the box (6 dx) exceeds twice the horizon
    const double Lx = scene_case.nx * dx, Ly = scene_case.ny * dx, Lz = scene_case.nz * dx;
    auto scene = [&](LammpsSession &lmp, const std::string &computes) {
      lmp.run(block(dx, scene_case.nx, scene_case.ny, scene_case.nz,
                    fmt::format("pdem/pmb {} partial_volume no {}", delta, scene_case.style_extra),
                    fmt::format("pair_coeff 1 1 E {} rho {} s0 0.5", E, rho), scene_case.boundary));
      lmp.run("run 0\ndisplace_atoms all random 2e-5 2e-5 2e-5 99 units box\ncompute rows all pair pdem/pmb\n" +
              computes + "\nthermo_style custom step pe c_p c_rows[1]\nrun 0");
    };
    std::vector<double> x, p_global(6);
    {
      LammpsSession lmp;
      scene(lmp, "compute p all pressure NULL virial");
      x = lmp.gather("x", 3);
      for (int k = 0; k < 6; k++) p_global[k] = lmp.global_compute("p", k);
      // 13 x 9 x 9 points, about 14,000 bonds: rows hold 12,699 on 1 rank, 4,863 on 2 (measured).
      int np = 1;
      MPI_Comm_size(MPI_COMM_WORLD, &np);
      if (periodic) EXPECT_EQ(lmp.global_compute("rows", 0), 0.0) << "bonds in rows";
      else EXPECT_GT(lmp.global_compute("rows", 0), np == 1 ? 10000.0 : 3000.0) << "bonds in rows";
      if (*scene_case.style_extra) EXPECT_EQ(lmp.global_compute("rows", 1), lmp.global_compute("rows", 0));
    }
    // Brute force from the positions, with the reference lattice giving the families.
    const int N = static_cast<int>(x.size() / 3);
    double W[6] = {0, 0, 0, 0, 0, 0};
    const double box[3] = {Lx, Ly, Lz};
    auto wrap = [&](double d, int k) { return periodic ? d - box[k] * std::round(d / box[k]) : d; };
    for (int i = 0; i < N; i++)
      for (int j = i + 1; j < N; j++) {
        double d[3], d0 = 0.0;
        for (int k = 0; k < 3; k++) {
          d[k] = wrap(x[3 * j + k] - x[3 * i + k], k);
          const double ref = dx * std::round(d[k] / dx);    // displacements (2e-5) << dx
          d0 += ref * ref;
        }
        d0 = std::sqrt(d0);
        if (d0 > delta) continue;
        const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        const double fr = c * ((r - d0) / d0) * V * V / r;
        const int a[6] = {0, 1, 2, 0, 0, 1}, b[6] = {0, 1, 2, 1, 2, 2};
        for (int k = 0; k < 6; k++) W[k] -= fr * d[a[k]] * d[b[k]];
      }
    // The shrink-wrapped box is the points' extent, whatever LAMMPS pads it by: the pressure
    // times the volume LAMMPS used is compared, through the volume from compute pressure's own
    // ratio of the two tallies below (both divide by the same volume).
    const double volume = Lx * Ly * Lz;
    // Round-off: the f.r form sums x_i f_i with |x| ~ L against bond terms ~ dx: ~1e-12 relative.
    const double scale = std::fabs(W[0]);
    LammpsSession per_atom;
    scene(per_atom, "compute p all pressure NULL virial\ncompute s all stress/atom NULL virial\n"
                    "compute ssum all reduce sum c_s[1] c_s[2] c_s[3] c_s[4] c_s[5] c_s[6]");
    // compute stress/atom is minus the per-atom virial (pressure * volume units), with no volume.
    for (int k = 0; k < 6; k++)
      EXPECT_NEAR(-per_atom.global_compute("ssum", k), W[k], 1e-9 * scale) << "stress/atom sum " << k;
    const double box_volume = periodic ? volume : -per_atom.global_compute("ssum", 0) / per_atom.global_compute("p", 0);
    for (int k = 0; k < 6; k++) {
      EXPECT_NEAR(p_global[k] * box_volume, W[k], tol * scale) << "global tally, component " << k;
      EXPECT_NEAR(per_atom.global_compute("p", k) * box_volume, W[k], 1e-9 * scale) << "per-atom tally, component " << k;
    }
  }
}

// Surface correction (volume method): a bond is stiffened by the mean of its ends' factors
// V_bulk / V_family. Two points with one bond: each family is one volume V, while a complete
// family on this simple cubic lattice (delta = 1.5 dx, no partial volumes) holds the 6 + 12 points
// with |n|^2 <= 2.25, so the force is 18 times the uncorrected one. In a periodic lattice every
// family is complete and the correction changes nothing.
TEST(PairPMB, SurfaceCorrectionScalesCutFamiliesOnly)
{
  const double r0 = 0.001, V = 1e-9, delta = 0.0015, s = 2.0e-4;
  {
    LammpsSession lmp;
    lmp.run(two_points(r0, V, delta, "s0 1e-3"));
    lmp.run("pair_style pdem/pmb 0.0015 partial_volume no surface_correction yes\n"
            "pair_coeff 1 1 E 22.35e9 rho 2200 s0 1e-3\nrun 0");
    lmp.run(fmt::format("set atom 2 x {}\nrun 0", r0 * (1.0 + s)));
    const double expected = micromodulus(delta) * s * V * V * 18.0;
    EXPECT_NEAR(lmp.gather("f", 3)[0], expected, 1e-10 * expected);
  }
  std::vector<double> forces[2];
  for (int corrected = 0; corrected < 2; corrected++) {
    LammpsSession lmp;
    const double dx = 0.001;
    lmp.run(block(dx, 8, 8, 8, fmt::format("pdem/pmb {} surface_correction {}", 3.0 * dx, corrected ? "yes" : "no"),
                  fmt::format("pair_coeff 1 1 E {} rho {} s0 0.5", E, rho), "p p p"));
    lmp.run("run 0\ndisplace_atoms all random 1e-5 1e-5 1e-5 123 units box\nrun 0");
    forces[corrected] = lmp.gather("f", 3);
  }
  double worst = 0.0, scale = 0.0;
  for (size_t k = 0; k < forces[0].size(); k++)
    worst = std::max(worst, std::fabs(forces[0][k] - forces[1][k])), scale = std::max(scale, std::fabs(forces[0][k]));
  // Complete families: factor 1 up to the round-off of the two family-volume sums (~1e-15).
  EXPECT_LE(worst, 1e-12 * scale);
}

namespace {

// Damage per atom ID from a dump (IDs need not be contiguous once atoms are deleted).
std::map<long, double> damage_by_id(LammpsSession &lmp, const std::string &file)
{
  lmp.run("write_dump all custom " + file + " id c_dmg modify sort id format float %.17g");
  std::map<long, double> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line) && line.rfind("ITEM: ATOMS", 0) != 0) {}
  long id = 0;
  double d = 0.0;
  while (in >> id >> d) out[id] = d;
  return out;
}

}    // namespace

// Deleting PD points ends their bonds (they were refused before: a deck could not evaporate
// debris): `delete_atoms ... compress no` between runs and `fix evaporate` during one. Each
// surviving point's damage must become the deleted share of its initial family, counted from the
// initial positions in the test (tolerance 1e-12: a count ratio up to round-off), and the run
// must go on with finite energies.
TEST(PairPMB, DeletedPointsEndTheirBonds)
{
  const double dx = 0.001, delta = 2.0001 * dx;
  LammpsSession lmp;
  lmp.run(damage_block(dx) + "fix nve all nve\ntimestep 1e-8\nrun 0");
  const auto x0 = lmp.gather("x", 3);
  const int N = lmp.natoms();

  // Between runs: the top layer (z > 4.5 dx).
  std::set<long> gone;
  for (int i = 0; i < N; i++)
    if (x0[3 * i + 2] > 4.5 * dx) gone.insert(i + 1);
  lmp.run(fmt::format("region top block INF INF INF INF {} INF units box\n"
                      "delete_atoms region top compress no\nrun 0", 4.5 * dx));
  ASSERT_EQ(lmp.natoms(), N - static_cast<int>(gone.size()));
  auto damage = damage_by_id(lmp, scratch_path("after_delete.dump"));
  for (const auto &[id, d] : damage)
    EXPECT_NEAR(d, family_share(x0, static_cast<int>(id - 1), delta, [&](int j) { return gone.count(j + 1) > 0; }), 1e-12)
        << "atom " << id;

  // During a run: fix evaporate removes every point of the next layer (3.5 dx < z < 4.5 dx), a
  // few per step, while the body vibrates from a small random velocity.
  int layer = 0;
  for (int i = 0; i < N; i++)
    if (x0[3 * i + 2] > 3.5 * dx && x0[3 * i + 2] < 4.5 * dx) gone.insert(i + 1), layer++;
  ASSERT_GT(layer, 0);
  lmp.run(fmt::format("velocity all create 1e16 4928 dist gaussian units box\n"
                      "region next block INF INF INF INF {} {} units box\n"
                      "fix evap all evaporate 1 7 next 1987\nrun {}\nunfix evap\nrun 10",
                      3.5 * dx, 4.5 * dx, layer / 7 + 10));
  ASSERT_EQ(lmp.natoms(), N - static_cast<int>(gone.size()));
  damage = damage_by_id(lmp, scratch_path("after_evaporate.dump"));
  for (const auto &[id, d] : damage)
    EXPECT_NEAR(d, family_share(x0, static_cast<int>(id - 1), delta, [&](int j) { return gone.count(j + 1) > 0; }), 1e-12)
        << "atom " << id;
  EXPECT_TRUE(std::isfinite(lmp.thermo("pe")) && std::isfinite(lmp.thermo("ke")) && lmp.thermo("ke") > 0.0);
}

// Atom IDs name the bond partners: a command that renumbers them (delete_atoms with its default
// compress yes, reset_atoms id) would tie bonds to the wrong points. It must be refused.
TEST(PairPMB, RenumberedAtomsAreRefused)
{
  const double dx = 0.001;
  LammpsSession lmp;
  lmp.run(block(dx, 4, 4, 4, "pdem/pmb 0.0020001", fmt::format("pair_coeff 1 1 E {} rho {} s0 1e-3", E, rho)));
  lmp.run("run 0");
  // The bottom layer holds the lowest IDs: compressing shifts every other ID.
  const std::string err = lmp.error_of(fmt::format("region bottom block INF INF INF INF INF {} units box\n"
                                                   "delete_atoms region bottom\nrun 0", 0.5 * dx));
  EXPECT_NE(err.find("atom IDs changed after the bond families were built"), std::string::npos) << err;
  EXPECT_NE(err.find("compress no"), std::string::npos) << err;
}

// On 2 ranks a partner that still exists but lies beyond the ghost cutoff is an error (it must not
// be mistaken for a deleted point): one corner point is moved across the bar, out of reach.
TEST(PairPMB, PartnerBeyondTheGhostCutoffIsAnError)
{
  const int np = LammpsSession::world_size();
  if (np != 2) GTEST_SKIP() << "runs under mpirun -np 2 (ctest test_pair_pmb_np2)";
  const double dx = 0.001;
  LammpsSession lmp;
  lmp.run("processors * 1 1\n" + block(dx, 16, 3, 3, "pdem/pmb 0.0020001",
                                       fmt::format("pair_coeff 1 1 E {} rho {} s0 1e-3", E, rho)));
  lmp.run("run 0");
  const std::string err = lmp.error_of("group one id 1\ndisplace_atoms one move 0.015 0 0 units box\nrun 0");
  EXPECT_NE(err.find("is an intact bond partner of a point on another rank but not within its ghost cutoff"),
            std::string::npos) << err;
}

// A fixed step above the Silling-Askari limit (about 1.4e-7 s for this material at dx = 0.5 mm,
// doc/pair_pdem_pmb.md) is warned about once at the run's set-up, naming both steps; a step below
// it, or fix pdem/adapt (which keeps the step below it), gives no warning.
TEST(PairPMB, FixedStepAboveTheStabilityLimitIsWarned)
{
  const double dx = 0.0005;
  struct Case {
    const char *setting;
    bool warned;
  };
  for (const Case &c : {Case{"timestep 4e-7", true}, Case{"timestep 5e-8", false},
                        Case{"timestep 4e-7\nfix dt all pdem/adapt 1 pd 0.8", false}}) {
    const std::string text = PDEM::test::log_of(
        block(dx, 4, 4, 4, fmt::format("pdem/pmb {}", 3.0001 * dx), fmt::format("pair_coeff 1 1 E {} rho {} s0 5e-4", E, rho)) +
        "fix nve all nve\n" + c.setting + "\nrun 0\nrun 0");
    if (LammpsSession::world_rank() != 0) continue;
    SCOPED_TRACE(c.setting);
    EXPECT_EQ(PDEM::test::occurrences(text, "timestep 4e-07 is above the PD stability limit"), c.warned ? 1u : 0u)
        << "once, then not again";
    EXPECT_EQ(PDEM::test::occurrences(text, "is above the PD stability limit"), c.warned ? 1u : 0u) << text;
  }
}

// An "unbreakable" critical stretch (s0 1e10) once set the ghost cutoff to horizon x 1e10 and hung
// a 2-rank run. Intact bonds are followed to a stretch of 1: the cutoff is 2 x horizon + skin
// (partial_volume no; LAMMPS's default skin in SI units, 0.001 m), and the run goes on, on any
// number of ranks. A horizon far larger than the box (10 m for a 4 mm block) is an error naming both.
TEST(PairPMB, UnbreakableBondsKeepABoundedGhostCutoff)
{
  const double dx = 0.001, delta = 3.0001 * dx;
  const std::string log = scratch_path("ghosts.log");
  {
    LammpsSession lmp;
    lmp.run("log " + log + "\n" +
            block(dx, 4, 4, 4, fmt::format("pdem/pmb {} partial_volume no", delta),
                  fmt::format("pair_coeff 1 1 E {} rho {} s0 1e10", E, rho)) +
            "velocity all create 1.0 4928459 dist gaussian\nfix nve all nve\ntimestep 1e-8\nrun 20\nlog none");
    EXPECT_EQ(lmp.thermo("step"), 20.0);
  }
  const std::string err = LammpsSession().error_of(
      block(dx, 4, 4, 4, "pdem/pmb 10", fmt::format("pair_coeff 1 1 E {} rho {} s0 5e-4", E, rho)) + "run 0");
  EXPECT_NE(err.find("more than 100 times the box"), std::string::npos) << err;
  if (LammpsSession::world_rank() != 0) return;
  const std::string text = PDEM::test::read_file(log);
  EXPECT_NE(text.find(fmt::format("ghost cutoff set to {:.6g}", 2.0 * delta + 0.001)), std::string::npos) << text;
}

// A horizon below the lattice spacing builds no bond: the body would fly apart as a gas. The run
// goes on (isolated PD points can be meant) with a warning that counts them and names the horizon
// and the spacing; a body with bonds everywhere gives no such warning.
TEST(PairPMB, PointsWithoutBondsAreCountedInAWarning)
{
  const double dx = 0.0005;
  for (const double delta : {0.4 * dx, 3.0002 * dx}) {
    const std::string text = PDEM::test::log_of(
        block(dx, 4, 4, 4, fmt::format("pdem/pmb {} partial_volume no", delta),
              fmt::format("pair_coeff 1 1 E {} rho {} s0 5e-4", E, rho)) +
        "fix nve all nve\ntimestep 1e-9\nrun 0");
    if (LammpsSession::world_rank() != 0) continue;
    if (delta < dx)
      EXPECT_NE(text.find("WARNING: pair pdem/pmb: 125 of 125 PD points have no bond within the horizon 0.0002 "
                          "(largest spacing V^(1/3) = 0.0005)"),
                std::string::npos)
          << text;
    else
      EXPECT_EQ(text.find("have no bond"), std::string::npos) << text;
  }
}

// Bonds broken before the list is compiled again (here: after read_restart, 300 steps into the
// punched block's breaking run, when 37% of its bonds are broken) are empty slots of the lattice
// rows, not holes that cut the rows short. Before, such a compile put every bond in the list
// once rows held less than half of them (the full-size brittle cylinder ran 3x slower from its
// first re-sort in the damage phase). Checked: the rows hold most intact bonds after the restart,
// and the continued run is the straight run to round-off (the tolerance of OneAndTwoRanksAgree).
TEST(PairPMB, RowsKeepTheirBondsWhenADamagedBodyIsListedAgain)
{
  double in_rows_after = 0.0, damage_sum = 0.0;
  const auto [straight, continued] = straight_and_restarted(
      "alpha 0.25", "", 300, 340, "pmb_damaged_rows",
      "compute rows all pair pdem/pmb\ncompute dsum all reduce sum c_dmg\nthermo_style custom step pe c_rows[1] c_dsum",
      [&](LammpsSession &lmp) {
        in_rows_after = lmp.global_compute("rows", 0);
        damage_sum = lmp.global_compute("dsum");
      });
  PDEM::test::expect_same_sites(straight, continued, 1e-13, "restart of a damaged block, rows compiled with broken bonds");
  std::printf("damage sum %.1f of 1377 points, bonds in rows after the restart %.0f\n", damage_sum, in_rows_after);
  ASSERT_GT(damage_sum, 300.0) << "the block must be badly damaged at the restart";
  // 73,703 of the intact block's 82,841 bonds are in rows (LatticeRowsGiveTheListsRun); with a
  // third of them broken, at least half of the block's bonds must still be row bonds.
  EXPECT_GT(in_rows_after, 0.5 * 82841 * (1.0 - damage_sum / 1377.0)) << "bonds in lattice rows after the restart";
}
