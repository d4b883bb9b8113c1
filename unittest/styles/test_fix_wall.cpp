// fix pdem/wall against Hertz theory for a sphere on a flat (Johnson, "Contact Mechanics", 1985,
// section 11.1), restitution, rigid-body friction results, the pair style's bed, restarts and ranks.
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
// Steel (Walayat et al. 2023, section 4.1) for the ball and the wall.
constexpr double E_steel = 206e9, nu_steel = 0.28, rho_steel = 7833.0;
constexpr double R = 0.01;    // ball radius
const double m_ball = rho_steel * 4.0 / 3.0 * pi * R * R * R;
// Sphere on a flat of the same steel: 1/E* = 2 (1 - nu^2)/E, R* = R, m* = m.
const double E_star = E_steel / (2.0 * (1.0 - nu_steel * nu_steel));

struct Hertz {    // closed-form elastic impact on a rigid-mass flat
  double v;
  double overlap() const { return std::pow(15.0 * m_ball * v * v / (16.0 * E_star * std::sqrt(R)), 0.4); }
  double force() const { return 4.0 / 3.0 * E_star * std::sqrt(R) * std::pow(overlap(), 1.5); }
  double time() const { return 2.9432752 * overlap() / v; }
};

// One steel ball at `x` with velocity `v` (and `more` balls, one per line "x y z vx vy vz") in a
// 0.4 m box, pair pdem/hertz/mindlin for ball-ball contacts (the coefficients `coeff`), the wall
// fix `wall` (its arguments after "fix w all pdem/wall") and fix nve/sphere.
std::string ball_scene(const std::vector<double> &x, const std::vector<double> &v, const std::string &wall,
                       const std::string &coeff = "", const std::string &preamble = "",
                       const std::vector<std::vector<double>> &more = {})
{
  std::string atoms = fmt::format("create_atoms 1 single {} {} {} units box\n", x[0], x[1], x[2]);
  std::string speeds = fmt::format("set atom 1 vx {} vy {} vz {}\n", v[0], v[1], v[2]);
  for (size_t k = 0; k < more.size(); k++) {
    atoms += fmt::format("create_atoms 1 single {} {} {} units box\n", more[k][0], more[k][1], more[k][2]);
    speeds += fmt::format("set atom {} vx {} vy {} vz {}\n", k + 2, more[k][3], more[k][4], more[k][5]);
  }
  return preamble + "\n" + PDEM::test::contact_box("sphere", 0.2, 1) + atoms +
         fmt::format("set group all diameter {}\nset group all density {}\nvelocity all set 0 0 0 units box\n{}"
                     "pair_style pdem/hertz/mindlin\npair_coeff 1 1 E {} nu {} {}\nfix w all pdem/wall {}\n"
                     "fix nve all nve/sphere\n",
                     2 * R, rho_steel, speeds, E_steel, nu_steel, coeff, wall);
}

std::string steel_wall(const std::string &shape, const std::string &more = "")
{
  return fmt::format("{} E {} nu {} {}", shape, E_steel, nu_steel, more);
}

struct Impact {
  double max_overlap = 0.0, max_force = 0.0, contact_time = 0.0, v_out = 0.0;
};

// Steps an impact on a wall one step at a time. `gap(x)` is the ball's distance to the wall less
// R (negative: overlap), `speed(v)` its velocity away from the wall; the force is read from the
// fix's vector (its magnitude), so that the fix's output is checked too.
template <class Gap, class Speed>
Impact measure_wall_impact(LammpsSession &lmp, double dt, int max_steps, Gap gap, Speed speed)
{
  Impact out;
  lmp.run(fmt::format("timestep {}\nrun 0", dt));
  double t = 0.0, t_start = -1.0, D_prev = -gap(lmp.gather("x", 3));
  for (int step = 0; step < max_steps; step++) {
    lmp.run("run 1 pre no post no");
    if (::testing::Test::HasFailure()) break;
    t += dt;
    const double D = -gap(lmp.gather("x", 3));
    const double F = std::sqrt(std::pow(lmp.fix_vector("w", 0), 2) + std::pow(lmp.fix_vector("w", 1), 2) +
                               std::pow(lmp.fix_vector("w", 2), 2));
    if (D > 0.0 && t_start < 0.0) t_start = t - dt * D / (D - D_prev);
    out.max_overlap = std::max(out.max_overlap, D);
    out.max_force = std::max(out.max_force, F);
    if (t_start >= 0.0 && D <= 0.0) {
      out.contact_time = (t - dt * D / (D - D_prev)) - t_start;
      out.v_out = speed(lmp.gather("v", 3));
      break;
    }
    D_prev = D;
  }
  return out;
}

}    // namespace

