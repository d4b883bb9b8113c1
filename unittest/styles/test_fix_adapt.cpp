// fix pdem/adapt: each limit against a formula computed here, clamping, elapsed time, bad input.
#include "lammps_session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

using PDEM::test::LammpsSession;

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double E = 22.35e9, rho = 2200.0;

std::string pd_block(double dx, int n, double delta, const std::string &fix)
{
  return fmt::format(R"(
units si
atom_style peri
atom_modify map array
boundary s s s
lattice sc {0}
region box block 0 {1} 0 {1} 0 {1}
create_box 1 box
create_atoms 1 box
set group all volume {2}
set group all mass {3}
pair_style pdem/pmb {4} partial_volume no
pair_coeff 1 1 E {5} rho {6} s0 1e-3
fix nve all nve
timestep 1e-3
{7}
)",
                     dx, n, dx * dx * dx, rho * dx * dx * dx, delta, E, rho,
                     fix.empty() ? fix : fix + "\nthermo_style custom step dt f_a[1] f_a[2] f_a[3]");
}

}    // namespace

// PD limit (Silling & Askari 2005): dt = safety * min_i sqrt(2 rho / sum_j c V_j / xi_ij); the
// smallest is an interior point, whose family sum is done here over the lattice. The limit grows
// once bonds break.
TEST(FixAdapt, PdLimitIsSillingAskari)
{
  const double dx = 0.001, delta = 3.0001 * dx, safety = 0.5;
  const double c = 12.0 * E / (pi * std::pow(delta, 4)), V = dx * dx * dx;
  double inverse_lengths = 0.0;
  for (int a = -3; a <= 3; a++)
    for (int b = -3; b <= 3; b++)
      for (int e = -3; e <= 3; e++) {
        const double r = dx * std::sqrt(double(a * a + b * b + e * e));
        if (r > 0.0 && r <= delta) inverse_lengths += 1.0 / r;
      }
  const double expected = safety * std::sqrt(2.0 * rho / (c * V * inverse_lengths));
  LammpsSession lmp;
  lmp.run(pd_block(dx, 8, delta, fmt::format("fix a all pdem/adapt 1 pd {} contact off displace off", safety)));
  lmp.run("run 0");
  // A few operations on sums of ~100 terms: round-off ~1e-14.
  EXPECT_NEAR(lmp.thermo("dt"), expected, 1e-12 * expected);
  EXPECT_EQ(lmp.fix_vector("a", 1), 1.0) << "limited by the PD criterion";
  // Cut the block in two: every point loses bonds, the limit grows.
  lmp.run("region top block INF INF INF INF 4.5 INF\ngroup top region top\n"
          "displace_atoms top move 0 0 0.0001 units box\nrun 1");
  // (each point of this small block already missed bonds at the surface: the gain is modest)
  const double after_breaking = lmp.thermo("dt");
  EXPECT_GT(after_breaking, (1.0 + 1e-3) * expected);
  // The sums are updated bond by bond as bonds break; a new run rebuilds them from the bond list:
  // the same limit, to the round-off of subtracting ~100 terms (1e-12).
  lmp.run("run 0");
  EXPECT_NEAR(lmp.thermo("dt"), after_breaking, 1e-12 * after_breaking);
}

namespace {

std::string two_spheres(double R, double gap, double v, const std::string &fix)
{
  return PDEM::test::two_sphere_scene(R, gap, v, "pair_style pdem/hertz/mindlin\npair_coeff * * E 206e9 nu 0.28") +
      "timestep 1e-5\n" +
      (fix.empty() ? "thermo_style custom step time dt\n"
                   : fix + "\nthermo_style custom step time dt f_a[1] f_a[2] f_a[3]\n");
}

}    // namespace

