// pair_style pdem/short/range against stock LAMMPS peri/pmb's short-range force (the same law, in
// force per volume), and its conservation laws, ranks, restart and bad input.
#include "lammps_session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <string>
#include <vector>

using PDEM::test::LammpsSession;
using PDEM::test::scratch_path;

namespace {

constexpr double pi = 3.14159265358979323846;
// The stock PERI example's glass (E from its micromodulus c = 1.6863e22 at delta = 1.5001 mm).
constexpr double E = 22.35e9, rho = 2200.0, dx = 0.0005, delta = 3.0001 * dx, V = dx * dx * dx;

// 27 PD points on a grid of 4 spacings (beyond the horizon: no bonds), thrown at one another at
// ~50 m/s in a closed box; the lattice spacing dx sets the short-range distance 1.35 dx.
// `mass_line` sets the mass as each style wants it; `pair_lines` the force field.
std::string gas(const std::string &mass_line, const std::string &pair_lines, const std::string &preamble = "")
{
  std::string atoms;
  int id = 0;
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++)
      for (int c = 0; c < 3; c++) {
        id++;
        atoms += fmt::format("create_atoms 1 single {} {} {} units box\n", 4 * dx * a, 4 * dx * b, 4 * dx * c);
      }
  std::string speeds;
  for (int k = 1; k <= id; k++)    // a fixed pattern, the same in every deck
    speeds += fmt::format("set atom {} vx {} vy {} vz {}\n", k, 50.0 * std::sin(1.3 * k), 50.0 * std::cos(2.1 * k),
                          50.0 * std::sin(0.7 * k + 1.0));
  return preamble + fmt::format(R"(
units si
atom_style peri
atom_modify map array
boundary f f f
lattice sc {0}
region box block -0.004 0.008 -0.004 0.008 -0.004 0.008 units box
create_box 1 box
{1}set group all volume {2}
{3}
velocity all set 0 0 0 units box
{4}{5}
fix nve all nve
timestep 2e-8
)",
                                dx, atoms, V, mass_line, speeds, pair_lines);
}

const std::string ours = fmt::format("pair_style hybrid/overlay pdem/pmb {0} pdem/short/range\n"
                                     "pair_coeff 1 1 pdem/pmb E {1} rho {2} s0 5e-4\npair_coeff 1 1 pdem/short/range",
                                     delta, E, rho);
const std::string our_mass = fmt::format("set group all mass {}", rho * V);

std::vector<double> positions(LammpsSession &lmp) { return lmp.gather("x", 3); }

double largest_difference(const std::vector<double> &a, const std::vector<double> &b)
{
  double d = 0.0;
  for (size_t k = 0; k < a.size(); k++) d = std::max(d, std::fabs(a[k] - b[k]));
  return d;
}

// A lattice block (region 0..n spacings on each side), bonded by pdem/pmb and with the short-range
// force, its short-range energy as compute p.
std::string block(int n)
{
  return fmt::format(R"(units si
atom_style peri
atom_modify map array
boundary s s s
lattice sc {0}
region b block 0 {4} 0 {4} 0 {4}
create_box 1 b
create_atoms 1 region b
set group all volume {1}
set group all mass {2}
{3}
compute p all pair pdem/short/range
thermo_style custom step pe c_p
)",
                     dx, V, rho * V, ours, n);
}

// Squeezed to 0.85 of its size in x: lattice neighbours along x at 0.85 dx, inside 0.9 of it.
const std::string squeeze = "displace_atoms all ramp x 0 0 x 0 1 units box\nchange_box all x scale 0.85 remap\n";

}    // namespace