// Elastic normal impact on a floor, a ceiling, an x wall and the inside of a z cylinder: peak
// overlap, peak force and contact time against Hertz for a sphere on a flat. 0.2%: at t_c/2000 the
// Verlet errors are O((dt/t_c)^2); the contact time is interpolated at both ends. The cylinder's
// wall is taken flat at the contact (as stock fix wall/gran does): the same numbers.
TEST(FixWall, ElasticImpactMatchesHertzOnEveryWall)
{
  const double v = 1.0;
  const Hertz h{v};
  const double dt = h.time() / 2000.0, g0 = 2.5 * v * dt;
  struct Case {
    const char *name;
    std::string wall;
    std::vector<double> x, vel;
    int axis, sign;    // the gap is sign * (x[axis] - at) - R
    double at;
  };
  const std::vector<Case> cases = {
      {"floor", "zplane -0.05 NULL", {0, 0, -0.05 + R + g0}, {0, 0, -v}, 2, +1, -0.05},
      {"ceiling", "zplane NULL 0.07", {0, 0, 0.07 - R - g0}, {0, 0, v}, 2, -1, 0.07},
      {"x wall, both given", "xplane -0.1 0.03", {0.03 - R - g0, 0, 0}, {v, 0, 0}, 0, -1, 0.03},
      {"z cylinder", "zcylinder 0.15", {0, 0.15 - R - g0, 0}, {0, v, 0}, 1, -1, 0.15},
  };
  for (const auto &c : cases) {
    LammpsSession lmp;
    lmp.run(ball_scene(c.x, c.vel, steel_wall(c.wall)));
    const Impact got = measure_wall_impact(
        lmp, dt, 4000, [&](const std::vector<double> &x) { return c.sign * (x[c.axis] - c.at) - R; },
        [&](const std::vector<double> &vel) { return c.sign * vel[c.axis]; });
    if (lmp.rank() == 0)
      std::printf("%s: overlap %.6e (%.6e), force %.6e (%.6e), time %.6e (%.6e), out %.6f\n", c.name, got.max_overlap,
                  h.overlap(), got.max_force, h.force(), got.contact_time, h.time(), got.v_out);
    EXPECT_NEAR(got.max_overlap, h.overlap(), 2e-3 * h.overlap()) << c.name;
    EXPECT_NEAR(got.max_force, h.force(), 2e-3 * h.force()) << c.name;
    EXPECT_NEAR(got.contact_time, h.time(), 2e-3 * h.time()) << c.name;
    EXPECT_NEAR(got.v_out, v, 1e-4 * v) << c.name << ": elastic, the ball leaves at its impact speed";
  }
}

// Restitution from `restitution e`: the ball leaves the floor at e v, with the contact's tensile
// end (1%, the Verlet half-step velocity in the dashpot at t_c/2000) and with limit_damping, which
// takes its damping ratio from the clamped equation (1e-3, issue #26).
TEST(FixWall, RestitutionIsTheRequestedOne)
{
  const double v = 2.0;
  const Hertz h{v};
  for (const char *clamp : {"", "limit_damping yes"}) {
    for (double e : {0.2, 0.5, 0.9}) {
      LammpsSession lmp;
      lmp.run(ball_scene({0, 0, R + 1e-6}, {0, 0, -v}, steel_wall("zplane 0 NULL", fmt::format("restitution {} {}", e, clamp))));
      lmp.run(fmt::format("timestep {}\nrun 8000", h.time() / 4000.0));
      const double out = lmp.gather("v", 3)[2];
      EXPECT_NEAR(out / v, e, *clamp ? 1e-3 : 0.01 * e) << "e " << e << " " << clamp;
    }
  }
}

