// Guards against silent garbage: fix pdem/guard stops on non-finite values, naming atom and step;
// pair pdem/hertz/mindlin warns about an extreme overlap, naming the pair and step.
#include "lammps_session.h"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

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
  const int np = LammpsSession::world_size();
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
  const int np = LammpsSession::world_size();
  if (np > 1) GTEST_SKIP() << "warnings of other ranks do not reach the log; checked in the serial run";
  const std::string log = scratch_path("overlap.log");
  LammpsSession lmp;
  // The spheres then fly out of the box: let LAMMPS drop them rather than stop.
  lmp.run(two_spheres(100.0, 1e-4) + "thermo_modify lost ignore\nlog " + log + "\nrun 3\nlog none");
  if (LammpsSession::world_rank() != 0) return;
  const std::string text = PDEM::test::read_file(log);
  EXPECT_NE(text.find("pair pdem/hertz/mindlin: step"), std::string::npos) << text;
  EXPECT_NE(text.find("atoms 1 and 2 overlap by"), std::string::npos) << text;
  // No fix pdem/adapt here: the fixed step is the cause the warning names.
  EXPECT_NE(text.find("the time step is too large for this contact"), std::string::npos) << text;
  size_t count = 0;
  for (size_t at = text.find("overlap by"); at != std::string::npos; at = text.find("overlap by", at + 1)) count++;
  EXPECT_EQ(count, 1u) << "once per run (per rank), then suppressed";
}

namespace {

// A free brittle PD block (16 x 16 x top_mm mm, dx = 1 mm, stock PERI material) hit by a steel sphere
// of radius R, with the adaptive step and the guard: the hard-case template. `sphere` gives the
// sphere's material line; `velocity` its velocity (m/s) components; `extra` more commands.
std::string hard_impact(double R, const std::string &sphere, const std::string &velocity, const std::string &extra,
                        const std::string &preamble = "", int top_mm = 8, bool pd_contact = true)
{
  // Contact between PD points whose bonds are broken (fragments): on unless asked otherwise. Without
  // it the sphere-target pair names both materials itself (a steel sphere).
  const std::string pd_pd = pd_contact ? "pair_coeff 1 1 pdem/hertz/mindlin E 22.35e9 nu 0.25 friction 0.3" : "";
  const std::string sphere_target = pd_contact ? "" : "E 22.35e9 205e9 nu 0.25 0.3";
  return preamble + PDEM::test::pd_deck_header("hybrid sphere peri", "multi") + fmt::format(R"(lattice sc 0.001
region box block -1 17 -1 17 -1 30
region target block 0 16 0 16 0 {6}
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
{7}
pair_coeff 2 2 pdem/hertz/mindlin {3}
pair_coeff 1 2 pdem/hertz/mindlin restitution 0.9 friction 0.3 {8}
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
                     0.001 * top_mm + 0.0005 + R + 1e-5, 2 * R, velocity, sphere, extra, preamble, top_mm, pd_pd, sphere_target);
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

// What a hard case did: the smallest step fix pdem/adapt took (sampled every 100 steps), the largest
// damage at the end.
struct Outcome {
  double smallest_dt = HUGE_VAL, max_damage = 0.0;
};

// Runs `deck` for `run_time` (s) and checks the stability promises; `check` may look at the end state.
Outcome expect_bounded(const std::string &deck, double run_time, const char *what,
                       const std::function<void(LammpsSession &)> &check = {})
{
  Outcome outcome;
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
    lmp.run("run 100 pre no post no");
    t = lmp.thermo("time");
    worst_energy = std::max(worst_energy, energies(lmp).total / e0.total);
    outcome.smallest_dt = std::min(outcome.smallest_dt, lmp.thermo("dt"));
  }
  outcome.max_damage = lmp.global_compute("maxdmg");
  // No NaN (the guard would have stopped the run), no atom lost, energy never above the input
  // (bond breaking and damping only remove energy) beyond Verlet's error at 30 steps per contact
  // (~(pi/30)^2/8 ~ 1.4e-3), momentum conserved (a free body, no walls) to round-off.
  EXPECT_EQ(lmp.natoms(), atoms) << what;
  EXPECT_LT(worst_energy, 1.0 + 5e-3) << what;
  EXPECT_LT(momentum_error(lmp, p0), 1e-10) << what;
  if (LammpsSession::world_rank() == 0)
    std::printf("%s: t = %.3g s, max energy / input %.6f, max damage %.3f, dt now %.3g s\n", what, t, worst_energy,
                lmp.global_compute("maxdmg"), lmp.thermo("dt"));
  if (check) check(lmp);
  return outcome;
}

}    // namespace

