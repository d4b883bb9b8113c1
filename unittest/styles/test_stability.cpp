// Guards against silent garbage: fix pdem/guard stops on non-finite values, naming atom and step;
// pair pdem/hertz/mindlin warns about an extreme overlap, naming the pair and step.
#include "lammps_session.h"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <string>

using PDEM::test::LammpsSession;
using PDEM::test::scratch_path;

namespace {

std::string two_spheres(double v, double dt)
{
  // R = 10 mm, 0.2 mm apart.
  return PDEM::test::two_sphere_scene(0.01, 2e-4, v, "pair_style pdem/hertz/mindlin\npair_coeff * * E 206e9 nu 0.28") +
      fmt::format("timestep {}\n", dt);
}

}    // namespace

TEST(Stability, GuardStopsOnANonFiniteForceNamingAtomAndStep)
{
  // The guard's error comes from the rank that owns the atom (error->one), which aborts an MPI job
  // by design: check the message in a serial run.
  int np = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &np);
  if (np > 1) GTEST_SKIP() << "error->one aborts a multi-rank job; checked in the serial run";
  LammpsSession lmp;
  lmp.run(two_spheres(1.0, 1e-7) + "fix g all pdem/guard 1\nrun 5");
  // An infinite external force on atom 2 from step 6 on.
  const std::string err = lmp.error_of("variable big atom (id==2)*1e308*10\nfix push all addforce v_big 0 0\nrun 5");
  // The force turns infinite in the set-up of the second run (step 5); the guard, checking after the
  // integrators moved the atoms, stops at step 6 on the velocity it produced, before LAMMPS's own
  // re-neighbouring check would fail with an anonymous "Non-numeric atom coords".
  EXPECT_NE(err.find("fix pdem/guard: step 6: atom 2 has a non-finite"), std::string::npos) << err;
}

TEST(Stability, GuardRejectsBadArguments)
{
  PDEM::test::expect_errors(two_spheres(1.0, 1e-7), {
      {"fix g all pdem/guard", "expected 'fix ID group pdem/guard N'"},
      {"fix g all pdem/guard 0", "expected 'fix ID group pdem/guard N'"},
      {"fix g all pdem/guard often", "expected 'fix ID group pdem/guard N'"},
  });
}

// A fixed step far too large for a 100 m/s steel impact (dt = 1e-4 s: 1 cm per step): the spheres
// run deep into each other and the contact style says so, once, naming the pair and the step.
TEST(Stability, ExtremeOverlapIsReportedNamingThePair)
{
  // The warning comes from the rank that evaluates the pair, and only rank 0 writes the log file.
  int np = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &np);
  if (np > 1) GTEST_SKIP() << "warnings of other ranks do not reach the log; checked in the serial run";
  const std::string log = scratch_path("overlap.log");
  LammpsSession lmp;
  // The spheres then fly out of the box: let LAMMPS drop them rather than stop.
  lmp.run(two_spheres(100.0, 1e-4) + "thermo_modify lost ignore\nlog " + log + "\nrun 3\nlog none");
  if (LammpsSession::world_rank() != 0) return;
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("pair pdem/hertz/mindlin: step"), std::string::npos) << text;
  EXPECT_NE(text.find("atoms 1 and 2 overlap by"), std::string::npos) << text;
  size_t count = 0;
  for (size_t at = text.find("overlap by"); at != std::string::npos; at = text.find("overlap by", at + 1)) count++;
  EXPECT_EQ(count, 1u) << "once per run (per rank), then suppressed";
}

