// pair_style pdem/hertz/mindlin against Hertz theory (doc/theory.md sections 3 and 3.12; Johnson, "Contact
// Mechanics", 1985, section 11.1), restitution, Coulomb friction and conservation laws.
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

namespace {

constexpr double pi = 3.14159265358979323846;
// Steel (Walayat et al. 2023, section 4.1).
constexpr double E_steel = 206e9, nu_steel = 0.28, rho_steel = 7833.0;

struct Hertz {    // closed-form elastic impact of two spheres
  double m_star, R_star, E_star, v;
  double overlap() const { return std::pow(15.0 * m_star * v * v / (16.0 * E_star * std::sqrt(R_star)), 0.4); }
  double force() const { return 4.0 / 3.0 * E_star * std::sqrt(R_star) * std::pow(overlap(), 1.5); }
  double time() const { return 2.9433 * overlap() / v; }
};

// Two steel spheres of radius R on the x axis, gap `gap`, approaching at relative speed v.
std::string two_spheres(double R, double gap, double v, const std::string &coeff,
                        const std::string &style = "pdem/hertz/mindlin", const std::string &preamble = "")
{
  return PDEM::test::two_sphere_scene(R, gap, v, "pair_style " + style + "\n" + coeff, preamble);
}

struct Impact {
  double max_overlap = 0.0, max_force = 0.0, contact_time = 0.0, v_in = 0.0, v_out = 0.0;
};

// Steps a two-sphere collision one step at a time and measures it.
Impact measure_impact(LammpsSession &lmp, double R, double dt, int max_steps)
{
  Impact out;
  lmp.run(fmt::format("timestep {}\nrun 0", dt));
  auto state = [&]() {
    const auto x = lmp.gather("x", 3), v = lmp.gather("v", 3), f = lmp.gather("f", 3);
    return std::make_tuple(2 * R - (x[3] - x[0]), v[0] - v[3], f[3]);
  };
  auto [D, vrel, F] = state();
  out.v_in = vrel;
  double t = 0.0, t_start = -1.0, D_prev = D;
  for (int step = 0; step < max_steps; step++) {
    lmp.run("run 1 pre no post no");
    if (::testing::Test::HasFailure()) break;
    t += dt;
    std::tie(D, vrel, F) = state();
    if (D > 0.0 && t_start < 0.0) t_start = t - dt * D / (D - D_prev);    // interpolated touch
    out.max_overlap = std::max(out.max_overlap, D);
    out.max_force = std::max(out.max_force, F);
    if (t_start >= 0.0 && D <= 0.0) {
      out.contact_time = (t - dt * D / (D - D_prev)) - t_start;    // interpolated separation
      out.v_out = vrel;
      break;
    }
    D_prev = D;
  }
  return out;
}

}    // namespace

// Elastic head-on impact of two steel spheres: overlap, force and duration against Hertz.
TEST(PairHertzMindlin, ElasticImpactMatchesHertz)
{
  const double R = 0.01, v = 1.0;
  const double m = rho_steel * 4.0 / 3.0 * pi * R * R * R;
  const Hertz h{0.5 * m, 0.5 * R, E_steel / (2.0 * (1.0 - nu_steel * nu_steel)), v};
  const double dt = h.time() / 2000.0;
  LammpsSession lmp;
  lmp.run(two_spheres(R, 1e-6, v, fmt::format("pair_coeff 1 1 E {} nu {}", E_steel, nu_steel)));
  const Impact got = measure_impact(lmp, R, dt, 4000);
  if (lmp.rank() == 0)
    std::printf("Hertz impact: overlap %.5e (theory %.5e), force %.5e N (%.5e), time %.5e s (%.5e)\n",
                got.max_overlap, h.overlap(), got.max_force, h.force(), got.contact_time, h.time());
  // 1% at a resolved step (t_c/2000): the sampling error of a maximum is ~(pi/2000)^2/2 ~ 1e-6.
  EXPECT_NEAR(got.max_overlap, h.overlap(), 0.01 * h.overlap());
  EXPECT_NEAR(got.max_force, h.force(), 0.01 * h.force());
  EXPECT_NEAR(got.contact_time, h.time(), 0.01 * h.time());
  // Elastic: the spheres separate at the speed they met (Verlet error ~ (pi/2000)^2).
  EXPECT_NEAR(-got.v_out, got.v_in, 1e-4 * got.v_in);
}

// The contact history's storage (fix PDEM/CONTACTS) tags its global record too ("PD", 5, version 2,
// as a double): a record of another layout is refused by name instead of read as widths.
TEST(PairHertzMindlin, ContactHistoryOfAnotherLayoutIsRefused)
{
  const std::string err = PDEM::test::error_reading_another_layout(
      two_spheres(1e-3, 1e-4, 1.0, fmt::format("pair_coeff 1 1 E {} nu {} friction 0.3", E_steel, nu_steel)),
      static_cast<double>(0x50440502));
  EXPECT_NE(err.find("fix PDEM/CONTACTS: the restart file holds the contact history in another layout"),
            std::string::npos)
      << err;
}

// A restart file whose pdem/hertz/mindlin record has another layout version stops read_restart
// with an error naming the layouts. The tag: "PD", style 2, version 2 (src/common/global_restart.h).
TEST(PairHertzMindlin, RestartFileOfAnotherLayoutIsRefused)
{
  const std::string err = PDEM::test::error_reading_another_layout(
      two_spheres(1e-3, 1e-4, 1.0, fmt::format("pair_coeff 1 1 E {} nu {}", E_steel, nu_steel)), std::int32_t{0x50440202});
  EXPECT_NE(err.find("pair pdem/hertz/mindlin: the restart file holds this style's settings in layout 0x5044027d"),
            std::string::npos)
      << err;
}

// A DEM sphere hitting a PD point (pair hybrid/overlay with pdem/pmb, atom style hybrid sphere peri):
// the same two-body Hertz problem with the point's radius, mass and material. PD-PD contact is
// off; the PD type's material is given on the 1 2 line (two values: type 1's, type 2's).
TEST(PairHertzMindlin, SphereOnPdPointMatchesHertz)
{
  const double R = 0.005, r = 0.001, v = 2.0, V = 8 * r * r * r, rho_pd = 2200, E_pd = 22.35e9;
  LammpsSession lmp;
  lmp.run(PDEM::test::contact_box("hybrid sphere peri", 0.1, 2) + fmt::format(R"(
create_atoms 1 single {0} 0 0 units box
create_atoms 2 single {1} 0 0 units box
set type 1 diameter {2}
set type 1 volume {3}
set type 1 mass {4}
set type 2 diameter {5}
set type 2 density {6}
set type 2 volume 1.0
velocity all set 0 0 0 units box
set atom 2 vx {7}
pair_style hybrid/overlay pdem/pmb 0.003 pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E {8} rho {9} s0 1e-3
pair_coeff 2 2 pdem/hertz/mindlin E {10} nu {11}
pair_coeff 1 2 pdem/hertz/mindlin E {8} {10} nu 0.25 {11}
fix nve all nve/sphere
)",
                      -(r + 0.5e-6), R + 0.5e-6, 2 * r, V, rho_pd * V, 2 * R, rho_steel, -v, E_pd, rho_pd,
                      E_steel, nu_steel));
  const double m_pd = rho_pd * V, m_s = rho_steel * 4.0 / 3.0 * pi * R * R * R;
  const double E_star = 1.0 / ((1 - 0.0625) / E_pd + (1 - nu_steel * nu_steel) / E_steel);
  const Hertz h{m_pd * m_s / (m_pd + m_s), r * R / (r + R), E_star, v};
  const Impact got = measure_impact(lmp, 0.5 * (r + R), h.time() / 2000.0, 4000);
  EXPECT_NEAR(got.max_overlap, h.overlap(), 0.01 * h.overlap());
  EXPECT_NEAR(got.max_force, h.force(), 0.01 * h.force());
  EXPECT_NEAR(got.contact_time, h.time(), 0.01 * h.time());
}