// 310 m/s (the paper's fastest) steel sphere into the brittle block: damage, fragments, contact of
// fragments, the adaptive step going down to resolve it. Checked that it did: points fully
// damaged, and a step below half the deck's 1e-7 s (the PD limit at dx = 1 mm is about 2.8e-7 s,
// so the deck's step holds until the contact; a PD point's contact with the sphere at 310 m/s
// lasts about 1.7 us, 30 steps per half period need about 3e-8 s).
TEST(Stability, HighSpeedImpactStaysBounded)
{
  const Outcome o = expect_bounded(hard_impact(0.002, "E 205e9 nu 0.3", "0 0 -310", ""), 1.5e-5, "310 m/s impact");
  EXPECT_GT(o.max_damage, 0.99) << "the impact breaks every bond of some point";
  EXPECT_LT(o.smallest_dt, 0.5e-7) << "the adaptive step went down for the contact";
}

// Grazing impact, 85 degrees from the normal, with friction: sliding and sticking along the face.
TEST(Stability, GrazingImpactWithFrictionStaysBounded)
{
  const double v = 50.0, angle = 85.0 * 3.14159265358979 / 180.0;
  expect_bounded(hard_impact(0.002, "E 205e9 nu 0.3",
                             fmt::format("{} 0 {}", v * std::sin(angle), -v * std::cos(angle)), ""),
                 3e-5, "grazing 85 deg impact", [&](LammpsSession &lmp) {
                   // Friction acted: the sphere spins about y (it rolls along +x on the top face,
                   // omega_y > 0) and lost speed along the face.
                   const auto w = lmp.gather("omega", 3), u = lmp.gather("v", 3);
                   const size_t ball = w.size() / 3 - 1;
                   EXPECT_GT(w[3 * ball + 1], 1.0) << "the sphere spins (rad/s)";
                   EXPECT_LT(u[3 * ball], v * std::sin(angle)) << "it slowed along the face";
                 });
}

// A very stiff sphere (aluminium oxide, 380 GPa) on the soft target, and a very soft sphere (1 GPa)
// on it: the adaptive step follows the stiffest contact either way.
TEST(Stability, StiffAndSoftContactsStayBounded)
{
  const Outcome stiff = expect_bounded(hard_impact(0.002, "E 380e9 nu 0.23", "0 0 -100", ""), 1e-5, "380 GPa sphere");
  const Outcome soft = expect_bounded(hard_impact(0.002, "E 1e9 nu 0.3", "0 0 -100", ""), 2e-5, "1 GPa sphere");
  // The contact step scales as the contact time, (m*^2 / (R* E*^2 v))^(1/5): E* against the
  // 22 GPa target is about 22 times larger with the 380 GPa sphere than with the 1 GPa one, which
  // shortens the contact by 22^(2/5) ~ 3.4; the sampled steps must show it shorter.
  EXPECT_LT(stiff.smallest_dt, soft.smallest_dt) << "the stiffer contact takes the smaller step";
}