// The contact criterion keeps an impact resolved: the Hertz peak force, overlap and duration come
// out within 1% with the step chosen by the fix alone (the deck's 1e-5 s would skip the contact).
TEST(FixAdapt, ContactLimitResolvesAHertzImpact)
{
  const double R = 0.01, v = 1.0, gap = 1e-4;
  const double m = 7833 * 4.0 / 3.0 * pi * R * R * R, m_star = 0.5 * m, R_star = 0.5 * R;
  const double E_star = 206e9 / (2.0 * (1.0 - 0.28 * 0.28));
  const double D_max = std::pow(15.0 * m_star * v * v / (16.0 * E_star * std::sqrt(R_star)), 0.4);
  const double F_max = 4.0 / 3.0 * E_star * std::sqrt(R_star) * std::pow(D_max, 1.5), t_c = 2.9433 * D_max / v;
  LammpsSession lmp;
  lmp.run(two_spheres(R, gap, v, "fix a all pdem/adapt 1 contact 100 displace off"));
  lmp.run("run 0");
  double max_D = 0.0, max_F = 0.0, t_start = -1.0, t_end = -1.0, D_prev = -gap, t_prev = 0.0;
  bool saw_contact_limit = false;
  for (int step = 0; step < 20000 && t_end < 0.0; step++) {
    lmp.run("run 1 pre no post no");
    const auto x = lmp.gather("x", 3), f = lmp.gather("f", 3);
    const double D = 2 * R - (x[3] - x[0]), t = lmp.thermo("time");
    saw_contact_limit |= lmp.fix_vector("a", 1) == 2.0;
    if (D > 0.0 && t_start < 0.0) t_start = t - (t - t_prev) * D / (D - D_prev);
    if (D <= 0.0 && t_start >= 0.0) t_end = t - (t - t_prev) * D / (D - D_prev);
    max_D = std::max(max_D, D);
    max_F = std::max(max_F, f[3]);
    D_prev = D, t_prev = t;
  }
  if (lmp.rank() == 0)
    std::printf("adaptive Hertz impact: overlap %.5e (%.5e), force %.5e (%.5e), time %.5e (%.5e)\n", max_D, D_max,
                max_F, F_max, t_end - t_start, t_c);
  EXPECT_TRUE(saw_contact_limit);
  EXPECT_NEAR(max_D, D_max, 0.01 * D_max);
  EXPECT_NEAR(max_F, F_max, 0.01 * F_max);
  EXPECT_NEAR(t_end - t_start, t_c, 0.01 * t_c);
}

// Displacement limit: a free sphere moves at most `displace` of its radius per step; dtmin
// clamps and reports it; the elapsed time stays the sum of the steps taken.
TEST(FixAdapt, DisplacementLimitClampsAndElapsedTime)
{
  const double R = 0.01, v = 2.0, f = 0.05;
  {
    LammpsSession lmp;
    lmp.run(two_spheres(R, 0.05, v, fmt::format("fix a all pdem/adapt 1 contact off displace {} dtmax 1", f)));
    lmp.run("run 0");
    // Each sphere moves at v/2.
    EXPECT_NEAR(lmp.thermo("dt"), f * R / (0.5 * v), 1e-12 * f * R / v);
    EXPECT_EQ(lmp.fix_vector("a", 1), 3.0);
  }
  {
    const std::string log = PDEM::test::scratch_path("dtmin.log");
    LammpsSession lmp;
    lmp.run(two_spheres(R, 0.05, v, fmt::format("fix a all pdem/adapt 1 contact off displace {} dtmin 1e-3 dtmax 1", f)));
    lmp.run("log " + log + "\nrun 0\nlog none");
    EXPECT_EQ(lmp.thermo("dt"), 1e-3);
    EXPECT_EQ(lmp.fix_vector("a", 1), 5.0) << "held at dtmin";
    // The warning names the step and the criterion.
    if (LammpsSession::world_rank() == 0) {
      const std::string text = PDEM::test::read_file(log);
      EXPECT_NE(text.find("fix pdem/adapt: step 0: time step held at dtmin = 0.001 although the displacement limit"),
                std::string::npos)
          << text;
    }
  }
  {
    // Velocities change in a contact, so dt changes step by step; time must be the exact sum.
    LammpsSession lmp;
    lmp.run(two_spheres(R, 1e-5, v, "fix a all pdem/adapt 1 contact 30 displace 0.01"));
    lmp.run("run 0");
    double sum = 0.0;
    std::vector<double> steps;
    for (int k = 0; k < 300; k++) {
      const double dt = lmp.thermo("dt");
      lmp.run("run 1 pre no post no");
      sum += dt;
      steps.push_back(dt);
    }
    EXPECT_NEAR(lmp.thermo("time"), sum, 1e-12 * sum);
    EXPECT_NEAR(lmp.fix_vector("a", 2), sum, 1e-12 * sum);
    EXPECT_GT(*std::max_element(steps.begin(), steps.end()), 1.5 * *std::min_element(steps.begin(), steps.end()))
        << "the step must actually have changed";
  }
}