// PD points have no rotational degree of freedom: with friction a DEM sphere glancing off a PD
// point (both integrated by nve/sphere) spins up, the PD point neither takes torque nor spins, and
// its omega is ignored even when a deck sets one. Otherwise light surface points roll like ball
// bearings under a sliding sphere and the friction force between them vanishes.
TEST(PairHertzMindlin, PdPointsTakeNoTorqueAndDoNotSpin)
{
  const double R = 0.005, r = 0.001, V = 8 * r * r * r;
  auto glancing = [&](const std::string &extra) {
    return PDEM::test::contact_box("hybrid sphere peri", 0.1, 2) + fmt::format(R"(
create_atoms 1 single {0} 0 0 units box
create_atoms 2 single {1} 0 0 units box
set type 1 diameter {2}
set type 1 volume {3}
set type 1 mass {4}
set type 2 diameter {5}
set type 2 density 7833
set type 2 volume 1.0
velocity all set 0 0 0 units box
set atom 2 vx -2.0 vy 1.0
pair_style hybrid/overlay pdem/pmb 0.003 pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E 22.35e9 rho 2200 s0 1e-3
pair_coeff 2 2 pdem/hertz/mindlin E 205e9 nu 0.3
pair_coeff 1 2 pdem/hertz/mindlin E 22.35e9 205e9 nu 0.25 0.3 friction 0.3
fix nve all nve/sphere
timestep 1e-8
{6}
run 3000
)",
                                                                            -(r + 0.5e-6), R + 0.5e-6, 2 * r, V, 2200 * V,
                                                                            2 * R, extra);
  };
  std::vector<double> spin_free;
  {
    LammpsSession lmp;
    lmp.run(glancing(""));
    const auto w = lmp.gather("omega", 3), t = lmp.gather("torque", 3), v = lmp.gather("v", 3);
    for (int k = 0; k < 3; k++) {
      EXPECT_EQ(w[k], 0.0) << "PD point omega " << k;
      EXPECT_EQ(t[k], 0.0) << "PD point torque " << k;
    }
    EXPECT_GT(std::fabs(w[5]), 1.0) << "the DEM sphere spins up from the friction";
    EXPECT_GT(v[1], 1e-3) << "the PD point was dragged along y by friction";
    spin_free = v;
  }
  // A spin set on the PD point by the deck changes nothing: it is not a rotational body.
  LammpsSession spun;
  spun.run(glancing("set atom 1 omega 0 0 5000"));
  const auto v2 = spun.gather("v", 3);
  for (int k = 0; k < 6; k++) EXPECT_EQ(v2[k], spin_free[k]) << "velocity component " << k;
}

// Damping from a coefficient of restitution: the spheres separate at e times the impact speed.
// The damping-ratio formula is exact for the Hertz dashpot when the contact ends at D = 0, which
// is this style's default (the total force may turn tensile at the end of the contact).
TEST(PairHertzMindlin, RestitutionIsTheRequestedOne)
{
  const double R = 0.01, m = rho_steel * 4.0 / 3.0 * pi * R * R * R;
  for (double e : {0.3, 0.5, 0.7, 0.9}) {
    for (double v : {1.0, 10.0}) {
      const Hertz h{0.5 * m, 0.5 * R, E_steel / (2.0 * (1.0 - nu_steel * nu_steel)), v};
      LammpsSession lmp;
      lmp.run(two_spheres(R, 1e-6 * v, v, fmt::format("pair_coeff 1 1 E {} nu {} restitution {}", E_steel, nu_steel, e)));
      const Impact got = measure_impact(lmp, R, h.time() / 2000.0, 6000);
      // 1%: the dashpot sees half-step velocities (Verlet), an error of order (pi/2000) ~ 2e-3 of it.
      EXPECT_NEAR(-got.v_out / got.v_in, e, 0.01 * e) << "e = " << e << ", v = " << v;
    }
  }
  // limit_damping clamps the force at zero: the contact ends before D = 0, without the dashpot's
  // pull, and takes its damping ratio from the clamped equation (laws/hertz_mindlin.h): the
  // requested e within 1e-3 (issue #26) over e = 0.1-0.95; the Verlet half-step error is about
  // 2e-4 at t_c/4000.
  for (double e : {0.1, 0.5, 0.95}) {
    const double v = 1.0;
    const Hertz h{0.5 * m, 0.5 * R, E_steel / (2.0 * (1.0 - nu_steel * nu_steel)), v};
    LammpsSession lmp;
    lmp.run(two_spheres(R, 1e-6, v, fmt::format("pair_coeff 1 1 E {} nu {} restitution {}", E_steel, nu_steel, e),
                        "pdem/hertz/mindlin limit_damping"));
    lmp.run(fmt::format("timestep {}", h.time() / 4000.0));
    lmp.run("run 12000");
    const auto vel = lmp.gather("v", 3);
    EXPECT_NEAR((vel[3] - vel[0]) / v, e, 1e-3) << "limit_damping, e = " << e;
  }
}

namespace {

// The ball resting at its static overlap on the bed under gravity, launched at v0 along x.
std::string sphere_on_bed(double R, double v0, const std::string &coeff, const std::string &preamble = "")
{
  const double m = rho_steel * 4.0 / 3.0 * pi * R * R * R;
  const double E_star = E_steel / (2.0 * (1.0 - nu_steel * nu_steel)), R_star = R * 100.0 / (R + 100.0);
  const double D_eq = std::pow(m * 9.81 / (4.0 / 3.0 * E_star * std::sqrt(R_star)), 2.0 / 3.0);
  return PDEM::test::ball_over_bed(R, R - D_eq, v0, 0.0, "pair_style pdem/hertz/mindlin\n" + coeff,
                       "fix grav ball gravity 9.81 vector 0 0 -1", preamble);
}

}    // namespace

// A sphere launched sliding (no spin) on a flat decelerates under Coulomb friction and spins up
// until it rolls without slipping at v = 5/7 v0 (rigid-body mechanics, I = 2/5 m R^2), reached
// at t = 2 v0 / (7 mu g).
TEST(PairHertzMindlin, SlidingSphereStartsRollingAtFiveSevenths)
{
  const double R = 0.01, v0 = 1.0, mu = 0.3;
  LammpsSession lmp;
  lmp.run(sphere_on_bed(R, v0, fmt::format("pair_coeff * * E {} nu {} restitution 0.5 friction {}", E_steel,
                                           nu_steel, mu)));
  const double t_roll = 2.0 * v0 / (7.0 * mu * 9.81);
  lmp.run("timestep 1e-5");
  // Half way to t_roll it still slides: v = v0 - mu g t exactly (the normal force is m g).
  const int half = static_cast<int>(0.5 * t_roll / 1e-5);
  lmp.run(fmt::format("run {}", half));
  double vx = lmp.gather("v", 3)[3], wy = lmp.gather("omega", 3)[4];
  // 1%: the normal force oscillates slightly about m g after the start (damped, restitution 0.5).
  EXPECT_NEAR(vx, v0 - mu * 9.81 * half * 1e-5, 0.01 * v0);
  EXPECT_GT(vx - wy * R, 0.1 * v0) << "still sliding";
  lmp.run(fmt::format("run {}", 3 * half));
  vx = lmp.gather("v", 3)[3], wy = lmp.gather("omega", 3)[4];
  if (lmp.rank() == 0) std::printf("rolling: v = %.6f, omega R = %.6f (5/7 v0 = %.6f)\n", vx, wy * R, 5.0 / 7.0 * v0);
  EXPECT_NEAR(vx, 5.0 / 7.0 * v0, 0.01 * v0);
  EXPECT_NEAR(wy * R, vx, 0.01 * v0) << "rolls without slipping";
}

// An oblique impact that slides throughout receives the rigid-body impulse ratio J_t = mu J_n
// (Coulomb friction in a rigid-body impact, e.g. Stronge, "Impact Mechanics", 2000, ch. 4), with
// the contact's tensile end (the default) and with limit_damping: the Coulomb bound is the normal
// force whose integral is the normal impulse (doc/theory.md 3.7). A ball without spin slides
// throughout when its tangential speed exceeds 3.5 mu (1 + e) times the normal one (the slip it
// loses is J_t/m + R^2 J_t/I = 3.5 J_t/m). Tolerance 1% (issue #26); observed within 2e-3, the
// O(dt) error of the dashpot's impulse at t_c/1000.
TEST(PairHertzMindlin, GrossSlidingImpactGivesTheRigidBodyImpulseRatio)
{
  const double R = 0.01, vn = 1.0, mu = 0.3, m = rho_steel * 4.0 / 3.0 * pi * R * R * R;
  const double E_star = E_steel / (2.0 * (1.0 - nu_steel * nu_steel));    // the bed is steel too
  const Hertz h{m, R, 2.0 * E_star, vn};
  const double dt = h.time() / 1000.0;
  for (const char *style : {"pdem/hertz/mindlin", "pdem/hertz/mindlin limit_damping"}) {
    for (double e : {0.1, 0.5, 0.9}) {
      for (double times : {1.5, 10.0}) {
        const double vt = times * 3.5 * mu * (1.0 + e) * vn;
        LammpsSession lmp;
        lmp.run(PDEM::test::ball_over_bed(R, R + 2.5 * vn * dt, vt, -vn,
                              fmt::format("pair_style {}\npair_coeff * * E {} nu {} restitution {} friction {}", style,
                                          E_steel, nu_steel, e, mu)));
        lmp.run(fmt::format("timestep {}\nrun {}", dt, 4000));
        const auto v = lmp.gather("v", 3);
        const double J_t = m * (vt - v[3]), J_n = m * (v[5] + vn);
        if (lmp.rank() == 0)
          std::printf("%s: e %.1f vt/vn %5.2f: J_t/(mu J_n) %.5f, e out %.4f\n", style, e, vt / vn, J_t / (mu * J_n),
                      v[5] / vn);
        EXPECT_GT(v[5], 0.0) << "the ball has left the bed";
        EXPECT_NEAR(J_t / (mu * J_n), 1.0, 0.01) << style << ", e " << e << ", vt/vn " << vt / vn;
        EXPECT_NEAR(v[5] / vn, e, 0.01 * e) << "restitution, " << style;
      }
    }
  }
}