// A 310 m/s sphere through a thin plate (2 mm: three layers of points). It perforates; fragments
// fly out behind it and, with PD-PD contact on, hit each other and the plate. The same run without
// PD-PD contact ends elsewhere: the only difference is contact between fragments, so it happened.
TEST(Stability, PerforationOfAThinPlateWithCollidingFragments)
{
  std::vector<double> final_x[2];
  for (const bool pd_contact : {true, false}) {
    const char *what = pd_contact ? "perforation, PD-PD contact on" : "perforation, PD-PD contact off";
    expect_bounded(hard_impact(0.002, "E 205e9 nu 0.3", "0 0 -310", "", "", 2, pd_contact), 6e-5, what,
                   [&](LammpsSession &lmp) {
                     const auto x = lmp.gather("x", 3), v = lmp.gather("v", 3);
                     const size_t ball = x.size() / 3 - 1;
                     // The plate spans z = 0..2 mm; points have radius 0.5 mm, the sphere 2 mm.
                     EXPECT_LT(x[3 * ball + 2] + 0.002, -0.0005) << what << ": the sphere is through the plate";
                     EXPECT_LT(v[3 * ball + 2], 0.0) << what;
                     EXPECT_GT(v[3 * ball + 2], -310.0) << what << ": it lost speed to the plate";
                     int ejected = 0;
                     for (size_t i = 0; i < ball; i++) ejected += x[3 * i + 2] < -0.001;
                     EXPECT_GT(ejected, 10) << what << ": fragments below the plate";
                     if (LammpsSession::world_rank() == 0)
                       std::printf("%s: sphere v_z %.2f m/s, %d points ejected below the plate\n", what,
                                   v[3 * ball + 2], ejected);
                     final_x[pd_contact ? 0 : 1] = x;
                   });
  }
  ASSERT_EQ(final_x[0].size(), final_x[1].size());
  double largest = 0.0;
  for (size_t k = 0; k < final_x[0].size(); k++) largest = std::max(largest, std::fabs(final_x[0][k] - final_x[1][k]));
  // Fragments that touched moved by far more than round-off (1e-15 m) between the two runs.
  EXPECT_GT(largest, 1e-5) << "PD-PD contact changed nothing: no fragments collided";
}