// until T ends a long run after the first step whose end time reaches T, with the adaptive step
// varying through a contact. The reference walks the same scene one step at a time and stops by
// hand at that step: the step count and the time must be the same, and a following
// run must go on (the stop does not stick, as with fix halt ... error continue).
TEST(FixAdapt, UntilEndsTheRunAtTheStepThatReachesTheTime)
{
  const double R = 0.01, v = 2.0, until = 4.0e-4;
  const std::string fix = "fix a all pdem/adapt 1 contact 30 displace 0.01";
  long reference_steps = 0;
  double reference_time = 0.0;
  {
    LammpsSession lmp;
    lmp.run(two_spheres(R, 1e-5, v, fix));
    lmp.run("run 0");
    while (lmp.thermo("time") < until && reference_steps < 100000) {
      lmp.run("run 1 pre no post no");
      reference_steps++;
    }
    reference_time = lmp.thermo("time");
  }
  ASSERT_GT(reference_steps, 10) << "the scene must take many steps to reach T";
  LammpsSession lmp;
  lmp.run(two_spheres(R, 1e-5, v, fix + fmt::format(" until {}", until)));
  lmp.run("run 1000000");
  EXPECT_EQ(lmp.thermo("step"), static_cast<double>(reference_steps));
  // The same steps; LAMMPS sums the elapsed time per run (atime + steps * dt since the last dt
  // change), so one long run and single steps group the same sum differently: round-off only.
  EXPECT_NEAR(lmp.thermo("time"), reference_time, 1e-12 * reference_time);
  EXPECT_GE(lmp.thermo("time"), until);
  lmp.run("unfix a\nfix a all pdem/adapt 1 contact 30 displace 0.01\nrun 5");
  EXPECT_EQ(lmp.thermo("step"), static_cast<double>(reference_steps + 5)) << "a later run is not stopped";
}

// f_ID[4] is the share of `until` reached and f_ID[5] the wall time left at the run's pace: at a
// fixed step (dtmin = dtmax) the share after n steps is n dt / T, the time left is positive and
// finite while T is ahead, and both read 1 and 0 once the run has ended at T. Without until,
// both are 0.
TEST(FixAdapt, ProgressTowardsUntilIsReported)
{
  const double dt = 1e-7, until = 1e-4;
  {
    LammpsSession lmp;
    lmp.run(two_spheres(0.01, 1e-3, 2.0, fmt::format("fix a all pdem/adapt 1 dtmin {0} dtmax {0} until {1}", dt, until)));
    lmp.run("thermo_style custom step time f_a[4] f_a[5]\nrun 200");
    EXPECT_NEAR(lmp.fix_vector("a", 3), 200 * dt / until, 1e-12);
    const double left = lmp.fix_vector("a", 4);
    EXPECT_GT(left, 0.0);
    EXPECT_LT(left, 1e6);
    lmp.run("run 100000");
    EXPECT_NEAR(lmp.thermo("time"), until, 1.5 * dt) << "the run ends at T";
    EXPECT_EQ(lmp.fix_vector("a", 3), 1.0);
    EXPECT_EQ(lmp.fix_vector("a", 4), 0.0);
  }
  LammpsSession without;
  without.run(two_spheres(0.01, 1e-3, 2.0, "fix a all pdem/adapt 1\nrun 10"));
  EXPECT_EQ(without.fix_vector("a", 3), 0.0);
  EXPECT_EQ(without.fix_vector("a", 4), 0.0);
}

TEST(FixAdapt, BadInputGivesClearErrors)
{
  const std::string scene = pd_block(0.001, 3, 0.003, "");
  PDEM::test::expect_errors(scene, {
      {"fix a all pdem/adapt", "expected 'fix ID group pdem/adapt N"},
      {"fix a all pdem/adapt 0", "N (every how many steps) must be a positive integer"},
      {"fix a all pdem/adapt x", "N (every how many steps) must be a positive integer, got 'x'"},
      {"fix a all pdem/adapt 1 pd 1.5", "keyword pd expects a number in (0,1]"},
      {"fix a all pdem/adapt 1 pd", "keyword pd needs a value"},
      {"fix a all pdem/adapt 1 contact 0.5", "at least 1 step per contact"},
      {"fix a all pdem/adapt 1 contact abc", "keyword contact expects a number"},
      {"fix a all pdem/adapt 1 displace -1", "keyword displace expects a positive number"},
      {"fix a all pdem/adapt 1 dtmin 1e-6 dtmax 1e-8", "dtmin 1e-06 is larger than dtmax 1e-08"},
      {"fix a all pdem/adapt 1 until -1", "keyword until expects a number >= 0"},
      {"fix a all pdem/adapt 1 until", "keyword until needs a value"},
      {"fix a all pdem/adapt 1 speed 2", "unknown keyword 'speed'"},
      {"fix a all pdem/adapt 1 pd off contact off displace off\nrun 0", "every criterion (pd, contact, displace) is off"},
      {"run_style respa 2 2\nfix a all pdem/adapt 1\nrun 0", "does not support run_style respa"},
  });
}