namespace {

// Two spheres pressed to a fixed overlap D0; the second one is dragged sideways at speed u.
std::string sheared_pair(double R, double D0, double u, double mu, const std::string &preamble = "")
{
  return preamble + "\n" + PDEM::test::contact_box("sphere", 0.1, 1) + fmt::format(R"(
create_atoms 1 single 0 0 0 units box
create_atoms 1 single {0} 0 0 units box
set group all diameter {1}
set group all density {2}
group mover id 2
pair_style pdem/hertz/mindlin
pair_coeff * * E {3} nu {4} friction {6}
fix drag mover move linear 0 {7} 0 units box
timestep 1e-7
)",
                     2 * R - D0, 2 * R, rho_steel, E_steel, nu_steel, 0, mu, u);
}

}    // namespace

// Mindlin stick then Coulomb slip: F_t = K_t delta while K_t delta < mu F_n, then |F_t| = mu F_n.
TEST(PairHertzMindlin, StickSlipThresholdIsCoulomb)
{
  const double R = 0.01, D0 = 1e-6, u = 0.01, mu = 0.3;
  const double E_star = E_steel / (2.0 * (1.0 - nu_steel * nu_steel)), R_star = 0.5 * R;
  const double G = E_steel / (2.0 * (1.0 + nu_steel)), G_star = G / (2.0 * (2.0 - nu_steel));
  const double Fn = 4.0 / 3.0 * E_star * std::sqrt(R_star) * std::pow(D0, 1.5);
  const double Kt = 8.0 * G_star * std::sqrt(R_star * D0);
  const double delta_slip = mu * Fn / Kt;
  LammpsSession lmp;
  lmp.run(sheared_pair(R, D0, u, mu));
  lmp.run("run 0");
  const int steps_to_slip = static_cast<int>(delta_slip / (u * 1e-7));
  // At a third of the slip displacement: sticking, F_t = K_t delta (delta = u t).
  // Normal and tangential parts of the force on atom 1, about the current line of centres.
  auto split = [&]() {
    const auto x = lmp.gather("x", 3), f = lmp.gather("f", 3);
    double n[3], d = 0.0;
    for (int k = 0; k < 3; k++) n[k] = x[k] - x[3 + k], d += n[k] * n[k];
    double fn = 0.0;
    for (int k = 0; k < 3; k++) n[k] /= std::sqrt(d), fn += f[k] * n[k];
    double ft[3];
    for (int k = 0; k < 3; k++) ft[k] = f[k] - fn * n[k];
    return std::make_tuple(fn, ft[1], std::sqrt(ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2]));
  };
  lmp.run(fmt::format("run {}", steps_to_slip / 3));
  auto [fn, ft_y, ft] = split();
  const double delta = u * 1e-7 * (steps_to_slip / 3);
  // At a third of the slip displacement it sticks: F_t = K_t delta, along the drag (delta = u t).
  // 0.5%: the history advances with the velocity of the previous half step, an offset of one step
  // (3/steps_to_slip ~ 1e-3 here).
  EXPECT_NEAR(ft_y, Kt * delta, 5e-3 * Kt * delta) << "sticking: Mindlin stiffness";
  // The normal force changes with the overlap by (y/2R)^2 ~ 1e-11: round-off level.
  EXPECT_NEAR(fn, Fn, 1e-6 * Fn) << "normal force on atom 1";
  lmp.run(fmt::format("run {}", steps_to_slip));
  std::tie(fn, ft_y, ft) = split();
  EXPECT_NEAR(ft, mu * fn, 1e-9 * mu * fn) << "sliding: Coulomb limit";
  EXPECT_GT(ft_y, 0.0) << "friction on the fixed sphere points along the drag";
}

// The contact history is keyed by atom ID: re-neighbouring and re-sorting atoms every step in the
// middle of a contact changes nothing (bitwise, since the same pairs are summed the same way).
TEST(PairHertzMindlin, HistorySurvivesReneighbouring)
{
  const double R = 0.01, D0 = 1e-6, u = 0.01, mu = 0.3;
  std::vector<double> force[2];
  for (int k = 0; k < 2; k++) {
    LammpsSession lmp;
    lmp.run(sheared_pair(R, D0, u, mu));
    lmp.run(k == 0 ? "neigh_modify every 1000 delay 0 check no" : "neigh_modify every 1 delay 0 check no\n"
                                                                  "atom_modify sort 1 0.005");
    for (int chunk = 0; chunk < 10; chunk++) {
      lmp.run("run 200");
      const auto f = lmp.gather("f", 3);
      force[k].insert(force[k].end(), f.begin(), f.end());
    }
  }
  ASSERT_EQ(force[0].size(), force[1].size());
  for (size_t n = 0; n < force[0].size(); n++) EXPECT_EQ(force[0][n], force[1][n]) << "sample " << n;
}

namespace {

// 40 steel spheres (R = 5 mm) converging on the centre of a 0.1 m cloud: many collisions.
std::string sphere_cloud(const std::string &coeff, const std::string &preamble = "")
{
  return preamble + "\n" + PDEM::test::contact_box("sphere", 0.5, 1) + fmt::format(R"(
region cloud sphere 0 0 0 0.05 units box
create_atoms 1 random 40 4242 cloud overlap 0.0101 units box
set group all diameter 0.01
set group all density {2}
variable vx atom -300*x
variable vy atom -300*y
variable vz atom -300*z
velocity all set v_vx v_vy v_vz units box
velocity all create 1e21 777 dist gaussian loop geom units box sum yes
pair_style pdem/hertz/mindlin
{0}
fix nve all nve/sphere
compute ke all ke
compute rke all erotate/sphere
compute pe all pe
thermo_style custom step c_ke c_rke c_pe
thermo_modify norm no
timestep 5e-7
)",
                     coeff, 0, rho_steel);
}

struct Totals {
  double p[3] = {0, 0, 0}, L[3] = {0, 0, 0}, p_scale = 0, L_scale = 0;
};

Totals momenta(LammpsSession &lmp)
{
  const auto x = lmp.gather("x", 3), v = lmp.gather("v", 3), w = lmp.gather("omega", 3);
  const auto m = lmp.gather("rmass", 1), r = lmp.gather("radius", 1);
  Totals t;
  for (size_t i = 0; i < m.size(); i++) {
    const double *xi = &x[3 * i], *vi = &v[3 * i], *wi = &w[3 * i];
    const double I = 0.4 * m[i] * r[i] * r[i];
    const double c[3] = {xi[1] * vi[2] - xi[2] * vi[1], xi[2] * vi[0] - xi[0] * vi[2], xi[0] * vi[1] - xi[1] * vi[0]};
    for (int k = 0; k < 3; k++) {
      t.p[k] += m[i] * vi[k];
      t.L[k] += m[i] * c[k] + I * wi[k];
      t.p_scale += m[i] * std::fabs(vi[k]);
      t.L_scale += m[i] * std::fabs(c[k]) + I * std::fabs(wi[k]);
    }
  }
  return t;
}

}    // namespace