// A ball launched sliding without spin on a floor under gravity rolls without slipping at
// v = 5/7 v0 (rigid-body mechanics, I = 2/5 m R^2), and its weight rests on the floor: the fix's
// force on the wall is -m g (1e-3: the normal vibration, damped by restitution 0.5).
TEST(FixWall, SlidingBallStartsRollingAtFiveSevenths)
{
  const double v0 = 1.0, mu = 0.3, g = 9.81;
  const double D_eq = std::pow(m_ball * g / (4.0 / 3.0 * E_star * std::sqrt(R)), 2.0 / 3.0);
  LammpsSession lmp;
  lmp.run(ball_scene({0, 0, R - D_eq}, {v0, 0, 0},
                     steel_wall("zplane 0 NULL", fmt::format("restitution 0.5 friction {}", mu))) +
          "fix grav all gravity 9.81 vector 0 0 -1\ntimestep 1e-5");
  const double t_roll = 2.0 * v0 / (7.0 * mu * g);
  const int steps = static_cast<int>(2.0 * t_roll / 1e-5);
  lmp.run(fmt::format("run {}", steps));
  const double vx = lmp.gather("v", 3)[0], wy = lmp.gather("omega", 3)[1];
  if (lmp.rank() == 0) std::printf("rolling: v %.6f, omega R %.6f (5/7 v0 = %.6f)\n", vx, wy * R, 5.0 / 7.0 * v0);
  EXPECT_NEAR(vx, 5.0 / 7.0 * v0, 0.01 * v0);
  EXPECT_NEAR(wy * R, vx, 0.01 * v0) << "rolls without slipping";
  EXPECT_NEAR(lmp.fix_vector("w", 2), -m_ball * g, 1e-3 * m_ball * g) << "the ball's weight on the floor";
  EXPECT_NEAR(lmp.fix_vector("w", 3), 1.0, 0.0) << "one contact";
}

// An impact that slides throughout receives J_t = mu J_n (rigid-body impact with Coulomb
// friction; Stronge, "Impact Mechanics", 2000): with the tensile end and with limit_damping, each
// with restitution 0.3 and 0.8, at 1.5 and 10 times the tangential speed that ends the sliding
// (3.5 mu (1 + e) v_n for a ball without spin). 1% (issue #26).
TEST(FixWall, GrossSlidingImpactGivesTheRigidBodyImpulseRatio)
{
  const double vn = 1.0, mu = 0.3;
  const double dt = Hertz{vn}.time() / 1000.0;
  for (const char *clamp : {"", "limit_damping yes"}) {
    for (double e : {0.3, 0.8}) {
      for (double times : {1.5, 10.0}) {
        const double vt = times * 3.5 * mu * (1.0 + e) * vn;
        LammpsSession lmp;
        lmp.run(ball_scene({0, 0, R + 2.5 * vn * dt}, {vt, 0, -vn},
                           steel_wall("zplane 0 NULL", fmt::format("restitution {} friction {} {}", e, mu, clamp))));
        lmp.run(fmt::format("timestep {}\nrun 4000", dt));
        const auto v = lmp.gather("v", 3);
        EXPECT_NEAR((vt - v[0]) / (mu * (v[2] + vn)), 1.0, 0.01) << clamp << " e " << e << " vt/vn " << vt;
      }
    }
  }
}

// The fix is the flat limit of the pair style's contact with a sphere of radius 100 m held still
// (the way a deck had to build a wall before): an oblique impact with damping, friction and
// rolling gives the same rebound and spin to 1e-3 (the bed's curvature changes R* by R/100 m = 1e-4
// and its centre's mass is finite: 3e10 kg).
TEST(FixWall, AgreesWithThePairStylesFlatBed)
{
  const double vn = 1.5, vt = 0.8, dt = Hertz{vn}.time() / 1000.0;
  const std::string coeff = "restitution 0.6 friction 0.3 rolling 0.05";
  auto state = [&](LammpsSession &lmp, int id) {
    const auto v = lmp.gather("v", 3), w = lmp.gather("omega", 3);
    return std::vector<double>{v[3 * (id - 1)], v[3 * (id - 1) + 2], w[3 * (id - 1) + 1] * R};
  };
  std::vector<double> with_fix, with_bed;
  {
    LammpsSession lmp;
    lmp.run(ball_scene({0, 0, R + 2.5 * vn * dt}, {vt, 0, -vn}, steel_wall("zplane 0 NULL", coeff), coeff));
    lmp.run(fmt::format("timestep {}\nrun 3000", dt));
    with_fix = state(lmp, 1);
  }
  {
    LammpsSession lmp;
    lmp.run(PDEM::test::ball_over_bed(R, R + 2.5 * vn * dt, vt, -vn,
                                      fmt::format("pair_style pdem/hertz/mindlin\npair_coeff * * E {} nu {} {}", E_steel,
                                                  nu_steel, coeff)) +
            fmt::format("timestep {}\nrun 3000", dt));
    with_bed = state(lmp, 2);
  }
  if (LammpsSession::world_rank() == 0)
    std::printf("fix: vx %.6f vz %.6f wR %.6f; bed: vx %.6f vz %.6f wR %.6f\n", with_fix[0], with_fix[1], with_fix[2],
                with_bed[0], with_bed[1], with_bed[2]);
  EXPECT_GT(with_fix[1], 0.0) << "the ball has left the wall";
  for (int k = 0; k < 3; k++) EXPECT_NEAR(with_fix[k], with_bed[k], 1e-3 * std::max(vn, vt)) << "component " << k;
}