// The same gas under stock peri/pmb (pair_coeff c horizon s00 alpha, mass = density in rmass,
// forces per volume) and under pdem/pmb + pdem/short/range (real masses and forces): no bonds form,
// so only the short-range force acts, and the accelerations 15 c (d - r) V_j / (delta rho) are the
// same expression. Trajectories agree to round-off (1e-12 m after 3,000 steps with collisions).
TEST(PairShortRange, MatchesStockPeriPmb)
{
  const double c = 12.0 * E / (pi * std::pow(delta, 4));    // pdem/pmb's micromodulus (nu = 1/4)
  std::vector<double> stock, mine;
  {
    LammpsSession lmp;
    lmp.run(gas(fmt::format("set group all density {}", rho), fmt::format("pair_style peri/pmb\npair_coeff * * {} {} 5e-4 0", c, delta)) +
            "run 3000");
    stock = positions(lmp);
  }
  int collisions = 0;
  {
    LammpsSession lmp;
    lmp.run(gas(our_mass, ours) + "thermo_style custom step pe\nrun 0");
    for (int chunk = 0; chunk < 30; chunk++) {
      lmp.run("run 100 pre no post no");
      if (lmp.thermo("pe") > 0.0) collisions++;
    }
    mine = positions(lmp);
  }
  if (LammpsSession::world_rank() == 0)
    std::printf("stock vs pdem/short/range: largest position difference %.3e m, collisions seen in %d of 30 checks\n",
                largest_difference(stock, mine), collisions);
  EXPECT_GT(collisions, 0) << "no point ever came within the short-range distance: nothing was compared";
  EXPECT_LE(largest_difference(stock, mine), 1e-12);
  // Without the short-range force the points fly through one another: far from stock's paths.
  LammpsSession bonds_only;
  bonds_only.run(gas(our_mass, fmt::format("pair_style pdem/pmb {}\npair_coeff 1 1 E {} rho {} s0 5e-4", delta, E, rho)) +
                 "run 3000");
  EXPECT_GT(largest_difference(stock, positions(bonds_only)), 1e-6) << "the short-range force did not matter";
}

// Momentum is conserved to round-off (each pair's forces are equal and opposite) and energy to the
// Verlet error (the force is the slope of a potential): 1e-3 of the kinetic energy over the run.
TEST(PairShortRange, ConservesMomentumAndEnergy)
{
  LammpsSession lmp;
  lmp.run(gas(our_mass, ours) + "thermo_style custom step ke pe etotal\nrun 0");
  auto momentum = [&]() {
    const auto v = lmp.gather("v", 3);
    double p[3] = {0, 0, 0};
    for (size_t k = 0; k < v.size(); k++) p[k % 3] += rho * V * v[k];
    return std::vector<double>{p[0], p[1], p[2]};
  };
  const auto p0 = momentum();
  const double e0 = lmp.thermo("etotal"), ke0 = lmp.thermo("ke");
  double worst = 0.0, largest_pe = 0.0;
  for (int chunk = 0; chunk < 60; chunk++) {
    lmp.run("run 50 pre no post no");
    worst = std::max(worst, std::fabs(lmp.thermo("etotal") - e0));
    largest_pe = std::max(largest_pe, lmp.thermo("pe"));
  }
  const auto p1 = momentum();
  const double scale = rho * V * 50.0 * 27;
  for (int k = 0; k < 3; k++) EXPECT_NEAR(p1[k], p0[k], 1e-12 * scale) << "momentum component " << k;
  EXPECT_GT(largest_pe, 1e-3 * ke0) << "the points never pressed one another";
  EXPECT_LT(worst, 1e-3 * ke0) << "energy drift";
}

// A body at rest in its reference configuration feels nothing: its lattice neighbours sit at one
// spacing, beyond 0.9 of it. Squeezed to 0.85 of its size in x, it does.
TEST(PairShortRange, AnUndeformedBodyFeelsNothing)
{
  LammpsSession lmp;
  lmp.run(block(5) + "run 0");
  EXPECT_EQ(lmp.global_compute("p"), 0.0);
  lmp.run(squeeze + "run 0");
  EXPECT_GT(lmp.global_compute("p"), 0.0) << "neighbours pressed to 0.85 of a spacing repel";
}

TEST(PairShortRange, OneAndTwoRanksAgree)
{
  if (LammpsSession::world_size() != 2) GTEST_SKIP() << "runs under mpirun -np 2 (ctest test_pair_short_range_np2)";
  PDEM::test::compare_one_and_all_ranks(
      [](LammpsSession &lmp, const std::string &preamble) {
        lmp.run(gas(our_mass, ours, preamble) + "run 3000");
        return positions(lmp);
      },
      [](const std::vector<double> &serial, const std::vector<double> &parallel, const std::string &newton) {
        std::printf("1 vs 2 ranks (%s): largest difference %.3e\n", newton.c_str(), largest_difference(serial, parallel));
        EXPECT_LE(largest_difference(serial, parallel), 1e-12) << newton;
      });
}