// Linear and angular momentum (orbital + spin) are conserved to round-off with every effect on:
// each side of a contact gets exactly opposite forces, and the torques' lever arms add up to the
// distance of the centres.
TEST(PairHertzMindlin, MomentumIsConservedWithEveryEffect)
{
  LammpsSession lmp;
  lmp.run(sphere_cloud(fmt::format("pair_coeff * * E {} nu {} restitution 0.6 friction 0.4 rolling 0.05",
                                   E_steel, nu_steel)));
  lmp.run("run 0");
  const double ke0 = lmp.global_compute("ke");
  const Totals before = momenta(lmp);
  lmp.run("run 8000");
  const Totals after = momenta(lmp);
  EXPECT_LT(lmp.global_compute("ke"), 0.9 * ke0) << "the spheres must collide (damping dissipates)";
  EXPECT_GT(lmp.global_compute("rke"), 0.0) << "friction must spin the spheres";
  // 8000 steps of sums of 40 terms: round-off grows to ~1e-13 of the momentum scale at most.
  for (int k = 0; k < 3; k++) {
    EXPECT_NEAR(after.p[k], before.p[k], 1e-12 * before.p_scale) << "linear momentum " << k;
    EXPECT_NEAR(after.L[k], before.L[k], 1e-12 * before.L_scale) << "angular momentum " << k;
  }
}

// With every dissipative effect off (no damping, no friction) the total energy, kinetic plus
// Hertz elastic energy, is conserved.
TEST(PairHertzMindlin, EnergyIsConservedWithoutDissipation)
{
  LammpsSession lmp;
  lmp.run(sphere_cloud(fmt::format("pair_coeff * * E {} nu {}", E_steel, nu_steel)));
  lmp.run("run 0");
  const double e0 = lmp.global_compute("ke") + lmp.global_compute("pe");
  double lowest_ke = lmp.global_compute("ke");
  for (int chunk = 0; chunk < 80; chunk++) {
    lmp.run("run 100");
    lowest_ke = std::min(lowest_ke, lmp.global_compute("ke"));
    const double e = lmp.global_compute("ke") + lmp.global_compute("pe");
    // dt = 5e-7 s resolves a 5 mm steel contact (t_c ~ 3e-5 s at 3 m/s) by ~60 steps: Verlet's
    // energy error is bounded by ~(omega dt)^2/8 of the contact energy, < 1e-3 of the total.
    EXPECT_NEAR(e, e0, 1e-3 * e0) << "after " << 100 * (chunk + 1) << " steps";
  }
  EXPECT_LT(lowest_ke, 0.999 * e0) << "the spheres must collide";
}

namespace {

// Positions, velocities and spins keyed by the initial position (IDs depend on the rank count).
std::vector<double> keyed_state(LammpsSession &lmp, const std::vector<double> &x0)
{
  const auto x = lmp.gather("x", 3), v = lmp.gather("v", 3), w = lmp.gather("omega", 3);
  const size_t n = x0.size() / 3;
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return std::make_tuple(x0[3 * a], x0[3 * a + 1], x0[3 * a + 2]) <
        std::make_tuple(x0[3 * b], x0[3 * b + 1], x0[3 * b + 2]);
  });
  std::vector<double> out;
  for (size_t i : order)
    for (const auto *a : {&x, &v, &w})
      for (int k = 0; k < 3; k++) out.push_back((*a)[3 * i + k]);
  return out;
}

double largest_difference(const std::vector<double> &a, const std::vector<double> &b)
{
  double worst = 0.0;
  for (size_t k = 0; k < a.size(); k++) worst = std::max(worst, std::fabs(a[k] - b[k]));
  return worst;
}

const std::string all_effects = fmt::format("pair_coeff * * E {} nu {} restitution 0.6 friction 0.4 rolling 0.05",
                                            E_steel, nu_steel);

}    // namespace

// The colliding cloud with every effect on, on 1 and 2 ranks, newton on and off. Round-off
// differs (other summation order), and collisions amplify it; 1e-9 of the ~1 m/s, 0.1 m scales
// is far below any physical difference and far above what 3000 steps of round-off can reach.
TEST(PairHertzMindlin, OneAndTwoRanksAgree)
{
  const int np = LammpsSession::world_size();
  if (np != 2) GTEST_SKIP() << "runs under mpirun -np 2 (ctest test_pair_hertz_mindlin_np2)";
  PDEM::test::compare_one_and_all_ranks(
      [](LammpsSession &lmp, const std::string &preamble) {
        lmp.run(sphere_cloud(all_effects, preamble));
        const auto x0 = lmp.gather("x", 3);
        lmp.run("run 3000");
        return keyed_state(lmp, x0);
      },
      [](const std::vector<double> &serial, const std::vector<double> &parallel, const std::string &newton) {
        std::printf("1 vs 2 ranks (%s): largest difference %.3e\n", newton.c_str(), largest_difference(serial, parallel));
        EXPECT_LE(largest_difference(serial, parallel), 1e-9) << newton;
      });
}

// write_restart in the middle of contacts and read_restart continue as the unbroken run: the
// contact history (tangential and rolling springs) comes back from the restart file.
TEST(PairHertzMindlin, RestartMidContactContinuesTheRun)
{
  const std::string file = scratch_path("contact.restart");
  std::vector<double> straight, x0;
  {
    LammpsSession lmp;
    lmp.run(sphere_cloud(all_effects));
    x0 = lmp.gather("x", 3);
    lmp.run("run 4000\nwrite_restart " + file + "\nrun 1500");
    straight = keyed_state(lmp, x0);
  }
  {
    LammpsSession lmp;
    lmp.run("read_restart " + file + "\ncomm_modify vel yes\nfix nve all nve/sphere\nrun 0");
    // Contacts are under way at the split, or the test would prove nothing.
    EXPECT_GT(lmp.thermo("pe"), 0.0) << "no contact at the restart point";
    lmp.run("run 1500");
    // Same ranks, but atoms come back in another local order: round-off only.
    EXPECT_LE(largest_difference(straight, keyed_state(lmp, x0)), 1e-9);
  }
  // Without the history the run differs visibly: prove the comparison can fail.
  LammpsSession fresh;
  fresh.run("read_restart " + file + "\ncomm_modify vel yes\nfix nve all nve/sphere\nrun 0\nunfix PDEM_CONTACTS\nrun 1500");
  EXPECT_GT(largest_difference(straight, keyed_state(fresh, x0)), 1e-7);
}

// A PD plate hit obliquely by a sphere, pdem/pmb and pdem/hertz/mindlin under hybrid/overlay, with
// friction and alpha, split by a restart file written inside one run. LAMMPS's hybrid styles keep
// their sub-styles' settings in a restart file but not their coefficients, so the continued deck
// gives its pair_coeff lines again; that must not rebuild the families (from the deformed
// positions) or drop the contact springs. The atoms come back in another local order, so sums
// run in another order: round-off of ~1e-17 m and ~1e-13 m/s, grown by 150 steps of contact;
// the bound, 1e-9 in metres, m/s and rad/s alike, is far above that and far below what a lost
// state does (without the springs: > 1e-7, below). Damage is a sum of the same bond volumes in
// the same order per point: equal up to round-off of its last bits (1e-12).
// A run split by write_restart and read_restart in another LAMMPS instance repeats the straight
// run bit for bit on one rank, with damping, friction, rolling and an adaptive step. The step's
// force came from the dashpot at half-step velocities, which the file does not hold; the set-up of
// the continued run puts back the contact force the straight run had (fix PDEM/CONTACTS keeps it)
// instead of recomputing it at full-step velocities (issue #29: 1e-5 of the force at the split,
// 2e-9 m later). A 'run 0' before continuing recomputes it so, and the runs differ (the check can
// fail). On two ranks the sums of a restarted run could come in another order: 1e-12 m allowed
// there (observed: bitwise too).
TEST(PairHertzMindlin, RestartFileContinuesADampedContactBitForBit)
{
  const std::string files = scratch_path("damped.*.restart");
  std::string file = files;
  file.replace(file.find('*'), 1, "3000");
  const std::string adapt = "fix a all pdem/adapt 1 contact 20 dtmax 2e-6\n";
  std::vector<double> straight, x0;
  {
    // One run of 4,500 steps (a second run command would itself recompute the force at its set-up);
    // the file written at step 3,000 is all the continuation has.
    LammpsSession lmp;
    lmp.run(sphere_cloud(all_effects) + adapt + "run 0");
    x0 = lmp.gather("x", 3);
    lmp.run("restart 3000 " + files + "\nrun 4500");
    straight = keyed_state(lmp, x0);
  }
  auto continued = [&](const std::string &before) {
    LammpsSession lmp;
    lmp.run("read_restart " + file + "\ncomm_modify vel yes\nfix nve all nve/sphere\n" + adapt + before + "run 1500");
    return keyed_state(lmp, x0);
  };
  const double split = largest_difference(straight, continued(""));
  const double with_run0 = largest_difference(straight, continued("run 0\n"));
  if (LammpsSession::world_rank() == 0)
    std::printf("restart of a damped contact: %.3e (straight vs continued), %.3e with a run 0 between\n", split,
                with_run0);
  if (LammpsSession::world_size() == 1) EXPECT_EQ(split, 0.0);
  EXPECT_LE(split, 1e-12);
  EXPECT_GT(with_run0, 1e-13) << "a force recomputed at full-step velocities changed nothing: no check";
}