// A whole layer of bonds fails at once: after the families are built, the upper half of a bar is
// moved 0.1 mm up in one go, stretching every bond across the cut by at least ~1e-2 (20 s0) and no
// other bond at all. In the next step exactly those bonds break, together; no force is left, so the
// halves stay at rest, or, set moving, move rigidly; the damage of each point is the share of its
// family that crosses the cut, counted here from the positions; the PD step limit never drops.
TEST(Stability, AWholeLayerOfBondsBreaksInOneStep)
{
  const double delta = 0.0030001, cut = 0.0055;
  LammpsSession lmp;
  lmp.run(fmt::format(R"(
units si
atom_style peri
atom_modify map array
boundary s s s
lattice sc 0.001
region box block 0 5 0 5 0 11
create_box 1 box
create_atoms 1 box
set group all volume 1e-9
set group all mass 2.2e-6
pair_style pdem/pmb {} partial_volume no
pair_coeff 1 1 E 22.35e9 rho 2200 s0 5e-4
fix nve all nve
fix dt all pdem/adapt 1 pd 0.8 dtmax 1e-6
fix guard all pdem/guard 1
compute dmg all pdem/damage/atom
compute ke all ke
compute pe all pe
thermo_style custom step dt c_ke c_pe
timestep 1e-8
run 0
)",
                      delta));
  const auto x0 = lmp.gather("x", 3);
  const double dt_intact = lmp.fix_vector("dt", 0);
  lmp.run(fmt::format("region upper block INF INF INF INF {} INF units box\ngroup upper region upper\n"
                      "displace_atoms upper move 0 0 0.0001 units box\nrun 1",
                      cut));
  const auto damage = lmp.gather("c_dmg", 1);
  const size_t n = x0.size() / 3;
  ASSERT_EQ(damage.size(), n);
  double worst = 0.0;
  int cut_points = 0;
  for (size_t i = 0; i < n; i++) {
    int family = 0, crossing = 0;
    for (size_t j = 0; j < n; j++) {
      if (j == i) continue;
      const double dx = x0[3 * j] - x0[3 * i], dy = x0[3 * j + 1] - x0[3 * i + 1], dz = x0[3 * j + 2] - x0[3 * i + 2];
      if (dx * dx + dy * dy + dz * dz > delta * delta) continue;
      family++;
      crossing += (x0[3 * i + 2] < cut) != (x0[3 * j + 2] < cut);
    }
    cut_points += crossing > 0;
    worst = std::max(worst, std::fabs(damage[i] - double(crossing) / family));
  }
  // Equal volumes and no partial volumes: damage = broken bonds / family size, exactly.
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(cut_points, 6 * 6 * 6) << "three layers on each side of the cut lose bonds";
  // What is left is rounding: the moved coordinates (~1e-2 m) carry ~1e-18 m errors, stretches of
  // ~1e-15 and forces of ~1e-11 N per bond. One bond surviving across the cut (s ~ 1e-2) would pull
  // with ~1e2 N: thirteen orders of magnitude between the two.
  EXPECT_LT(lmp.global_compute("ke"), 1e-24) << "no force survives the break";
  EXPECT_LT(std::fabs(lmp.global_compute("pe")), 1e-20) << "no bond left stretched";
  EXPECT_GE(lmp.fix_vector("dt", 0), dt_intact) << "fewer bonds never make the PD step smaller";

  // Set the upper half moving: it flies off as one rigid body, the lower half stays put.
  lmp.run("velocity upper set 0 0 1 units box\nrun 500");
  const auto v = lmp.gather("v", 3), x = lmp.gather("x", 3);
  double worst_v = 0.0;
  for (size_t i = 0; i < n; i++) {
    const double expected = x0[3 * i + 2] < cut ? 0.0 : 1.0;
    worst_v = std::max({worst_v, std::fabs(v[3 * i]), std::fabs(v[3 * i + 1]), std::fabs(v[3 * i + 2] - expected)});
  }
  // Rounding forces (above) give < 1e-9 m/s in 500 steps; one intact bond would give ~10 m/s.
  EXPECT_LT(worst_v, 1e-9) << "both halves move rigidly: no bond across the cut healed or pulled";
}