// The style's settings and coefficients come back from a restart file (here alone, with its own k
// in place of pdem/pmb's): the continued run equals the straight one. Read with the defaults
// instead, it does not (the check can fail).
TEST(PairShortRange, RestartContinuesTheRun)
{
  const std::string file = scratch_path("short.restart");
  const double k = 15.0 * 12.0 * E / (pi * std::pow(delta, 5));
  const std::string settings = fmt::format("pair_style pdem/short/range factor 12 reach 0.8 1.4\npair_coeff 1 1 k {}", k);
  std::vector<double> straight;
  {
    LammpsSession lmp;
    lmp.run(gas(our_mass, settings) + "run 1500\nwrite_restart " + file + "\nrun 1500");
    straight = positions(lmp);
  }
  std::vector<double> again, defaults;
  {
    LammpsSession lmp;
    lmp.run("read_restart " + file + "\nfix nve all nve\nrun 1500");
    again = positions(lmp);
  }
  {
    LammpsSession lmp;
    lmp.run("read_restart " + file + fmt::format("\npair_style pdem/short/range spacing {}\npair_coeff 1 1 k {}\n", dx, k) +
            "fix nve all nve\nrun 1500");
    defaults = positions(lmp);
  }
  EXPECT_LE(largest_difference(straight, again), 1e-12);
  EXPECT_GT(largest_difference(straight, defaults), 1e-9) << "the settings did not matter: the test proves nothing";
}

// rerun uses Verlet's minimal set-up, which skips the pair styles' setup(): the stiffness is
// derived at the first force evaluation then. A squeezed block's energy read back from its dump
// equals the run's (it was 0 before).
TEST(PairShortRange, RerunSeesTheForce)
{
  const std::string dump = scratch_path("squeezed.dump");
  LammpsSession lmp;
  lmp.run(block(4) + "run 0");
  lmp.run(squeeze + "run 0\nwrite_dump all custom " + dump + " id x y z modify format float %.17g");
  const double direct = lmp.global_compute("p");
  ASSERT_GT(direct, 0.0);
  lmp.run("rerun " + dump + " dump x y z");
  EXPECT_NEAR(lmp.global_compute("p"), direct, 1e-12 * direct);
}

TEST(PairShortRange, BadInputGivesClearErrors)
{
  const std::string scene = "units si\natom_style peri\natom_modify map array\nlattice sc 0.0005\n"
                            "region b block 0 2 0 2 0 2\ncreate_box 2 b\ncreate_atoms 1 region b\n"
                            "set group all volume 1.25e-10\nset group all mass 2.75e-7\n";
  PDEM::test::expect_errors(scene, {
      {"pair_style pdem/short/range fast", "unknown keyword 'fast'"},
      {"pair_style pdem/short/range factor -1", "keyword factor expects a positive number"},
      {"pair_style pdem/short/range reach 0.9", "keyword reach needs a value"},
      {"pair_style pdem/short/range spacing", "keyword spacing needs a value"},
      {"pair_style pdem/short/range\npair_coeff 1 1 stiffness 3", "unknown keyword 'stiffness' (known: k)"},
      {"pair_style pdem/short/range\npair_coeff 1 1 k -3", "keyword k expects a positive number"},
      {"pair_style pdem/short/range\npair_coeff 1 1 k", "pair_coeff I J [k value]"},
      {"pair_style pdem/short/range\npair_coeff 1 1\npair_coeff 2 2\npair_coeff 1 2\nrun 0",
       "types 1 1 have no k and no bonded PD material"},
  });
  {
    LammpsSession lmp;
    const std::string err = lmp.error_of("units si\natom_style peri\natom_modify map array\nregion b block 0 1 0 1 0 1 "
                                         "units box\ncreate_box 1 b\ncreate_atoms 1 single 0.5 0.5 0.5 units box\n"
                                         "set group all volume 1e-9\npair_style pdem/short/range\npair_coeff 1 1 k 1e20\n"
                                         "run 0");
    EXPECT_NE(err.find("needs the lattice spacing l of its distance rule"), std::string::npos) << err;
  }
  {
    LammpsSession lmp;
    const std::string err = lmp.error_of("units si\natom_style sphere\nregion b block 0 1 0 1 0 1 units box\n"
                                         "create_box 1 b\npair_style pdem/short/range spacing 0.001\npair_coeff 1 1 k 1e20\n"
                                         "run 0");
    EXPECT_NE(err.find("needs per-atom volume and reference positions"), std::string::npos) << err;
  }
}