// read_restart sizes every atom's store by the one record size the file gives, which rank 0 writes:
// it must be the largest record of any rank. Here all contacts are on rank 1 (a packed block of
// 27 spheres at x > 0, each touching up to 6 others) and rank 0 holds a sphere that touches
// nothing; a size from rank 0 alone would cut rank 1's records short when the file is read. On
// one rank the same deck checks the plain case. Bound as in the test above: bitwise on one rank,
// 1e-12 on two (observed bitwise too).
TEST(PairHertzMindlin, RestartFileHoldsTheLargestContactRecordOfAnyRank)
{
  const std::string file = scratch_path("lopsided.restart");
  const std::string deck = "processors * 1 1\n" + PDEM::test::contact_box("sphere", 0.05, 1) + fmt::format(R"(
lattice sc 0.0099
region block block 0.009 0.038 -0.0135 0.0135 -0.0135 0.0135 units box
create_atoms 1 region block
create_atoms 1 single -0.03 0 0 units box
set group all diameter 0.01
set group all density {}
velocity all create 1e22 4321 dist gaussian loop geom units box
pair_style pdem/hertz/mindlin
pair_coeff * * E {} nu {} friction 0.4 rolling 0.05
fix nve all nve/sphere
compute pe all pe
thermo_style custom step c_pe
timestep 2e-8
)",
                                                                                         rho_steel, E_steel, nu_steel);
  std::vector<double> straight, x0;
  {
    LammpsSession lmp;
    lmp.run(deck + "run 0");
    ASSERT_EQ(lmp.natoms(), 28);
    x0 = lmp.gather("x", 3);
    lmp.run("run 300\nwrite_restart " + file + "\nrun 300");
    straight = keyed_state(lmp, x0);
  }
  auto continued = [&](const std::string &after_setup) {
    LammpsSession lmp;
    lmp.run("read_restart " + file + "\ncomm_modify vel yes\nfix nve all nve/sphere\nrun 0");
    EXPECT_GT(lmp.thermo("pe"), 0.0) << "no contact at the restart point";
    lmp.run(after_setup + "run 300");
    return keyed_state(lmp, x0);
  };
  const double split = largest_difference(straight, continued(""));
  if (LammpsSession::world_size() == 1) EXPECT_EQ(split, 0.0);
  EXPECT_LE(split, 1e-12);
  // Without the history the run differs visibly: the comparison can fail.
  EXPECT_GT(largest_difference(straight, continued("unfix PDEM_CONTACTS\n")), 1e-9);
}

TEST(PairHertzMindlin, HybridImpactSplitByRestartContinuesTheRun)
{
  const std::string files = scratch_path("hybrid.*.restart");
  const std::string coeffs = R"(
pair_coeff 1 1 pdem/pmb E 22.35e9 rho 2200 s0 5e-4 alpha 0.25
pair_coeff 1 1 pdem/hertz/mindlin E 22.35e9 nu 0.25 friction 0.3
pair_coeff 2 2 pdem/hertz/mindlin E 205e9 nu 0.3
pair_coeff 1 2 pdem/hertz/mindlin E 22.35e9 205e9 nu 0.25 0.3 friction 0.3
)";
  const std::string integrate = R"(comm_modify vel yes
fix nveplate plate nve
fix nveball ball nve/sphere
compute dmg all pdem/damage/atom
timestep 1e-8
)";
  // 13 x 13 x 5 points at 0.5 mm; the sphere (R = 1.5 mm) 1 um above the top centre point.
  const std::string scene = PDEM::test::contact_box("hybrid sphere peri", 0.01, 2) + R"(
lattice sc 0.0005
region plate block -6.1 6.1 -6.1 6.1 -4.1 0.1
create_atoms 1 region plate
set type 1 diameter 0.0005
set type 1 volume 1.25e-10
set type 1 mass 2.75e-7
create_atoms 2 single 0 0 0.001751 units box
set type 2 diameter 0.003
set type 2 density 7945
group plate type 1
group ball type 2
velocity ball set 20 0 -80 units box
pair_style hybrid/overlay pdem/pmb 0.0015001 partial_volume no pdem/hertz/mindlin
)" + coeffs + integrate;
  std::vector<double> straight, x0, damage_at_split, damage_straight;
  {
    // One run of 300 steps: the file written at step 150 is all the continuation has.
    LammpsSession lmp;
    lmp.run(scene + "run 0");
    x0 = lmp.gather("x", 3);
    lmp.run("restart 150 " + files + "\nrun 300");
    straight = keyed_state(lmp, x0);
    damage_straight = lmp.gather("c_dmg", 1);
  }
  std::string file = files;
  file.replace(file.find('*'), 1, "150");
  auto continued = [&](const std::string &after_setup, std::vector<double> &damage) {
    LammpsSession lmp;
    lmp.run("read_restart " + file + "\n" + coeffs + integrate + "run 0");
    damage_at_split = lmp.gather("c_dmg", 1);
    lmp.run(after_setup + "run 150");
    damage = lmp.gather("c_dmg", 1);
    return keyed_state(lmp, x0);
  };
  std::vector<double> damage;
  EXPECT_LE(largest_difference(straight, continued("", damage)), 1e-9);
  EXPECT_LE(largest_difference(damage_straight, damage), 1e-12) << "damage after the continued run";
  // The split falls inside the impact: bonds break after it, or the bonds would prove nothing ...
  const double sum_at_split = std::accumulate(damage_at_split.begin(), damage_at_split.end(), 0.0);
  EXPECT_GT(std::accumulate(damage_straight.begin(), damage_straight.end(), 0.0), 1.01 * sum_at_split)
      << "damage must grow after the restart point";
  EXPECT_GT(sum_at_split, 0.0) << "bonds must have broken before the restart point";
  // ... and the contact springs matter: without them the continuation differs.
  EXPECT_GT(largest_difference(straight, continued("unfix PDEM_CONTACTS\n", damage)), 1e-7);
}

// PD points that share an intact bond never touch through the contact style; once the bond is
// broken (fragments) they do, when the deck covers PD-PD pairs.
TEST(PairHertzMindlin, BondedPdPointsDoNotTouchBrokenOnesDo)
{
  const double r = 0.0005, V = 8 * r * r * r, rho = 2200, E = 22.35e9;
  auto scene = [&](double s0, const std::string &styles) {
    return PDEM::test::contact_box("hybrid sphere peri", 0.01, 1) + fmt::format(R"(
create_atoms 1 single 0 0 0 units box
create_atoms 1 single {0} 0 0 units box
set type 1 diameter {1}
set type 1 volume {2}
set type 1 mass {3}
pair_style hybrid/overlay {7}
pair_coeff 1 1 pdem/pmb E {4} rho {5} s0 {6}
pair_coeff 1 1 pdem/hertz/mindlin E {4} nu 0.25
fix nve all nve
run 0
)",
                       2 * r, 2 * r, V, rho * V, E, rho, s0, styles);
  };
  const double c = 12.0 * E / (pi * std::pow(0.0015, 4));
  const double D = 1e-6;    // push the points together by 1 um
  // Either order of the sub-styles (the contact style finds pdem/pmb's families in setup()).
  for (const std::string styles : {"pdem/pmb 0.0015 partial_volume no pdem/hertz/mindlin",
                                   "pdem/hertz/mindlin pdem/pmb 0.0015 partial_volume no"})
  for (double s0 : {1.0, 1e-4}) {
    SCOPED_TRACE(styles);
    LammpsSession lmp;
    lmp.run(scene(s0, styles));
    // s0 = 1e-4: first pull the bond apart so that it breaks, then push the points together.
    if (s0 < 1.0) lmp.run(fmt::format("set atom 2 x {}\nrun 0", 2 * r * 1.01));
    lmp.run(fmt::format("set atom 2 x {:.17g}\nrun 0", 2 * r - D));
    const double fx = lmp.gather("f", 3)[0];
    const double bond = -c * (D / (2 * r)) * V * V;    // compressed bond pushes atom 1 to -x
    const double E_star = E / (2 * (1 - 0.0625));
    const double hertz = -4.0 / 3.0 * E_star * std::sqrt(0.5 * r) * std::pow(D, 1.5);
    if (s0 == 1.0)
      EXPECT_NEAR(fx, bond, 1e-9 * std::fabs(bond)) << "bonded: bond force only";
    else
      EXPECT_NEAR(fx, hertz, 1e-9 * std::fabs(hertz)) << "broken: Hertz contact only";
  }
}