// fix pdem/adapt resolves wall contacts as it resolves the pair's (doc/theory.md 4.2): from a
// ceiling of 1e-5 s (t_c/7) the step comes down as the ball closes in, and the peak overlap is
// Hertz's within 0.5% (10 steps per contact half period; observed 0.17%). At the ceiling's fixed
// step it is not (observed 1.1%): the check can fail.
TEST(FixWall, AdaptiveStepResolvesTheWallContact)
{
  const double v = 1.0;
  const Hertz h{v};
  auto peak_overlap = [&](const std::string &step_control, double &smallest_dt) {
    LammpsSession lmp;
    lmp.run(ball_scene({0, 0, R + 0.0101}, {0, 0, -v}, steel_wall("zplane 0 NULL")) + step_control +
            "\nthermo_style custom step time dt\nrun 0");
    double peak = 0.0;
    smallest_dt = HUGE_VAL;
    for (int step = 0; step < 5000; step++) {
      lmp.run("run 1 pre no post no");
      const double z = lmp.gather("x", 3)[2];
      smallest_dt = std::min(smallest_dt, lmp.thermo("dt"));
      peak = std::max(peak, R - z);
      if (lmp.gather("v", 3)[2] > 0.0 && z > R) break;
    }
    return peak;
  };
  double dt_adaptive = 0.0, dt_fixed = 0.0;
  const double adaptive = peak_overlap("fix a all pdem/adapt 1 contact 10 dtmax 1e-5\ntimestep 1e-5", dt_adaptive);
  const double fixed = peak_overlap("timestep 1e-5", dt_fixed);
  if (LammpsSession::world_rank() == 0)
    std::printf("peak overlap: adaptive %.6e (smallest step %.3e), fixed 1e-5 s %.6e, Hertz %.6e\n", adaptive,
                dt_adaptive, fixed, h.overlap());
  EXPECT_LT(dt_adaptive, h.time() / 20.0) << "the step was not brought down for the contact";
  EXPECT_NEAR(adaptive, h.overlap(), 0.005 * h.overlap());
  EXPECT_GT(std::fabs(fixed - h.overlap()), 0.005 * h.overlap()) << "the fixed step resolves it as well: no check";
}

// A restart in the middle of a sliding contact continues the run: the wall history (tangential
// spring and rolling) comes back with the atoms. Without it the run differs (the test can fail).
TEST(FixWall, RestartMidContactContinuesTheRun)
{
  const std::string file = scratch_path("wall.restart");
  const std::string wall = steel_wall("zplane 0 NULL", "restitution 0.5 friction 0.3 rolling 0.05");
  const double D_eq = std::pow(m_ball * 9.81 / (4.0 / 3.0 * E_star * std::sqrt(R)), 2.0 / 3.0);
  const std::string rest = "fix grav all gravity 9.81 vector 0 0 -1\ntimestep 1e-6\n";
  std::vector<double> straight;
  {
    LammpsSession lmp;
    lmp.run(ball_scene({0, 0, R - D_eq}, {1.0, 0, 0}, wall) + rest + "run 300\nwrite_restart " + file + "\nrun 300");
    straight = lmp.gather("v", 3);
    const auto w = lmp.gather("omega", 3);
    straight.insert(straight.end(), w.begin(), w.end());
  }
  auto continued = [&](const std::string &wall_line) {
    LammpsSession lmp;
    lmp.run("read_restart " + file + "\ncomm_modify vel yes\n" + wall_line + "fix nve all nve/sphere\n" + rest + "run 300");
    auto state = lmp.gather("v", 3);
    const auto w = lmp.gather("omega", 3);
    state.insert(state.end(), w.begin(), w.end());
    return state;
  };
  const auto again = continued("fix w all pdem/wall " + wall + "\n");
  const auto fresh = continued("fix w2 all pdem/wall " + wall + "\n");    // another ID: no history read
  double same = 0.0, differs = 0.0;
  for (size_t k = 0; k < straight.size(); k++) {
    same = std::max(same, std::fabs(again[k] - straight[k]));
    differs = std::max(differs, std::fabs(fresh[k] - straight[k]));
  }
  if (LammpsSession::world_rank() == 0) std::printf("restart: %.3e with the history, %.3e without\n", same, differs);
  EXPECT_EQ(same, 0.0) << "one ball, the same operations: bitwise";
  EXPECT_GT(differs, 1e-6) << "the history did not matter: the test proves nothing";
}