namespace {

// A free brittle PD block (16 x 16 x 8 mm, dx = 1 mm, stock PERI material) hit by a steel sphere
// of radius R, with the adaptive step and the guard: the hard-case template. `sphere` gives the
// sphere's material line; `velocity` its velocity (m/s) components; `extra` more commands.
std::string hard_impact(double R, const std::string &sphere, const std::string &velocity, const std::string &extra,
                        const std::string &preamble = "")
{
  return fmt::format(R"({5}
units si
atom_style hybrid sphere peri
atom_modify map array
boundary s s s
comm_modify vel yes
neighbor 0.0001 multi
lattice sc 0.001
region box block -1 17 -1 17 -1 30
region target block 0 16 0 16 0 8
create_box 2 box
neigh_modify collection/type 2 1 2
create_atoms 1 region target
set type 1 diameter 0.001
set type 1 volume 1e-9
set type 1 mass 2.2e-6
create_atoms 2 single 0.0085 0.0085 {0} units box
set type 2 diameter {1}
set type 2 density 7833
set type 2 volume 1.0
group ball type 2
velocity ball set {2} units box
pair_style hybrid/overlay pdem/pmb 0.0030001 pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E 22.35e9 rho 2200 s0 5e-4
pair_coeff 1 1 pdem/hertz/mindlin E 22.35e9 nu 0.25 friction 0.3
pair_coeff 2 2 pdem/hertz/mindlin {3}
pair_coeff 1 2 pdem/hertz/mindlin restitution 0.9 friction 0.3
fix nve all nve/sphere
fix dt all pdem/adapt 1 pd 0.8 contact 30 displace 0.05 dtmin 1e-12
fix guard all pdem/guard 1
compute ke all ke
compute rke all erotate/sphere
compute pe all pe
compute dmg all pdem/damage/atom
compute maxdmg all reduce max c_dmg
thermo_style custom step time dt c_ke c_rke c_pe c_maxdmg atoms
thermo_modify norm no
timestep 1e-7
{4}
)",
                     0.008 + 0.0005 + R + 1e-5, 2 * R, velocity, sphere, extra, preamble);
}

struct Energies {
  double total, kinetic;
};

Energies energies(LammpsSession &lmp)
{
  const double ke = lmp.global_compute("ke") + lmp.global_compute("rke");
  return {ke + lmp.global_compute("pe"), ke};
}

double momentum_error(LammpsSession &lmp, double p0[3])
{
  const auto v = lmp.gather("v", 3), m = lmp.gather("rmass", 1);
  double worst = 0.0, scale = 0.0;
  for (int k = 0; k < 3; k++) {
    double p = 0.0;
    for (size_t i = 0; i < m.size(); i++) p += m[i] * v[3 * i + k], scale += m[i] * std::fabs(v[3 * i + k]);
    worst = std::max(worst, std::fabs(p - p0[k]));
  }
  return worst / scale;
}

void expect_bounded(const std::string &deck, double run_time, const char *what)
{
  LammpsSession lmp;
  lmp.run(deck + "\nrun 0");
  const Energies e0 = energies(lmp);
  const int atoms = lmp.natoms();
  double p0[3] = {0, 0, 0};
  {
    const auto v = lmp.gather("v", 3), m = lmp.gather("rmass", 1);
    for (size_t i = 0; i < m.size(); i++)
      for (int k = 0; k < 3; k++) p0[k] += m[i] * v[3 * i + k];
  }
  double t = 0.0, worst_energy = 0.0;
  while (t < run_time && !::testing::Test::HasFailure()) {
    lmp.run("run 200 pre no post no");
    t = lmp.thermo("time");
    worst_energy = std::max(worst_energy, energies(lmp).total / e0.total);
  }
  // No NaN (the guard would have stopped the run), no atom lost, energy never above the input
  // (bond breaking and damping only remove energy) beyond Verlet's error at 30 steps per contact
  // (~(pi/30)^2/8 ~ 1.4e-3), momentum conserved (a free body, no walls) to round-off.
  EXPECT_EQ(lmp.natoms(), atoms) << what;
  EXPECT_LT(worst_energy, 1.0 + 5e-3) << what;
  EXPECT_LT(momentum_error(lmp, p0), 1e-10) << what;
  if (LammpsSession::world_rank() == 0)
    std::printf("%s: t = %.3g s, max energy / input %.6f, max damage %.3f, dt now %.3g s\n", what, t, worst_energy,
                lmp.global_compute("maxdmg"), lmp.thermo("dt"));
}

}    // namespace