// Two PD points whose bond has broken, pressed together by D: the contact's energy, per-atom
// energy and virial are Hertz's, counted once: each end evaluates the contact for itself and
// tallies half, whether the other end is local or (on two ranks) a ghost. Analytic: W = 8/15 E* sqrt(R*) D^5/2 and the virial
// pressure p_xx = r F / V_box with F = 4/3 E* sqrt(R*) D^3/2, r = 2 r_PD - D. Bound 1e-9 relative:
// round-off of the sums.
TEST(PairHertzMindlin, PdContactEnergyAndVirialAreCountedOnce)
{
  const double r = 0.0005, V = 8 * r * r * r, rho = 2200, E = 22.35e9, D = 1e-6, box = 0.02;
  LammpsSession lmp;
  lmp.run("processors * 1 1\n" + PDEM::test::contact_box("hybrid sphere peri", 0.5 * box, 1) + fmt::format(R"(
create_atoms 1 single -{0} 0 0 units box
create_atoms 1 single {0} 0 0 units box
set type 1 diameter {1}
set type 1 volume {2}
set type 1 mass {3}
pair_style hybrid/overlay pdem/pmb 0.0015 partial_volume no pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E {4} rho {5} s0 1e-4
pair_coeff 1 1 pdem/hertz/mindlin E {4} nu 0.25 friction 0.3
compute dmg all pdem/damage/atom
compute eatom all pe/atom
compute p all pressure NULL virial
thermo_style custom step pe c_p[1] c_p[2]
fix nve all nve
run 0
set atom 2 x {6}
run 0
set atom 1 x {7:.17g}
set atom 2 x {8:.17g}
run 0
)",
                                                                                         r * 1.01, 2 * r, V, rho * V, E, rho,
                                                                                         r * 1.02, -(r - 0.5 * D), r - 0.5 * D));
  ASSERT_EQ(lmp.gather("c_dmg", 1)[0], 1.0) << "the bond must have broken";
  const double E_star = E / (2 * (1 - 0.0625)), R_star = 0.5 * r;
  const double W = 8.0 / 15.0 * E_star * std::sqrt(R_star) * std::pow(D, 2.5);
  const double F = 4.0 / 3.0 * E_star * std::sqrt(R_star) * std::pow(D, 1.5);
  EXPECT_NEAR(lmp.thermo("pe"), W, 1e-9 * W);
  const auto eatom = lmp.gather("c_eatom", 1);
  EXPECT_NEAR(eatom[0], 0.5 * W, 1e-9 * W);
  EXPECT_NEAR(eatom[1], 0.5 * W, 1e-9 * W);
  const double pxx = (2 * r - D) * F / (box * box * box);
  EXPECT_NEAR(lmp.global_compute("p", 0), pxx, 1e-9 * pxx);
  EXPECT_NEAR(lmp.global_compute("p", 1), 0.0, 1e-9 * pxx);
  const auto f = lmp.gather("f", 3);
  EXPECT_NEAR(f[0], -F, 1e-9 * F);
  EXPECT_EQ(f[3], -f[0]) << "the two ends' forces are opposite to the bit";
}

// Crushed glass: 125 PD points with no bonds (the horizon below the spacing: free PD particles, as
// fragments are), squeezed towards their centre, touch with friction. Sorting moves atoms to other
// slots, and each atom's springs (fix PDEM/CONTACTS keeps them in one pool, an offset per atom)
// must move with it: sorting and re-neighbouring at every step must give the run without sorting,
// to round-off (1e-9, in metres, m/s and rad/s, as in OneAndTwoRanksAgree; observed: bitwise).
// Without the springs (the history fix deleted half-way, so that every contact restarts from a
// relaxed spring) the run differs by far more: the check can fail.
TEST(PairHertzMindlin, PdContactsKeepTheirSpringsWhenAtomsAreSorted)
{
  const double dx = 0.001, rho = 2200, E = 22.35e9;
  const std::string deck = PDEM::test::contact_box("hybrid sphere peri", 0.01, 1) + fmt::format(R"(
lattice sc {0}
region block block 0 4 0 4 0 4
create_atoms 1 region block
set type 1 diameter {0}
set type 1 volume {1}
set type 1 mass {2}
pair_style hybrid/overlay pdem/pmb {3} partial_volume no pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E {4} rho {5} s0 5e-4
pair_coeff 1 1 pdem/hertz/mindlin E {4} nu 0.25 friction 0.3
variable vx atom -200*(x-0.0015)
variable vy atom -150*(y-0.0015)
variable vz atom -100*(z-0.0015)
velocity all set v_vx v_vy v_vz units box
velocity all create 1e14 99 dist gaussian loop geom units box sum yes
compute pe all pair pdem/hertz/mindlin
thermo_style custom step c_pe
neighbor 0.0001 bin
fix nve all nve
timestep 2e-9
run 0
)",
                                                                                           dx, dx * dx * dx, rho * dx * dx * dx,
                                                                                           0.51 * dx, E, rho);
  std::vector<double> x0;
  auto state_after = [&](const std::string &settings, bool drop_springs = false) {
    LammpsSession lmp;
    lmp.run(deck);
    if (x0.empty()) x0 = lmp.gather("x", 3);
    lmp.run(settings);
    double most_pe = 0.0;
    for (int chunk = 0; chunk < 10; chunk++) {
      lmp.run("run 60");
      most_pe = std::max(most_pe, lmp.global_compute("pe"));
      if (drop_springs && chunk == 4) lmp.run("unfix PDEM_CONTACTS");
    }
    EXPECT_GT(most_pe, 0.0) << "no contacts: the test would prove nothing";
    return keyed_state(lmp, x0);
  };
  const auto plain = state_after("neigh_modify every 1000 delay 0 check no\natom_modify sort 0 0");
  const auto sorted = state_after("neigh_modify every 1 delay 0 check no\natom_modify sort 1 0.0005");
  const double sort_spread = largest_difference(plain, sorted);
  const double no_springs =
      largest_difference(plain, state_after("neigh_modify every 1000 delay 0 check no\natom_modify sort 0 0", true));
  if (LammpsSession::world_rank() == 0)
    std::printf("crushed PD points: sorted vs not %.3e, without springs %.3e\n", sort_spread, no_springs);
  EXPECT_LE(sort_spread, 1e-9);
  EXPECT_GT(no_springs, 1e-7) << "the springs changed nothing: no check";
}

// A bond that breaks during a run makes its pair a contact candidate in that run (the style keeps
// only unbonded pairs between re-neighbourings and adds a pair when its bond breaks). Point B flies
// off bonded point A at v, the bond (s0 = 1e-5) breaks after 10 nm, a reflecting wall 10 um out
// sends B back at v, and B must bounce off A as Hertz says: A does not move (not integrated), so
// 1/2 m_B v^2 = 8/15 E* sqrt(R*) D^5/2 gives the peak overlap, and the rebound speed is v. No
// re-neighbouring happens (skin 2 mm, B moves 10 um). On 2 ranks A and B are on different ranks.
// Tolerance 1%: the bond takes 0.08% of the kinetic energy before it breaks, the overlap is sampled
// every 10 steps (0.1 us against a 7.7 us contact: < 0.05%), and dt/t_c = 0.13%.
TEST(PairHertzMindlin, PdPointsWhoseBondBreaksInARunTouchInThatRun)
{
  const double r = 0.0005, V = 8 * r * r * r, rho = 2200, E = 22.35e9, v = 1.0, dt = 1e-8;
  // Either order of the sub-styles: the contact style finds pdem/pmb's families in setup().
  for (const char *styles : {"pdem/pmb 0.0015 partial_volume no pdem/hertz/mindlin",
                             "pdem/hertz/mindlin pdem/pmb 0.0015 partial_volume no"}) {
  SCOPED_TRACE(styles);
  LammpsSession lmp;
  lmp.run("processors * 1 1\n" + PDEM::test::contact_box("hybrid sphere peri", 0.01, 1) + fmt::format(R"(
neighbor 0.002 bin
create_atoms 1 single -0.0002 0 0 units box
create_atoms 1 single 0.0008 0 0 units box
set type 1 diameter {0}
set type 1 volume {1}
set type 1 mass {2}
pair_style hybrid/overlay {7}
pair_coeff 1 1 pdem/pmb E {3} rho {4} s0 1e-5
pair_coeff 1 1 pdem/hertz/mindlin E {3} nu 0.25
group b id 2
velocity b set {5} 0 0 units box
fix nve b nve
fix wall b wall/reflect xhi 0.00081 units box
compute dmg all pdem/damage/atom
timestep {6}
run 0
)",
                                                                              2 * r, V, rho * V, E, rho, v, dt, styles));
  const double E_star = E / (2 * (1 - 0.0625));
  const double D_hertz = std::pow(15.0 * rho * V * v * v / (16.0 * E_star * std::sqrt(0.5 * r)), 0.4);
  double D_max = 0.0, vx = 0.0;
  for (int chunk = 0; chunk < 300 && !::testing::Test::HasFailure(); chunk++) {
    lmp.run("run 10 pre no post no");
    const auto x = lmp.gather("x", 3), vel = lmp.gather("v", 3);
    D_max = std::max(D_max, 2 * r - (x[3] - x[0]));
    vx = vel[3];
  }
  EXPECT_EQ(lmp.gather("c_dmg", 1)[0], 1.0) << "the bond must have broken";
  EXPECT_NEAR(D_max, D_hertz, 0.01 * D_hertz) << "peak overlap of B on A";
  EXPECT_NEAR(vx, v, 0.01 * v) << "B leaves A at the speed it came";
  }
}