// A long run: 100,000 steps of a small elastic scene with every conservative force at work. A PD
// block (7 x 7 x 5 points, bottom layer held) vibrates from random initial velocities while a
// steel sphere bounces on it under a strong gravity (1e5 m/s^2: about ten bounces). Nothing
// dissipates (no damage, no damping, frictionless), so the total energy kinetic + rotational +
// bond + contact + gravity must not drift: velocity Verlet is symplectic for these forces and its
// energy error stays bounded, O((omega dt)^2), instead of growing.
TEST(Stability, LongRunDoesNotDriftInEnergy)
{
  LammpsSession lmp;
  lmp.run(PDEM::test::pd_deck_header("hybrid sphere peri", "bin") + R"(lattice sc 0.001
region box block -1 7 -1 7 -1 20
region target block 0 6 0 6 0 4
create_box 2 box
create_atoms 1 region target
set type 1 diameter 0.001
set type 1 volume 1e-9
set type 1 mass 2.2e-6
create_atoms 2 single 0.003 0.003 0.00701 units box
set type 2 diameter 0.004
set type 2 density 7833
set type 2 volume 1.0
group ball type 2
group block type 1
region floor block INF INF INF INF INF 0.5
group floor region floor
group free subtract block floor
velocity free create 5e18 4928 mom yes rot yes loop geom
velocity ball set 0 0 -0.5 units box
pair_style hybrid/overlay pdem/pmb 0.0030001 pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E 22.35e9 rho 2200 s0 1.0
pair_coeff 1 2 pdem/hertz/mindlin E 22.35e9 205e9 nu 0.25 0.3
pair_coeff 2 2 pdem/hertz/mindlin E 205e9 nu 0.3
fix nve all nve/sphere
fix hold floor setforce 0 0 0
fix g ball gravity 1e5 vector 0 0 -1
fix_modify g energy yes
fix guard all pdem/guard 1000
compute ke all ke
compute rke all erotate/sphere
compute pe all pe
variable etotal equal c_ke+c_rke+c_pe
thermo_style custom step c_ke c_pe v_etotal
thermo 10000
timestep 2e-8
run 0
)");
  // Gravity's potential energy depends on where z = 0 is: measure errors against the kinetic energy
  // the scene moves around instead (the largest seen), and follow the sphere's bounces.
  const double e0 = lmp.equal_variable("etotal");
  const int windows = 20, per_window = 5000, samples = 50;
  std::vector<double> window_mean;
  double worst = 0.0, kinetic_scale = 0.0, previous_vz = -1.0;
  int bounces = 0;
  for (int w = 0; w < windows && !::testing::Test::HasFailure(); w++) {
    double sum = 0.0;
    for (int k = 0; k < samples; k++) {
      lmp.run(fmt::format("run {} pre no post no", per_window / samples));
      const double e = lmp.equal_variable("etotal");
      sum += e;
      worst = std::max(worst, std::fabs(e - e0));
      kinetic_scale = std::max(kinetic_scale, lmp.global_compute("ke") + lmp.global_compute("rke"));
      const auto v = lmp.gather("v", 3);
      const double vz = v.back();
      bounces += previous_vz < 0.0 && vz > 0.0;
      previous_vz = vz;
    }
    window_mean.push_back(sum / samples);
  }
  const double drift = std::fabs(window_mean.back() - window_mean.front()) / kinetic_scale;
  if (LammpsSession::world_rank() == 0) {
    std::printf("long run: %d steps, %d bounces, largest kinetic energy %.4g J, max |E - E0| %.3g of it, "
                "drift first to last window %.3g of it\n",
                windows * per_window, bounces, kinetic_scale, worst / kinetic_scale, drift);
    for (int w = 0; w < windows; w++)
      std::printf("  window %2d: (mean E - E0) / scale = %+.3g\n", w, (window_mean[w] - e0) / kinetic_scale);
  }
  EXPECT_GE(bounces, 5) << "the sphere keeps bouncing: contact is exercised throughout";
  // Bounded error: Verlet's energy error is ~(omega dt)^2/8 of the energy in a mode of frequency
  // omega. dt = 2e-8 s is a thirteenth of this lattice's Silling-Askari step (sqrt(2 rho / sum c V/xi)
  // = 2.7e-7 s in the interior), so omega_max dt < 0.15 and the error < 3e-3 of the energy in the
  // stiffest modes; each bounce
  // spans > 100 steps (error < 1e-4 of it). 1e-2 of the kinetic scale bounds both.
  EXPECT_LT(worst / kinetic_scale, 1e-2);
  // No drift: the window means keep their (shadow-energy) offset; a growing error would move the last
  // window's mean by as much as the error itself. 1e-5 is twenty times below the offset seen here
  // (2e-4) and a hundred times above the window-to-window scatter (1e-7).
  EXPECT_LT(drift, 1e-5);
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
  const int np = LammpsSession::world_size();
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

// Two centres at the same position have no contact normal and no bond direction: both styles stop
// with an error naming the two atoms rather than skip them or divide by zero.
TEST(Stability, CoincidentPointsAreAClearError)
{
  const int np = LammpsSession::world_size();
  if (np > 1) GTEST_SKIP() << "error->one aborts a multi-rank job; checked in the serial run";
  {
    LammpsSession lmp;
    // gap = -2R puts both sphere centres at the origin.
    const std::string err = lmp.error_of(PDEM::test::two_sphere_scene(
        0.01, -0.02, 0.0, "pair_style pdem/hertz/mindlin\npair_coeff * * E 206e9 nu 0.28") + "run 1");
    EXPECT_NE(err.find("atoms 1 and 2 are at the same position"), std::string::npos) << err;
  }
  {
    LammpsSession lmp;
    const std::string err = lmp.error_of(PDEM::test::pd_deck_header() + R"(region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_box 1 box
create_atoms 1 single 0.001 0 0 units box
create_atoms 1 single 0.001 0 0 units box
set group all volume 1e-9
set group all mass 2.2e-6
pair_style pdem/pmb 0.003
pair_coeff 1 1 E 22.35e9 rho 2200 s0 5e-4
run 1
)");
    EXPECT_NE(err.find("PD points 1 and 2 coincide"), std::string::npos) << err;
  }
}

// The impact scene of the brittle cylinder in miniature (PD block, steel sphere, hybrid/overlay,
// neighbor multi, adaptive step, alpha) on 1 rank and on all ranks of the job (2, 4 or 8: ctest
// test_stability_np2, _np4, _np8; 4 and 8 oversubscribe a 2-core machine), split across the
// block, newton on and off. Slow enough that no bond breaks (checked): before the first break
// nothing amplifies round-off, so every point and the sphere must agree to round-off. Tolerance:
// forces are summed in another order on N ranks, ~1e-16 of the 18 mm box per step over ~300
// steps; 1e-13 m is 1e-10 of the spacing, and the sphere's velocity to 1e-11 of its 5 m/s.
TEST(Stability, ImpactAgreesOnOneAndManyRanksUntilTheFirstBondBreaks)
{
  const int np = LammpsSession::world_size();
  if (np < 2) GTEST_SKIP() << "runs under mpirun -np 2, 4 and 8 (ctest test_stability_np2/np4/np8)";
  struct Result {
    std::vector<double> x;    // every PD point, sorted by its initial position
    double sphere_vz = 0.0, max_damage = 0.0, contact_force = 0.0;
  };
  PDEM::test::compare_one_and_all_ranks(
      [](LammpsSession &lmp, const std::string &preamble) {
        lmp.run(hard_impact(0.002, "E 205e9 nu 0.3", "0 0 -5",
                            "pair_coeff 1 1 pdem/pmb E 22.35e9 rho 2200 s0 5e-4 alpha 0.25\n"
                            "compute fz all property/atom fz\n",
                            preamble));
        const auto x0 = lmp.gather("x", 3);
        lmp.run("run 320");    // the sphere touches at step ~220 and is stopped near step 330
        const auto x = lmp.gather("x", 3), v = lmp.gather("v", 3), fz = lmp.gather("c_fz", 1);
        const size_t n = x.size() / 3 - 1;    // the sphere is the last atom
        std::vector<size_t> order(n);
        std::iota(order.begin(), order.end(), 0);
        auto key = [&](size_t i) {
          return std::make_tuple(std::lround(x0[3 * i + 2] / 1e-5), std::lround(x0[3 * i + 1] / 1e-5),
                                 std::lround(x0[3 * i] / 1e-5));
        };
        std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key(a) < key(b); });
        Result r;
        for (size_t i : order)
          for (int d = 0; d < 3; d++) r.x.push_back(x[3 * i + d]);
        r.sphere_vz = v[3 * n + 2];
        r.contact_force = fz[n];
        r.max_damage = lmp.global_compute("maxdmg");
        return r;
      },
      [](const Result &serial, const Result &parallel, const std::string &newton) {
        ASSERT_EQ(serial.max_damage, 0.0) << "the comparison is meant for the run before the first break";
        ASSERT_GT(serial.contact_force, 0.0) << "the sphere must be in contact at the end";
        ASSERT_GT(serial.sphere_vz, -4.0) << "the contact must have slowed the sphere";
        ASSERT_EQ(parallel.x.size(), serial.x.size());
        double worst = 0.0;
        for (size_t k = 0; k < serial.x.size(); k++) worst = std::max(worst, std::fabs(parallel.x[k] - serial.x[k]));
        EXPECT_LT(worst, 1e-13) << newton;
        EXPECT_NEAR(parallel.sphere_vz, serial.sphere_vz, 1e-11 * 5.0) << newton;
        EXPECT_EQ(parallel.max_damage, 0.0) << newton;
      });
}