// A head-on impact run to a fixed end time three ways: a too-large fixed step (the contact spans
// ~3 steps) gets the rebound visibly wrong; a small fixed step (t_c/2000) is the reference; the
// adaptive fix with the large step as dtmax matches the reference with far fewer steps. Along the
// way its step shrinks at contact, grows back after, and stays within [dtmin, dtmax].
TEST(FixAdapt, AdaptiveStepMatchesASmallStepReferenceWithFewerSteps)
{
  const double R = 0.01, v = 1.0, gap = 2e-4, t_end = 6e-4;
  auto run = [&](double dt, const std::string &fix, std::vector<double> *trace) {
    LammpsSession lmp;
    lmp.run(two_spheres(R, gap, v, fix));
    lmp.run(fmt::format("timestep {}\nrun 0", dt));
    int steps = 0;
    while (lmp.thermo("time") < t_end - 1e-15) {
      if (trace) trace->push_back(lmp.thermo("dt"));
      lmp.run("run 1 pre no post no");
      steps++;
    }
    const auto vel = lmp.gather("v", 3);
    return std::make_pair((vel[3] - vel[0]) / v, steps);    // rebound / impact speed
  };
  const double big = 2e-5, dtmin = 1e-9;
  const auto [e_coarse, n_coarse] = run(big, "", nullptr);
  const auto [e_ref, n_ref] = run(3e-8, "", nullptr);
  std::vector<double> trace;
  const auto [e_adapt, n_adapt] =
      run(big, fmt::format("fix a all pdem/adapt 1 contact 50 displace off dtmin {}", dtmin), &trace);
  if (LammpsSession::world_rank() == 0)
    std::printf("rebound/impact: coarse %.5f (%d steps), reference %.6f (%d), adaptive %.6f (%d)\n", e_coarse,
                n_coarse, e_ref, n_ref, e_adapt, n_adapt);
  EXPECT_NEAR(e_ref, 1.0, 1e-4) << "elastic reference";
  EXPECT_GT(std::fabs(e_coarse - e_ref), 0.02) << "the large fixed step must be visibly wrong";
  // 50 steps per contact half period: Verlet's error on the rebound ~ (pi/50)^2 / 24 ~ 2e-4.
  EXPECT_NEAR(e_adapt, e_ref, 1e-3);
  EXPECT_LT(n_adapt, n_ref / 5) << "the adaptive run must take far fewer steps";
  // The step: dtmax before the contact, smaller during it, dtmax again after; always in bounds.
  ASSERT_FALSE(trace.empty());
  EXPECT_EQ(trace.front(), big);
  EXPECT_EQ(trace.back(), big);
  EXPECT_LT(*std::min_element(trace.begin(), trace.end()), 0.05 * big);
  for (double dt : trace) {
    EXPECT_LE(dt, big);
    EXPECT_GE(dt, dtmin);
  }
}