// Every malformed argument gives a LAMMPS error that names what is wrong.
// A fixed step that does not resolve the contacts is warned about once a run, naming the limit
// (10 steps per contact half period; doc/theory.md 4.2): at t_c/4 it is, at t_c/200 or with fix
// pdem/adapt resolving contacts it is not.
TEST(PairHertzMindlin, FixedStepAboveTheContactLimitIsWarned)
{
  const double m = rho_steel * 4.0 / 3.0 * pi * 0.01 * 0.01 * 0.01;
  const Hertz h{0.5 * m, 0.5 * 0.01, E_steel / (2.0 * (1.0 - nu_steel * nu_steel)), 1.0};
  struct Case {
    std::string setting;
    bool warned;
  };
  for (const Case &c : {Case{fmt::format("timestep {}", h.time() / 4.0), true},
                        Case{fmt::format("timestep {}", h.time() / 200.0), false},
                        Case{fmt::format("timestep {}\nfix a all pdem/adapt 1 contact 10", h.time() / 4.0), false}}) {
    const std::string text = PDEM::test::log_of(
        two_spheres(0.01, 1e-6, 1.0, fmt::format("pair_coeff 1 1 E {} nu {} restitution 0.5", E_steel, nu_steel)) +
        c.setting + "\nrun 400");
    if (LammpsSession::world_rank() != 0) continue;
    EXPECT_EQ(PDEM::test::occurrences(text, "is above the contact resolution limit"), c.warned ? 1u : 0u)
        << c.setting << "\n" << text;
  }
}

// fix pdem/adapt's contact limit also covers pairs not yet in the neighbor list: no atom moves more
// than half the skin per step. Two spheres 5 mm apart (50 skins) closing at 20 m/s under a ceiling
// of 1e-4 s, with only the contact criterion on: before, the first step took them from outside the
// list to far beyond Hertz's peak overlap (issue #29: 86% of the radius; here, without the skin
// limit, 1.0e-3 m, 4.4 times Hertz's); now the peak is Hertz's within 1% (observed 0.2%).
TEST(PairHertzMindlin, AdaptiveStepSeesPairsBeyondTheNeighborList)
{
  const double R = 0.01, v = 20.0, m = rho_steel * 4.0 / 3.0 * pi * R * R * R;
  const Hertz h{0.5 * m, 0.5 * R, E_steel / (2.0 * (1.0 - nu_steel * nu_steel)), v};
  LammpsSession lmp;
  lmp.run(two_spheres(R, 0.005, v, fmt::format("pair_coeff 1 1 E {} nu {}", E_steel, nu_steel)) +
          "neighbor 0.0001 bin\nfix a all pdem/adapt 1 contact 10 pd off displace off dtmax 1e-4\ntimestep 1e-4\nrun 0");
  double peak = 0.0;
  for (int step = 0; step < 2000; step++) {
    lmp.run("run 1 pre no post no");
    const auto x = lmp.gather("x", 3);
    peak = std::max(peak, 2 * R - (x[3] - x[0]));
    if (peak > 0.0 && x[3] - x[0] > 2 * R + 0.001) break;
  }
  if (lmp.rank() == 0) std::printf("peak overlap %.6e (Hertz %.6e)\n", peak, h.overlap());
  EXPECT_NEAR(peak, h.overlap(), 0.01 * h.overlap());
}

namespace {
// Three steel spheres on the x axis: B at 0 between A and C, overlapping A by D_AB and C by D_BC
// (elastic, frictionless); `style` the pair_style line's arguments.
std::string chain(double R, double D_AB, double D_BC, const std::string &style)
{
  return PDEM::test::contact_box("sphere", 0.1, 1) +
         fmt::format("create_atoms 1 single {} 0 0 units box\ncreate_atoms 1 single 0 0 0 units box\n"
                     "create_atoms 1 single {} 0 0 units box\nset group all diameter {}\nset group all density {}\n"
                     "pair_style {}\npair_coeff 1 1 E {} nu {}\nfix nve all nve/sphere\nrun 0\n",
                     -(2 * R - D_AB), 2 * R - D_BC, 2 * R, rho_steel, style, E_steel, nu_steel);
}
}    // namespace

// partner_average (the paper's eqs. 14, 19, 24): an atom's contact force is the sum over its
// partners divided by their number N_i. In a chain A-B-C, B (two partners) receives half of the sum
// of its two Hertz forces and A and C their full force, so the forces no longer sum to zero: they
// sum to (F_AB + F_CB)/2, the force of the two outer contacts on the outer spheres, halved. Checked
// against Hertz's F = 4/3 E* sqrt(R*) D^(3/2) by hand (1e-12); the default sums to zero (1e-12 of
// the forces), and with two spheres only (N = 1 each) both forms agree to the bit.
TEST(PairHertzMindlin, PartnerAverageBreaksMomentumBalanceByTheImbalance)
{
  const double R = 0.01, E_star = E_steel / (2.0 * (1.0 - nu_steel * nu_steel)), R_star = 0.5 * R;
  const double D_AB = 2e-5, D_BC = 5e-6;
  auto hertz = [&](double D) { return 4.0 / 3.0 * E_star * std::sqrt(R_star) * std::pow(D, 1.5); };
  const double F_A = -hertz(D_AB), F_C = hertz(D_BC);    // x forces on A (pushed to -x) and C (+x)
  const double F_B = 0.5 * (hertz(D_AB) - hertz(D_BC));  // half of B's two forces
  std::vector<double> averaged, pairwise;
  {
    LammpsSession lmp;
    lmp.run(chain(R, D_AB, D_BC, "pdem/hertz/mindlin partner_average"));
    averaged = lmp.gather("f", 3);
  }
  {
    LammpsSession lmp;
    lmp.run(chain(R, D_AB, D_BC, "pdem/hertz/mindlin"));
    pairwise = lmp.gather("f", 3);
  }
  const double scale = hertz(D_AB);
  EXPECT_NEAR(averaged[0], F_A, 1e-12 * scale);
  EXPECT_NEAR(averaged[3], F_B, 1e-12 * scale);
  EXPECT_NEAR(averaged[6], F_C, 1e-12 * scale);
  const double sum_averaged = averaged[0] + averaged[3] + averaged[6];
  EXPECT_NEAR(sum_averaged, 0.5 * (F_A + F_C), 1e-12 * scale) << "the momentum imbalance per unit time";
  EXPECT_GT(std::fabs(sum_averaged), 0.1 * scale) << "the check can fail";
  EXPECT_NEAR(pairwise[0] + pairwise[3] + pairwise[6], 0.0, 1e-12 * scale) << "pairwise: momentum conserved";
  // Two spheres: one partner each, the same forces.
  std::vector<double> two_avg, two_pair;
  for (const char *style : {"pdem/hertz/mindlin partner_average", "pdem/hertz/mindlin"}) {
    LammpsSession lmp;
    lmp.run(two_spheres(R, 1e-6, 1.0, fmt::format("pair_coeff 1 1 E {} nu {} restitution 0.5 friction 0.3", E_steel,
                                                  nu_steel), style) +
            fmt::format("set atom 1 vy 0.3\ntimestep {}\nrun 3000", 5e-8));
    (std::string(style).find("average") != std::string::npos ? two_avg : two_pair) = lmp.gather("v", 3);
  }
  for (size_t k = 0; k < two_avg.size(); k++) EXPECT_EQ(two_avg[k], two_pair[k]) << "component " << k;
}