// Balls sliding across the processor cut on a floor, colliding with each other: 1 rank and 2 ranks
// (split along x, newton on and off) agree to round-off (1e-12 m/s).
TEST(FixWall, OneAndTwoRanksAgree)
{
  if (LammpsSession::world_size() != 2) GTEST_SKIP() << "runs under mpirun -np 2 (ctest test_fix_wall_np2)";
  const double D_eq = std::pow(m_ball * 9.81 / (4.0 / 3.0 * E_star * std::sqrt(R)), 2.0 / 3.0);
  const std::vector<std::vector<double>> more = {
      {-0.05, 0.0, R - D_eq, 0.6, 0.1, 0.0}, {0.03, 0.005, R - D_eq, -0.4, 0.0, 0.0}, {0.0, 0.04, R + 0.001, 0.0, -0.2, -1.0}};
  PDEM::test::compare_one_and_all_ranks(
      [&](LammpsSession &lmp, const std::string &preamble) {
        lmp.run(ball_scene({-0.02, 0.0, R - D_eq}, {0.5, 0, 0},
                           steel_wall("zplane 0 NULL", "restitution 0.5 friction 0.3 rolling 0.05"),
                           "restitution 0.5 friction 0.3", preamble, more) +
                "fix grav all gravity 9.81 vector 0 0 -1\ntimestep 2e-6\nrun 20000");
        auto state = lmp.gather("v", 3);
        const auto w = lmp.gather("omega", 3);
        state.insert(state.end(), w.begin(), w.end());
        return state;
      },
      [](const std::vector<double> &serial, const std::vector<double> &parallel, const std::string &newton) {
        double largest = 0.0;
        for (size_t k = 0; k < serial.size(); k++) largest = std::max(largest, std::fabs(serial[k] - parallel[k]));
        std::printf("1 vs 2 ranks (%s): largest difference %.3e\n", newton.c_str(), largest);
        EXPECT_LE(largest, 1e-12) << newton;
      });
}

// The contact model the wall finds (contact/contact_model.h) is the pair style that exists: after
// pdem/hertz/mindlin is replaced, the wall says it needs it instead of reaching the deleted one;
// defined again, it is found again and the ball bounces.
TEST(FixWall, ContactModelLeavesWithItsPairStyle)
{
  const std::string scene = ball_scene({0, 0, R + 1e-6}, {0, 0, -1.0}, steel_wall("zplane 0 NULL"));
  {
    LammpsSession lmp;
    lmp.run(scene + "run 0\npair_style zero 0.01\npair_coeff * *");
    const std::string err = lmp.error_of("run 0");
    EXPECT_NE(err.find("from pair style pdem/hertz/mindlin"), std::string::npos) << err;
  }
  LammpsSession again;
  again.run(scene + "run 0\npair_style zero 0.01\npair_coeff * *\n" +
            fmt::format("pair_style pdem/hertz/mindlin\npair_coeff 1 1 E {} nu {}\n", E_steel, nu_steel) +
            fmt::format("timestep {}\nrun 3000", Hertz{1.0}.time() / 1000.0));
  EXPECT_GT(again.gather("v", 3)[2], 0.99) << "the ball bounced off the wall (elastic)";
}