// 310 m/s (the paper's fastest) steel sphere into the brittle block: damage, fragments, contact of
// fragments, the adaptive step going down to resolve it.
TEST(Stability, HighSpeedImpactStaysBounded)
{
  expect_bounded(hard_impact(0.002, "E 205e9 nu 0.3", "0 0 -310", ""), 1.5e-5, "310 m/s impact");
}

// Grazing impact, 85 degrees from the normal, with friction: sliding and sticking along the face.
TEST(Stability, GrazingImpactWithFrictionStaysBounded)
{
  const double v = 50.0, angle = 85.0 * 3.14159265358979 / 180.0;
  expect_bounded(hard_impact(0.002, "E 205e9 nu 0.3",
                             fmt::format("{} 0 {}", v * std::sin(angle), -v * std::cos(angle)), ""),
                 3e-5, "grazing 85 deg impact");
}

// A very stiff sphere (aluminium oxide, 380 GPa) on the soft target, and a very soft sphere (1 GPa)
// on it: the adaptive step follows the stiffest contact either way.
TEST(Stability, StiffAndSoftContactsStayBounded)
{
  expect_bounded(hard_impact(0.002, "E 380e9 nu 0.23", "0 0 -100", ""), 1e-5, "380 GPa sphere");
  expect_bounded(hard_impact(0.002, "E 1e9 nu 0.3", "0 0 -100", ""), 2e-5, "1 GPa sphere");
}

// A sphere released at rest in exact contact above a lattice point (zero lever arm, zero
// tangential velocity), under gravity: nothing non-finite, it settles on the block.
TEST(Stability, SphereReleasedInExactContact)
{
  LammpsSession lmp;
  // Centre exactly above the point (8, 8, 8) mm at distance R + r: overlap exactly zero.
  lmp.run(hard_impact(0.002, "E 205e9 nu 0.3", "0 0 0", "") +
          "set group ball x 0.008 y 0.008 z $(0.008+0.0005+0.002)\nfix g ball gravity 9.81 vector 0 0 -1\nrun 500");
  const auto x = lmp.gather("x", 3);
  const size_t ball = x.size() / 3 - 1;
  EXPECT_NEAR(x[3 * ball], 0.008, 1e-12) << "no sideways drift from a zero lever arm";
  EXPECT_NEAR(x[3 * ball + 1], 0.008, 1e-12);
  EXPECT_LT(x[3 * ball + 2], 0.0105) << "it rests on the block";
}

// The 310 m/s hard case on 1 and on 2 ranks (newton on and off). Fragmentation amplifies
// round-off (a bond at its threshold breaks in one run and not in the other), so the comparison is
// on what the case is about: the sphere's exit velocity and the summed damage, within 1%.
TEST(Stability, HardCaseAgreesOnOneAndTwoRanks)
{
  int np = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &np);
  if (np != 2) GTEST_SKIP() << "runs under mpirun -np 2 (ctest test_stability_np2)";
  PDEM::test::compare_one_and_all_ranks(
      [](LammpsSession &lmp, const std::string &preamble) {
        lmp.run(hard_impact(0.002, "E 205e9 nu 0.3", "0 0 -310",
                            "compute dsum all reduce sum c_dmg\nthermo_style custom step time c_dsum", preamble));
        lmp.run("run 600");
        const auto v = lmp.gather("v", 3);
        return std::vector<double>{v[v.size() - 1], lmp.global_compute("dsum")};
      },
      [](const std::vector<double> &serial, const std::vector<double> &parallel, const std::string &newton) {
        std::printf("hard case 1 vs 2 ranks (%s): sphere v_z %.6f vs %.6f, damage sum %.4f vs %.4f\n", newton.c_str(),
                    serial[0], parallel[0], serial[1], parallel[1]);
        EXPECT_NEAR(parallel[0], serial[0], 0.01 * std::fabs(serial[0])) << newton;
        EXPECT_NEAR(parallel[1], serial[1], 0.01 * serial[1]) << newton;
      });
}