// Friction dropped between runs of a damped scene: the history keeps its partners but no values
// (only the last contact force, for exact restarts); moving such records between atoms (here by
// delete_atoms, which compacts the arrays) once dereferenced the freed values and crashed.
TEST(PairHertzMindlin, FrictionDroppedBetweenRunsKeepsRunning)
{
  LammpsSession lmp;
  lmp.run(sphere_cloud(all_effects) + "run 2000");
  lmp.run(fmt::format("pair_coeff * * E {} nu {} restitution 0.6\nrun 0\n", E_steel, nu_steel) +
          "group first id 1\ndelete_atoms group first\nrun 200");
  EXPECT_EQ(lmp.thermo("step"), 2200.0);
}

TEST(PairHertzMindlin, BadInputGivesClearErrors)
{
  const std::string scene = R"(
units si
atom_style sphere
atom_modify map array
region box block 0 1 0 1 0 1 units box
create_box 3 box
create_atoms 1 single 0.5 0.5 0.5 units box
comm_modify vel yes
)";
  const std::string good = "E 206e9 nu 0.28";
  PDEM::test::expect_errors(scene, {
      {"pair_style pdem/hertz/mindlin fast", "unknown keyword 'fast' (known: limit_damping partner_average)"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 E abc nu 0.3", "keyword E expects a number"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 E -5 nu 0.3", "keyword E expects a positive number"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 E 1e9 nu 0.7", "keyword nu expects a Poisson's ratio in (-1, 0.5)"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 E 1e9", "needs E and nu"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 nu 0.3", "needs E and nu"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 " + good + " G -1", "keyword G expects a positive number"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 " + good + " restitution 0", "keyword restitution expects a number in (0,1]"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 " + good + " restitution 1.5", "keyword restitution expects a number in (0,1]"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 " + good + " restitution", "keyword restitution needs a value"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 " + good + " damping -0.1", "keyword damping expects a number >= 0"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 " + good + " restitution 0.5 damping 0.2", "restitution or damping, not both"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 " + good + " tangential_damping x", "keyword tangential_damping expects a number"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 " + good + " friction -1", "keyword friction expects a number >= 0"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 " + good + " rolling nan", "keyword rolling expects"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 " + good + " sticky 1", "unknown keyword 'sticky'"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 2*3 E 1e9 nu 0.3", "E, nu and G belong to types"},
      {"pair_style hybrid pdem/hertz/mindlin zero 1.0\npair_coeff * * zero\npair_coeff 2 2 pdem/hertz/mindlin " +
           good + "\npair_coeff 1 2 pdem/hertz/mindlin friction 0.3\nrun 0",
       "type 1 touches type 2 but has no E and nu"},
      {"pair_style pdem/hertz/mindlin\npair_coeff 1 1 " + good + "\nrun 0", "All pair coeffs are not set"},
      {"comm_modify vel no\npair_style pdem/hertz/mindlin\npair_coeff * * " + good + "\nrun 0", "needs ghost velocities"},
  });
  LammpsSession lmp;
  const std::string err = lmp.error_of("units si\natom_style atomic\nregion box block 0 1 0 1 0 1\ncreate_box 1 box\n"
                                       "create_atoms 1 single 0.5 0.5 0.5\nmass 1 1\ncomm_modify vel yes\n"
                                       "pair_style pdem/hertz/mindlin\npair_coeff * * " + good + "\nrun 0");
  EXPECT_NE(err.find("use 'atom_style sphere'"), std::string::npos) << err;
}

// A two-sphere clump (fix rigid/small) hits a free sphere off its axis: the clump receives the
// contact forces and torques of its spheres, so linear momentum is conserved to round-off and,
// with an elastic contact, the kinetic energy (translation + rotation) comes back.
TEST(PairHertzMindlin, RigidClumpGetsConsistentForceAndTorque)
{
  const double R = 0.005;
  LammpsSession lmp;
  lmp.run(fmt::format(R"(
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
fix mol all property/atom mol ghost yes
region box block -0.2 0.2 -0.2 0.2 -0.2 0.2 units box
create_box 1 box
create_atoms 1 single -0.02 0 0 units box
create_atoms 1 single -0.02 {0} 0 units box
create_atoms 1 single 0.0 {1} 0 units box
set group all diameter {2}
set group all density {3}
set atom 1*2 mol 1
set atom 3 mol 2
group clump id 1 2
group ball id 3
velocity clump set 1.0 0 0 units box
pair_style pdem/hertz/mindlin
pair_coeff * * E {4} nu {5} friction 0.3
neigh_modify exclude molecule/intra clump
fix rig clump rigid/small molecule
fix nve ball nve/sphere
compute ke_ball ball ke
compute rke_ball ball erotate/sphere
compute ke_clump clump ke/rigid rig
compute rke_clump clump erotate/rigid rig
thermo_style custom step c_ke_ball c_rke_ball c_ke_clump c_rke_clump
thermo_modify norm no
timestep 2e-7
run 0
)",
                      2 * R, 1.5 * R, 2 * R, rho_steel, E_steel, nu_steel));
  auto totals = [&]() {
    const auto v = lmp.gather("v", 3), m = lmp.gather("rmass", 1);
    double p = 0.0, scale = 0.0;
    for (size_t i = 0; i < m.size(); i++) p += m[i] * v[3 * i], scale += m[i] * std::fabs(v[3 * i]);
    // The clump's energy from its rigid-body motion (its atoms' velocities would count rotation twice).
    const double e = lmp.global_compute("ke_ball") + lmp.global_compute("rke_ball") + lmp.global_compute("ke_clump") +
        lmp.global_compute("rke_clump");
    return std::make_tuple(p, scale, e);
  };
  const auto [p0, scale, e0] = totals();
  lmp.run("run 100000");
  const auto [p1, scale1, e1] = totals();
  const auto v = lmp.gather("v", 3);
  EXPECT_GT(v[6], 0.1) << "the ball must have been hit";
  EXPECT_GT(lmp.global_compute("rke_clump"), 1e-6 * e0) << "an off-axis hit must spin the clump";
  EXPECT_NEAR(p1, p0, 1e-12 * scale);
  // Friction dissipates only while the contact slides; the energy lost is bounded by the work of
  // lambda F_n over the slip, here well below 5% of the kinetic energy, and it cannot grow beyond
  // the integrators' error: velocity Verlet over a contact resolved by ~130 steps,
  // ~(pi/130)^2/4 = 1.5e-4, plus that of the rigid-body rotation update; 1e-3 bounds both.
  EXPECT_LE(e1, e0 * (1.0 + 1e-3));
  EXPECT_GT(e1, 0.95 * e0);
}

// Rolling resistance at its cap: a sphere rolling without slip on a flat feels the resisting
// torque M = mu_r R* F_n (Ai et al. 2011). With F_n = m g and R* ~ R (flat bed), rigid-body
// mechanics gives a constant deceleration a = M R / (I + m R^2) = (5/7) mu_r g (I = 2/5 m R^2).
TEST(PairHertzMindlin, RollingResistanceDeceleratesARollingSphere)
{
  const double R = 0.01, v0 = 0.5, mu = 0.5, mu_r = 0.02;
  LammpsSession lmp;
  lmp.run(sphere_on_bed(R, v0, fmt::format("pair_coeff * * E {} nu {} restitution 0.5 friction {} rolling {}",
                                           E_steel, nu_steel, mu, mu_r)));
  // Start in pure rolling: omega_y = v / R.
  lmp.run(fmt::format("set atom 2 omega 0 {} 0\ntimestep 1e-5\nrun 2000", v0 / R));
  const double v1 = lmp.gather("v", 3)[3];
  lmp.run("run 2000");
  const double v2 = lmp.gather("v", 3)[3], w2 = lmp.gather("omega", 3)[4];
  const double expected = 5.0 / 7.0 * mu_r * 9.81;
  const double measured = (v1 - v2) / (2000 * 1e-5);
  if (lmp.rank() == 0)
    std::printf("rolling resistance: deceleration %.5f m/s^2 (theory %.5f)\n", measured, expected);
  // 2%: R* = R Rb/(R + Rb) is 1e-4 below R, and the normal force oscillates slightly about m g.
  EXPECT_NEAR(measured, expected, 0.02 * expected);
  EXPECT_NEAR(w2 * R, v2, 1e-3 * v0) << "still rolling without slip";
}