// Two PD points exactly touching (centre distance = the sum of the radii), closing at 1e-170 m/s,
// as points just ahead of a stress-wave front do. The contact limit must not be ~0 (it once was:
// D_max/v evaluated as D_max(v)/v with v^2 underflowing to 0 gave 0, and the full-size brittle
// cylinder ran at dtmin). Bonded: no contact at all, so no contact limit; unbonded (horizon below
// the spacing): the Hertz bound D_max/(N v) grows as v^(-1/5), far above dtmax. Either way the step
// must be dtmax (limit 4).
TEST(FixAdapt, ContactLimitOfNearlyStillTouchingPointsIsNotZero)
{
  const double dx = 0.001;
  for (const double horizon : {1.5 * dx, 0.9 * dx}) {
    LammpsSession lmp;
    lmp.run(fmt::format(R"(
units si
atom_style hybrid sphere peri
atom_modify map array
comm_modify vel yes
boundary f f f
region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_box 1 box
create_atoms 1 single 0 0 0 units box
create_atoms 1 single {0} 0 0 units box
set group all diameter {0}
set group all volume {1}
set group all mass {2}
pair_style hybrid/overlay pdem/pmb {3} partial_volume no pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E {4} rho {5} s0 1e-3
pair_coeff 1 1 pdem/hertz/mindlin E {4} nu 0.25
velocity all set 0 0 0 units box
group two id 2
velocity two set -1e-170 0 0 units box
fix nve all nve/sphere
fix a all pdem/adapt 1 pd off contact 50 displace off dtmin 1e-12 dtmax 1e-6
timestep 1e-6
thermo_style custom step dt f_a[2]
run 2
)",
                        dx, dx * dx * dx, rho * dx * dx * dx, horizon, E, rho));
    EXPECT_EQ(lmp.fix_vector("a", 1), 4.0) << "horizon " << horizon;    // [2]: the limit (0-based here)
    EXPECT_EQ(lmp.fix_vector("a", 0), 1e-6) << "horizon " << horizon;   // [1]: dt
  }
}

// A run continued from a restart file written during a run (`restart N`) keeps the straight run's
// time and the deck's ceiling on dt:
// - LAMMPS stores time as (time at the last change of dt, that step) and its next run drops the
//   steps since; here dt last changed at step 0 and the file is written at step 4, so without the
//   fix's restore the continued time is 4 steps short (measured: 8.8e-8 s of 1.24e-6 s);
// - the restart file's dt is the adaptive step of the moment (here held at a tenth of the PD limit
//   by the displacement criterion, the block moving fast), not the deck's timestep: without the
//   saved ceiling the continued run could never return to the PD limit once the block stops.
// Both runs do the same arithmetic, so time and dt agree to round-off (1e-12).
TEST(FixAdapt, ContinuationFromARestartWrittenDuringARunKeepsTimeAndCeiling)
{
  const double dx = 0.001, delta = 3.0001 * dx;
  const std::string files = PDEM::test::scratch_path("adapt_run.*.restart");
  const std::string fix = "fix a all pdem/adapt 1 pd 0.8 contact off displace 0.05";
  const std::string thermo = "thermo_style custom step time dt f_a[1] f_a[2]\n";
  double pd_dt = 0.0, time_straight = 0.0, dt_straight = 0.0;
  std::string moving;
  {
    LammpsSession lmp;
    lmp.run(pd_block(dx, 4, delta, fix) + thermo + "run 0");
    pd_dt = lmp.thermo("dt");
    ASSERT_EQ(lmp.fix_vector("a", 1), 1.0) << "the still block is limited by the PD criterion";
    // The displacement limit 0.05 dx / v at a tenth of the PD limit.
    moving = fmt::format("velocity all set {} 0 0 units box", 0.05 * dx / (0.1 * pd_dt));
    lmp.run(moving + "\nrestart 4 " + files + "\nrun 6\nrestart 0");
    ASSERT_EQ(lmp.fix_vector("a", 1), 3.0) << "the moving block is limited by the displacement criterion";
    ASSERT_NEAR(lmp.thermo("dt"), 0.1 * pd_dt, 1e-12 * pd_dt);
    lmp.run("velocity all set 0 0 0 units box\nrun 5");
    time_straight = lmp.thermo("time");
    dt_straight = lmp.thermo("dt");
    EXPECT_NEAR(dt_straight, pd_dt, 1e-12 * pd_dt) << "the stopped block is back at the PD limit";
  }
  const std::string file4 = PDEM::test::scratch_path("adapt_run.4.restart");
  // As the example decks did before the fix gave the time back: the line must not count it twice.
  for (const std::string after_read : {"", "reset_timestep $(step) time $(time)"}) {
    SCOPED_TRACE("after read_restart: '" + after_read + "'");
    LammpsSession lmp;
    lmp.run("read_restart " + file4 + "\n" + after_read + "\nfix nve all nve\n" + fix + "\n" + thermo +
            "run 2\nvelocity all set 0 0 0 units box\nrun 5");
    EXPECT_EQ(lmp.thermo("step"), 11.0);
    EXPECT_NEAR(lmp.thermo("time"), time_straight, 1e-12 * time_straight);
    EXPECT_NEAR(lmp.thermo("dt"), dt_straight, 1e-12 * dt_straight);
  }
}