TEST(FixWall, BadInputGivesClearErrors)
{
  const std::string scene = PDEM::test::contact_box("sphere", 0.2, 1) +
                            "create_atoms 1 single 0 0 0.05 units box\nset group all diameter 0.02\n"
                            "set group all density 7833\npair_style pdem/hertz/mindlin\npair_coeff 1 1 E 206e9 nu 0.28\n";
  const std::string ok = " E 206e9 nu 0.28";
  PDEM::test::expect_errors(scene, {
      {"fix w all pdem/wall", "expected 'fix ID group pdem/wall"},
      {"fix w all pdem/wall zwall 0 NULL" + ok, "unknown wall style 'zwall'"},
      {"fix w all pdem/wall zplane 0", "zplane needs two values, lo and hi"},
      {"fix w all pdem/wall zplane NULL NULL" + ok, "lo and hi are both NULL"},
      {"fix w all pdem/wall zplane abc NULL" + ok, "zplane lo expects a coordinate or NULL, got 'abc'"},
      {"fix w all pdem/wall zplane 1 0" + ok, "lo 1 must lie below hi 0"},
      {"fix w all pdem/wall zcylinder -1" + ok, "keyword zcylinder expects a positive number"},
      {"fix w all pdem/wall zplane 0 NULL E 206e9", "needs the wall's E and nu"},
      {"fix w all pdem/wall zplane 0 NULL nu 0.7 E 1e9", "keyword nu expects a Poisson's ratio in (-1, 0.5)"},
      {"fix w all pdem/wall zplane 0 NULL" + ok + " restitution 0.5 damping 0.1", "restitution or damping, not both"},
      {"fix w all pdem/wall zplane 0 NULL" + ok + " restitution 1.5", "keyword restitution expects a number in (0,1]"},
      {"fix w all pdem/wall zplane 0 NULL" + ok + " friction", "keyword friction needs a value"},
      {"fix w all pdem/wall zplane 0 NULL" + ok + " limit_damping maybe", "keyword limit_damping expects yes or no"},
      {"fix w all pdem/wall zplane 0 NULL" + ok + " colour red", "unknown keyword 'colour'"},
      {"fix w all pdem/wall zplane 0 NULL" + ok + " G -1", "keyword G expects a positive number"},
      {"fix w all pdem/wall zplane 0 NULL" + ok + " damping -0.1", "keyword damping expects a number >= 0"},
      {"fix w all pdem/wall zplane 0 NULL" + ok + " tangential_damping x",
       "keyword tangential_damping expects a number (tangential damping ratio psi_t), got 'x'"},
      {"fix w all pdem/wall zplane 0 NULL" + ok + " rolling -1", "keyword rolling expects a number >= 0"},
      {"fix w all pdem/wall zplane 0 NULL E -5 nu 0.28", "keyword E expects a positive number"},
      {"fix w all pdem/wall zcylinder" + ok, "keyword zcylinder expects a number"},
      {"pair_style zero 0.01\npair_coeff * *\nfix w all pdem/wall zplane 0 NULL" + ok + "\nrun 0",
       "takes the material of the atoms' types (E, nu) from pair style pdem/hertz/mindlin"},
  });
  {
    LammpsSession lmp;
    std::string periodic = scene;
    periodic.replace(periodic.find("boundary f f f"), 14, "boundary f f p");
    const std::string err = lmp.error_of(periodic + "fix w all pdem/wall zplane 0 NULL" + ok + "\nrun 0");
    EXPECT_NE(err.find("a plane wall in a periodic dimension"), std::string::npos) << err;
  }
  // Errors of one atom stop the rank that holds it (error->one): checked on one rank, where the
  // library interface returns the message (on several, the others would wait in a collective).
  if (LammpsSession::world_size() > 1) return;
  PDEM::test::expect_errors(scene + "fix nve all nve/sphere\n", {
      // The wall placed through an atom: an error naming it, not a force along a made-up normal.
      {"fix w all pdem/wall zplane 0.06 NULL" + ok + "\nrun 1",
       "atom 1 (radius 0.01) has its centre at or beyond the lo wall zplane at 0.06"},
      {"set atom 1 x 0.06\nfix w all pdem/wall zcylinder 0.055" + ok + "\nrun 1",
       "atom 1 (radius 0.01) has its centre at or beyond the zcylinder of radius 0.055"},
  });
}
