// Unit tests for src/laws/hertz_mindlin.h (no LAMMPS).
//
//   g++ -std=c++17 -O2 -Isrc unittest/laws/test_hertz_mindlin.cpp -lgtest -lgtest_main -pthread
//
// Every tolerance is stated next to its check with the reason for its size.  The analytic
// formulas are re-derived here, independently of the header's helpers, so that a wrong constant
// in the header cannot cancel out.

#include "laws/hertz_mindlin.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

using namespace PDEM::laws;

namespace {

constexpr double PI = 3.14159265358979323846;

// Steel (Walayat et al. 2023, section 4.1): E = 206 GPa, nu = 0.28, rho = 7833 kg/m³.
constexpr double E_STEEL = 206e9, NU_STEEL = 0.28, RHO_STEEL = 7833.0;

double sphere_mass(double rho, double r) { return rho * 4.0 / 3.0 * PI * r * r * r; }

SphereProps steel_sphere(double r)
{
  return {E_STEEL, NU_STEEL, shear_modulus_from(E_STEEL, NU_STEEL), r, sphere_mass(RHO_STEEL, r)};
}

double rel_err(double a, double b) { return std::fabs(a - b) / std::fabs(b); }

// ------------------------------------------------------------------------------------------
// 1D head-on impact of two spheres along x, integrated with velocity Verlet as LAMMPS does it
// (half-step kick, drift, force from the new positions and the half-step velocities, kick).
// Sphere i starts right of j and moves towards it (−x); j starts at rest.
struct ImpactResult {
  double D_max = 0.0, F_max = 0.0, t_contact = 0.0;
  double v_rel_in = 0.0, v_rel_out = 0.0;  // relative normal speed before / after
  double max_energy_err = 0.0;             // max |E(t) − E0| / E0 over all steps
  int steps_in_contact = 0;
};

template <bool Damped, bool AllowTensile>
ImpactResult impact_1d(const SphereProps &si, const SphereProps &sj, double v0, double psi_n,
                       double dt_over_tc)
{
  const ContactPair p = make_contact_pair(si, sj, psi_n, 0.0, 0.0);
  // time step from the elastic contact time (independent formula, Johnson 1985 §11.1)
  const double Dm = std::pow(15.0 * p.m_star * v0 * v0 / (16.0 * p.E_star * std::sqrt(p.R_star)), 0.4);
  const double dt = dt_over_tc * 2.9432752 * Dm / v0;

  // start 10.5 steps before touching, so that the first contact step is interpolated properly
  double xi[3] = {si.r + sj.r + 10.5 * v0 * dt, 0.0, 0.0}, xj[3] = {0.0, 0.0, 0.0};
  double vi[3] = {-v0, 0.0, 0.0}, vj[3] = {0.0, 0.0, 0.0};
  double fi = 0.0;  // x force on i (force on j is −fi)
  const double E0 = 0.5 * si.m * v0 * v0;

  ImpactResult r;
  r.v_rel_in = v0;
  double t = 0.0, t_in = -1.0, t_out = -1.0, D_prev = -10.5 * v0 * dt;
  bool was_in = false;
  for (long step = 0; step < 100000000L; ++step) {
    const double vih = vi[0] + 0.5 * dt * fi / si.m;
    const double vjh = vj[0] - 0.5 * dt * fi / sj.m;
    xi[0] += dt * vih;
    xj[0] += dt * vjh;
    t += dt;
    const double vi_h[3] = {vih, 0.0, 0.0}, vj_h[3] = {vjh, 0.0, 0.0};
    ContactGeometry g;
    const bool in = sphere_sphere_geometry(xi, xj, si.r, sj.r, g);
    const double D = (si.r + sj.r) - std::fabs(xi[0] - xj[0]);
    double U = 0.0;
    if (in) {
      const NormalForce nf = hertz_normal<Damped, AllowTensile>(p, g.D, normal_rate(vi_h, vj_h, g.n));
      fi = nf.F * g.n[0];
      r.D_max = std::max(r.D_max, g.D);
      r.F_max = std::max(r.F_max, nf.F);
      ++r.steps_in_contact;
      U = 8.0 / 15.0 * p.E_star * std::sqrt(p.R_star) * std::pow(g.D, 2.5);
    } else {
      fi = 0.0;
    }
    vi[0] = vih + 0.5 * dt * fi / si.m;
    vj[0] = vjh - 0.5 * dt * fi / sj.m;
    const double Etot = 0.5 * si.m * vi[0] * vi[0] + 0.5 * sj.m * vj[0] * vj[0] + U;
    r.max_energy_err = std::max(r.max_energy_err, std::fabs(Etot - E0) / E0);
    // D is linear in t outside the contact, so a linear interpolation of the zero crossing is
    // exact on the outside step and O(dt^{5/2}) on the inside one
    if (in && !was_in) t_in = t - dt * D / (D - D_prev);
    if (!in && was_in) {
      t_out = t - dt * D / (D - D_prev);
      r.t_contact = t_out - t_in;
      r.v_rel_out = vi[0] - vj[0];
      break;
    }
    was_in = in;
    D_prev = D;
  }
  return r;
}

}  // namespace

// ==========================================================================================
// Effective properties
// ==========================================================================================

TEST(HertzMindlinEffective, HandComputedValues)
{
  // Hand computation (tolerance 1e-14 relative: a few roundings of O(1) operations).
  // Steel–steel: 1/E* = 2 (1 − 0.28²)/206e9 = 2·0.9216/206e9  =>  E* = 206e9/1.8432
  EXPECT_NEAR(effective_modulus(E_STEEL, NU_STEEL, E_STEEL, NU_STEEL) / (206e9 / 1.8432), 1.0, 1e-14);
  // Al2O3 / glass of Walayat et al. 2023, section 4.2: 1/E* = (1−0.23²)/380e9 + (1−0.25²)/70e9
  //   = 0.9471/380e9 + 0.9375/70e9 = 2.49236842e-12 + 1.33928571e-11 = 1.58852256e-11
  EXPECT_NEAR(effective_modulus(380e9, 0.23, 70e9, 0.25), 1.0 / 1.5885225563909775e-11, 1e3);
  // G = E/(2(1+nu)): 206e9 / 2.56 = 80.46875e9
  EXPECT_DOUBLE_EQ(shear_modulus_from(206e9, 0.28), 80.46875e9);
  // 1/G* = (2−0.23)/154e9 + (2−0.25)/28e9 = 1.14935065e-11 + 6.25e-11 = 7.39935065e-11
  EXPECT_NEAR(effective_shear_modulus(154e9, 0.23, 28e9, 0.25) * 7.399350649350649e-11, 1.0, 1e-14);
  // R* of 0.01 and 0.005: 0.01·0.005/0.015 = 1/300; m* of 2 and 3 kg: 6/5
  EXPECT_NEAR(effective_radius(0.01, 0.005), 1.0 / 300.0, 1e-17);
  EXPECT_DOUBLE_EQ(effective_mass(2.0, 3.0), 1.2);
  // a flat wall / fixed body (infinite radius / mass) leaves the sphere's own value, exactly
  EXPECT_EQ(effective_radius(0.01, INFINITY), 0.01);
  EXPECT_EQ(effective_mass(INFINITY, 0.7), 0.7);
  // a rigid partner (E = inf) leaves E/(1 − nu²)
  EXPECT_NEAR(effective_modulus(E_STEEL, NU_STEEL, INFINITY, 0.3), E_STEEL / 0.9216, 1e-3);
  // restitution -> damping ratio: e = 0.5, ln e = −0.693147..., psi = 2 sqrt(5/6)·0.693147/
  // sqrt(pi² + 0.480453) = 1.825742·0.693147/3.217150 = 0.393363 (calculator, 6 digits: 2e-6)
  EXPECT_NEAR(damping_ratio_from_restitution(0.5), 0.393363, 2e-6);
  EXPECT_EQ(damping_ratio_from_restitution(1.0), 0.0);
  EXPECT_NEAR(damping_ratio_from_restitution(1e-300), 2.0 * std::sqrt(5.0 / 6.0), 0.02);
}

TEST(HertzMindlinEffective, BitwiseSymmetricWhenSwapped)
{
  // Exact equality: the LAMMPS style derives the pair from either atom and needs the same bits.
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> E(1e9, 500e9), nu(0.0, 0.49), r(1e-4, 1e-1), m(1e-6, 10.0);
  for (int k = 0; k < 10000; ++k) {
    const double Ei = E(rng), Ej = E(rng), ni = nu(rng), nj = nu(rng);
    const double Gi = shear_modulus_from(Ei, ni), Gj = shear_modulus_from(Ej, nj);
    const double ri = r(rng), rj = r(rng), mi = m(rng), mj = m(rng);
    EXPECT_EQ(effective_modulus(Ei, ni, Ej, nj), effective_modulus(Ej, nj, Ei, ni));
    EXPECT_EQ(effective_shear_modulus(Gi, ni, Gj, nj), effective_shear_modulus(Gj, nj, Gi, ni));
    EXPECT_EQ(effective_radius(ri, rj), effective_radius(rj, ri));
    EXPECT_EQ(effective_mass(mi, mj), effective_mass(mj, mi));
  }
}

// ==========================================================================================
// Elastic normal impact vs Hertz theory
// ==========================================================================================

TEST(HertzNormal, ForceAndStiffnessFormula)
{
  // F = 4/3 E* sqrt(R*) D^{3/2}, K_n = dF/dD = 2 E* sqrt(R* D); rel. tol 1e-14 (roundings only).
  const ContactPair p(1.1e11, 2.3e10, 5e-3, 0.02, 0.3, 0.2, 0.5);
  const double D = 3.7e-6;
  const NormalForce f = hertz_normal<false>(p, D, -0.7);
  EXPECT_NEAR(f.F_el / (4.0 / 3.0 * 1.1e11 * std::sqrt(5e-3) * std::pow(D, 1.5)), 1.0, 1e-14);
  EXPECT_NEAR(f.K_n / (2.0 * 1.1e11 * std::sqrt(5e-3 * D)), 1.0, 1e-14);
  EXPECT_EQ(f.F, f.F_el);  // undamped: the velocity is ignored
  // damped: F = F_el − psi sqrt(m* K_n) v_n; approaching (v_n < 0) adds repulsion
  const NormalForce fd = hertz_normal<true>(p, D, -0.7);
  EXPECT_NEAR(fd.F, f.F_el + 0.3 * std::sqrt(0.02 * f.K_n) * 0.7, 1e-12 * fd.F);
  // separating fast: the clamped force is 0 (clamping is the default), the unclamped one tensile
  EXPECT_EQ(hertz_normal<true>(p, D, 100.0).F, 0.0);
  EXPECT_EQ((hertz_normal<true, false>(p, D, 100.0).F), 0.0);
  EXPECT_LT((hertz_normal<true, true>(p, D, 100.0).F), 0.0);
}

// The stored energies are the work of their forces: int_0^D F_el dD' (trapezoid on 20000 cells,
// error ~1e-9 relative) for the normal spring, and for the tangential one the work of
// F_t = K_t D_t along a straight path at fixed overlap, 1/2 K_t |D_t|^2 by the same quadrature.
// The stiffness is the slope of F_el (central difference, error ~(h/D)^2 = 1e-8).
TEST(HertzNormal, EnergiesAreTheWorkOfTheForcesAndTheStiffnessTheirSlope)
{
  const ContactPair p(1.1e11, 2.3e10, 5e-3, 0.02, 0.3, 0.2, 0.5);
  const double D = 3.7e-6;
  const int n = 20000;
  double work = 0.0;
  for (int k = 0; k < n; k++) {
    const double a = D * k / n, b = D * (k + 1) / n;
    work += 0.5 * (hertz_normal<false>(p, a, 0.0).F_el + hertz_normal<false>(p, b, 0.0).F_el) * (b - a);
  }
  EXPECT_NEAR(hertz_elastic_energy(p, D) / work, 1.0, 1e-8);
  const double h = 1e-4 * D;
  const double slope = (hertz_normal<false>(p, D + h, 0.0).F_el - hertz_normal<false>(p, D - h, 0.0).F_el) / (2 * h);
  EXPECT_NEAR(hertz_normal_stiffness(p, D) / slope, 1.0, 1e-7);
  const double D_t[3] = {1e-7, -2e-7, 0.5e-7};
  const double K_t = 8.0 * 2.3e10 * std::sqrt(5e-3 * D);    // Mindlin: 8 G* sqrt(R* D)
  double spring_work = 0.0;
  for (int k = 0; k < n; k++) {
    const double t = (k + 0.5) / n;    // midpoint: exact for the linear force
    for (int c = 0; c < 3; c++) spring_work += K_t * t * D_t[c] * D_t[c] / n;
  }
  EXPECT_NEAR(mindlin_spring_energy(p, D, D_t) / spring_work, 1.0, 1e-12);
}

TEST(HertzNormal, ElasticImpactMatchesHertzTheory)
{
  // Equal steel spheres R = 0.01 m at 1 m/s (doc/theory.md 3.12), plus an unequal pair (steel R = 1 cm
  // onto Al2O3-like R = 5 mm) so that R*, m*, E* are not all "half of one sphere".
  struct Case {
    SphereProps i, j;
    double v;
  };
  SphereProps al{380e9, 0.23, 154e9, 0.005, sphere_mass(4000.0, 0.005)};
  const Case cases[] = {{steel_sphere(0.01), steel_sphere(0.01), 1.0},
                        {steel_sphere(0.01), al, 3.9}};
  for (const Case &c : cases) {
    const double Es = 1.0 / ((1 - c.i.nu * c.i.nu) / c.i.E + (1 - c.j.nu * c.j.nu) / c.j.E);
    const double Rs = 1.0 / (1.0 / c.i.r + 1.0 / c.j.r);
    const double ms = 1.0 / (1.0 / c.i.m + 1.0 / c.j.m);
    const double D_max = std::pow(15.0 * ms * c.v * c.v / (16.0 * Es * std::sqrt(Rs)), 0.4);
    const double F_max = 4.0 / 3.0 * Es * std::sqrt(Rs) * std::pow(D_max, 1.5);
    const double t_c = 2.9433 * D_max / c.v;

    const ImpactResult r = impact_1d<false, false>(c.i, c.j, c.v, 0.0, 1.0 / 2000.0);
    std::printf("  elastic impact v=%g: D_max %.4e (err %.1e)  F_max %.4e (err %.1e)  t_c %.4e "
                "(err %.1e)  steps %d  energy err %.1e\n",
                c.v, r.D_max, rel_err(r.D_max, D_max), r.F_max, rel_err(r.F_max, F_max),
                r.t_contact, rel_err(r.t_contact, t_c), r.steps_in_contact, r.max_energy_err);
    // 0.5 % (the brief's bound).  At dt = t_c/2000 the Verlet errors are O((dt/t_c)²) ~ 1e-6 for
    // the peak values and the contact time; the bound is loose enough for the 5-digit constant
    // 2.9433 and tight enough to catch any wrong prefactor (2 E* instead of 4/3 E* in the force
    // changes D_max by 15 %; E/(2(1−nu)²) instead of E/(2(1−nu²)) changes it by 11 %).
    EXPECT_LT(rel_err(r.D_max, D_max), 5e-3);
    EXPECT_LT(rel_err(r.F_max, F_max), 5e-3);
    EXPECT_LT(rel_err(r.t_contact, t_c), 5e-3);
    // Elastic: the rebound speed equals the impact speed.  Velocity Verlet is symplectic: the
    // energy error stays bounded at O((omega dt)²) with omega ~ pi/t_c, i.e. ~(pi/2000)² = 2.5e-6;
    // 1e-5 gives a factor of 4 of headroom.
    EXPECT_LT(r.max_energy_err, 1e-5);
    EXPECT_LT(rel_err(r.v_rel_out, c.v), 1e-5);
    // t_c in the other closed form (doc/theory.md 3.12): 2.868 (m*²/(R* E*² v))^{1/5}; 2.868 is given
    // to 4 digits, so 2e-4 relative.
    EXPECT_LT(rel_err(t_c, 2.868 * std::pow(ms * ms / (Rs * Es * Es * c.v), 0.2)), 2e-4);
    // the header's helpers agree with the independent formulas (2.9433 vs 2.9432752: 1e-5)
    EXPECT_LT(rel_err(hertz_max_overlap(ms, Es, Rs, c.v), D_max), 1e-13);
    EXPECT_LT(rel_err(hertz_max_force(Es, Rs, D_max), F_max), 1e-13);
    EXPECT_LT(rel_err(hertz_contact_time(ms, Es, Rs, c.v), t_c), 1e-5);
    EXPECT_LT(rel_err(hertz_max_overlap_per_speed(ms, Es, Rs, c.v), D_max / c.v), 1e-13);
  }
}

// D_max / v for a speed whose square underflows (1e-170): the quotient form gives 0, the true value
// (15 m*/(16 E* sqrt R*))^(2/5) v^(-1/5) is large; the helper must give the latter to round-off.
TEST(HertzImpact, MaxOverlapPerSpeedDoesNotUnderflow)
{
  const double ms = 1e-6, Es = 1e10, Rs = 5e-4, v = 1e-170;
  const double expected = std::pow(15.0 * ms / (16.0 * Es * std::sqrt(Rs)), 0.4) * std::pow(10.0, 34.0);
  EXPECT_EQ(hertz_max_overlap(ms, Es, Rs, v) / v, 0.0);    // the underflow this guards against
  EXPECT_LT(std::fabs(hertz_max_overlap_per_speed(ms, Es, Rs, v) / expected - 1.0), 1e-12);
}

// ==========================================================================================
// Damped impact: coefficient of restitution
// ==========================================================================================

TEST(HertzNormal, RestitutionExactWhenContactEndsAtZeroOverlap)
{
  // With AllowTensile the contact ends at D = 0, which is what the formula assumes (doc/theory.md
  // 3.4).  1 % (the brief's bound).  Observed: < 5e-4, the O(dt) error of using the half-step
  // velocity in the dashpot (an independent RK4 integration reproduces e to 1e-8).
  for (double e : {0.3, 0.5, 0.7, 0.9}) {
    for (double v : {1.0, 10.0}) {
      const ImpactResult r = impact_1d<true, true>(steel_sphere(0.01), steel_sphere(0.01), v,
                                                   damping_ratio_from_restitution(e), 1.0 / 2000.0);
      const double e_meas = r.v_rel_out / r.v_rel_in;
      std::printf("  tensile allowed: e_req %.2f v %4.1f  e_meas %.5f\n", e, v, e_meas);
      EXPECT_LT(rel_err(e_meas, e), 1e-2) << "e=" << e << " v=" << v;
    }
  }
}

TEST(HertzNormal, RestitutionWithClampedForceIsHigher)
{
  // With the default clamp F >= 0 the dashpot cannot pull at the end of the contact, so the
  // spheres leave with the speed they have when F_el − C_n v_n first reaches 0, before D = 0:
  // the measured e is higher than requested, most for low e.  The expected values come from an
  // independent RK4 integration (step 1e-4 of the nondimensional contact time, event at F = 0) of
  // the nondimensional equation D'' = −(D^{3/2} + psi sqrt(1.5 sqrt D) D'), which has no velocity
  // scale (hence the same e at 1 and 10 m/s).  Tolerance 1e-3 absolute: the O(dt) half-step
  // velocity error at t_c/2000 (~5e-4) plus the reference's 5 digits.
  const double e_req[] = {0.3, 0.5, 0.7, 0.9};
  const double e_clamped[] = {0.39714, 0.55028, 0.71820, 0.90203};
  for (int k = 0; k < 4; ++k) {
    for (double v : {1.0, 10.0}) {
      const ImpactResult r = impact_1d<true, false>(steel_sphere(0.01), steel_sphere(0.01), v,
                                                    damping_ratio_from_restitution(e_req[k]),
                                                    1.0 / 2000.0);
      const double e_meas = r.v_rel_out / r.v_rel_in;
      std::printf("  clamped:         e_req %.2f v %4.1f  e_meas %.5f\n", e_req[k], v, e_meas);
      EXPECT_GT(e_meas, e_req[k]);
      EXPECT_NEAR(e_meas, e_clamped[k], 1e-3) << "e=" << e_req[k] << " v=" << v;
    }
  }
}

// ==========================================================================================
// Tangential Mindlin spring + Coulomb
// ==========================================================================================

namespace {
const ContactPair TPAIR(1.1e11, 4.2e10, 5e-3, 0.016, 0.0, 0.0, 0.4);
const ContactPair TPAIR_DAMPED(1.1e11, 4.2e10, 5e-3, 0.016, 0.3, 0.25, 0.4);
}  // namespace

TEST(MindlinTangential, StickIsLinearSpring)
{
  // Below the Coulomb limit F_t = −K_t D_t (undamped) and −K_t D_t − C_t v_t (damped), with
  // K_t = 8 G* sqrt(R* D), C_t = psi_t sqrt(m* K_t).  Rel. tol 1e-14: K_t is formed from the
  // same factors in another order, so they may differ by a few roundings.
  const double n[3] = {0.0, 0.0, 1.0}, vt[3] = {0.03, -0.02, 0.0}, dt = 1e-6, D = 2e-6;
  const double Fn = 4.0 / 3.0 * TPAIR.E_star * std::sqrt(TPAIR.R_star) * std::pow(D, 1.5);
  const double K_t = 8.0 * TPAIR.G_star * std::sqrt(TPAIR.R_star * D);
  {
    double h[3] = {1e-8, 2e-8, 0.0}, F[3];
    const bool slid = mindlin_tangential<false>(TPAIR, D, Fn, n, vt, dt, h, F);
    EXPECT_FALSE(slid);
    EXPECT_EQ(h[0], 1e-8 + 0.03 * dt);  // history accumulated as D_t += v_t dt
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(F[k], -K_t * h[k], 1e-14 * K_t * norm3(h));
    EXPECT_LT(norm3(F), TPAIR.lambda * Fn);
  }
  {
    double h[3] = {1e-8, 2e-8, 0.0}, F[3];
    const bool slid = mindlin_tangential<true>(TPAIR_DAMPED, D, Fn, n, vt, dt, h, F);
    EXPECT_FALSE(slid);
    const double C_t = 0.25 * std::sqrt(TPAIR_DAMPED.m_star * K_t);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(F[k], -K_t * h[k] - C_t * vt[k], 1e-14 * (K_t * norm3(h) + C_t * norm3(vt)));
  }
}

TEST(MindlinTangential, SlipIsCappedAtCoulombAndHistoryIsReset)
{
  // A displacement far beyond the stick range: |F_t| = lambda |F_n| (rel. 1e-14, roundings) and
  // the stored spring alone carries the capped force (D_t = −F_t/K_t), damped or not.
  const double n[3] = {0.0, 0.0, 1.0}, vt[3] = {2.0, 1.0, 0.0}, dt = 1e-5, D = 2e-6;
  const double Fn = 4.0 / 3.0 * TPAIR.E_star * std::sqrt(TPAIR.R_star) * std::pow(D, 1.5);
  const double K_t = 8.0 * TPAIR.G_star * std::sqrt(TPAIR.R_star * D);
  for (int damped = 0; damped < 2; ++damped) {
    const ContactPair &p = damped ? TPAIR_DAMPED : TPAIR;
    double h[3] = {0.0, 0.0, 0.0}, F[3];
    const bool slid = damped ? mindlin_tangential<true>(p, D, Fn, n, vt, dt, h, F)
                             : mindlin_tangential<false>(p, D, Fn, n, vt, dt, h, F);
    EXPECT_TRUE(slid);
    EXPECT_NEAR(norm3(F), p.lambda * Fn, 1e-14 * p.lambda * Fn);
    // opposes the sliding direction
    EXPECT_NEAR(dot3(F, vt) / (norm3(F) * norm3(vt)), -1.0, 1e-14);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(-K_t * h[k], F[k], 1e-13 * norm3(F));
  }
}

TEST(MindlinTangential, RampSticksThenSlidesAtCoulombLimit)
{
  // Constant tangential velocity: |F_t| = K_t u grows linearly until u* = lambda F_n / K_t, then
  // stays at lambda F_n.  Checked each step; tolerance one step of growth (K_t v dt) at the
  // transition, 1e-12 relative elsewhere.
  const double n[3] = {0.0, 0.0, 1.0}, vt[3] = {0.0, 0.01, 0.0}, dt = 1e-7, D = 1e-6;
  const double Fn = 4.0 / 3.0 * TPAIR.E_star * std::sqrt(TPAIR.R_star) * std::pow(D, 1.5);
  const double K_t = 8.0 * TPAIR.G_star * std::sqrt(TPAIR.R_star * D);
  const int n_stick = static_cast<int>(TPAIR.lambda * Fn / (K_t * 0.01 * dt));
  ASSERT_GT(n_stick, 20);
  double h[3] = {0.0, 0.0, 0.0}, F[3];
  for (int s = 1; s <= 2 * n_stick; ++s) {
    const bool slid = mindlin_tangential<false>(TPAIR, D, Fn, n, vt, dt, h, F);
    const double expect = std::min(K_t * 0.01 * dt * s, TPAIR.lambda * Fn);
    EXPECT_NEAR(-F[1], expect, 1e-12 * expect + (std::abs(s - n_stick) <= 1 ? K_t * 0.01 * dt : 0.0));
    if (s < n_stick) {
      EXPECT_FALSE(slid) << s;
    }
    if (s > n_stick + 1) {
      EXPECT_TRUE(slid) << s;
    }
  }
}

TEST(MindlinTangential, HistoryRotatedIntoNewTangentPlaneKeepsMagnitude)
{
  // The pair rotates rigidly by angle a about an axis: the old history (tangent to n0) is brought
  // into the plane normal to n1 with the same length.  Tolerances: 1e-15·|h| for the normal
  // component and 1e-15 relative for the length (a few roundings of unit-size numbers).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    double n0[3] = {u(rng), u(rng), u(rng)};
    const double l0 = norm3(n0);
    for (double &c : n0) c /= l0;
    double h[3] = {u(rng), u(rng), u(rng)};
    tangential_part(h, n0, h);
    for (double &c : h) c *= 1e-7;  // a typical displacement scale
    const double hmag = norm3(h);
    double n1[3] = {n0[0] + 0.3 * u(rng), n0[1] + 0.3 * u(rng), n0[2] + 0.3 * u(rng)};
    const double l1 = norm3(n1);
    for (double &c : n1) c /= l1;
    // through the full tangential step with v_t = 0 (so only the rotation acts)
    const double zero[3] = {0.0, 0.0, 0.0};
    double F[3];
    mindlin_tangential<false, false>(TPAIR, 1e-6, 1.0, n1, zero, 1e-6, h, F);
    EXPECT_NEAR(norm3(h), hmag, 1e-15 * hmag);
    EXPECT_NEAR(dot3(h, n1), 0.0, 1e-15 * hmag);
  }
  // A rotation by 90° makes an old history parallel to n: nothing tangential is left; dropped.
  double h[3] = {1e-7, 0.0, 0.0};
  const double nx[3] = {1.0, 0.0, 0.0};
  rotate_history_into_plane(h, nx);
  EXPECT_EQ(norm3(h), 0.0);
}

// ==========================================================================================
// Mirror property: evaluating the pair from j's side gives exactly −F
// ==========================================================================================

namespace {
// Both sides are evaluated through ONE out-of-line copy of the code, as in the pair style's loop.
// Two separately inlined copies in one function can be contracted into FMAs differently (the
// compiler sees that hj = −hi and shares products between them), which is a property of this
// test's layout, not of the law; measured with -O3 -march=native.
template <bool ND, bool TD, bool FR, bool TEN>
__attribute__((noinline)) PairResult eval_pair(const ContactPair &p, const ContactGeometry &g,
                                               const double *v_i, const double *v_j,
                                               const double *w_i, const double *w_j, double dt,
                                               double *h)
{
  return hertz_mindlin_pair<ND, TD, FR, TEN>(p, g, v_i, v_j, w_i, w_j, dt, h);
}

__attribute__((noinline)) bool eval_epsd(const ContactPair &p, double mu_r, double K_n, double Fn,
                                         const double *n, const double *w_i, const double *w_j,
                                         double dt, double *th, double *M)
{
  return rolling_resistance_epsd(p, mu_r, K_n, Fn, n, w_i, w_j, dt, th, M);
}

__attribute__((noinline)) void eval_rconst(const ContactPair &p, double mu_r, double Fn,
                                           const double *n, const double *w_i, const double *w_j,
                                           double w_eps, double *M)
{
  rolling_resistance_constant(p, mu_r, Fn, n, w_i, w_j, w_eps, M);
}

__attribute__((noinline)) ContactPair eval_make_pair(const SphereProps &i, const SphereProps &j,
                                                     double psi_n, double psi_t, double lambda)
{
  return make_contact_pair(i, j, psi_n, psi_t, lambda);
}

__attribute__((noinline)) bool eval_geometry(const double *x_i, const double *x_j, double r_i,
                                             double r_j, ContactGeometry &g)
{
  return sphere_sphere_geometry(x_i, x_j, r_i, r_j, g);
}

template <bool ND, bool TD, bool FR, bool TEN>
void check_mirror(std::mt19937_64 &rng, int &n_slid, int &n_tensile)
{
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  SphereProps a{u01(rng) * 400e9 + 1e9, 0.45 * u01(rng), 0.0, 1e-3 + 1e-2 * u01(rng), 0.0};
  SphereProps b{u01(rng) * 400e9 + 1e9, 0.45 * u01(rng), 0.0, 1e-3 + 1e-2 * u01(rng), 0.0};
  a.G = shear_modulus_from(a.E, a.nu);
  b.G = shear_modulus_from(b.E, b.nu);
  a.m = sphere_mass(1000.0 + 7000.0 * u01(rng), a.r);
  b.m = sphere_mass(1000.0 + 7000.0 * u01(rng), b.r);
  const double psi_n = u01(rng), psi_t = u01(rng), lambda = u01(rng);
  const ContactPair pij = eval_make_pair(a, b, psi_n, psi_t, lambda);
  const ContactPair pji = eval_make_pair(b, a, psi_n, psi_t, lambda);

  // positions with an overlap of up to 1 % of the smaller radius, in a random direction
  double dir[3] = {u(rng), u(rng), u(rng)};
  const double l = norm3(dir);
  const double dist = a.r + b.r - 0.01 * std::min(a.r, b.r) * u01(rng);
  const double xj[3] = {u(rng), u(rng), u(rng)};
  const double xi[3] = {xj[0] + dist * dir[0] / l, xj[1] + dist * dir[1] / l, xj[2] + dist * dir[2] / l};
  const double vi[3] = {u(rng), u(rng), u(rng)}, vj[3] = {u(rng), u(rng), u(rng)};
  const double wi[3] = {300 * u(rng), 300 * u(rng), 300 * u(rng)};
  const double wj[3] = {300 * u(rng), 300 * u(rng), 300 * u(rng)};
  const double hs = 1e-6 * std::pow(10.0, 2.0 * u(rng));  // history from deep stick to slip
  double hi[3] = {hs * u(rng), hs * u(rng), hs * u(rng)};
  double hj[3] = {-hi[0], -hi[1], -hi[2]};
  const double dt = 1e-7 * (0.5 + u01(rng));

  ContactGeometry gij, gji;
  ASSERT_TRUE(eval_geometry(xi, xj, a.r, b.r, gij));
  ASSERT_TRUE(eval_geometry(xj, xi, b.r, a.r, gji));
  const PairResult ri = eval_pair<ND, TD, FR, TEN>(pij, gij, vi, vj, wi, wj, dt, hi);
  const PairResult rj = eval_pair<ND, TD, FR, TEN>(pji, gji, vj, vi, wj, wi, dt, hj);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(rj.F_i[k], -ri.F_i[k]);  // exact: momentum conservation with two evaluations
    EXPECT_EQ(rj.T_i[k], ri.T_j[k]);   // both sides agree on each sphere's torque
    EXPECT_EQ(rj.T_j[k], ri.T_i[k]);
    EXPECT_EQ(hj[k], -hi[k]);          // the two stored histories stay exact negatives
  }
  EXPECT_EQ(rj.F_n, ri.F_n);
  EXPECT_EQ(rj.slid, ri.slid);
  n_slid += ri.slid;
  n_tensile += (ri.F_n < 0.0);

  // rolling resistance, both models
  const NormalForce nf = hertz_normal<ND, TEN>(pij, gij.D, normal_rate(vi, vj, gij.n));
  double thi[3] = {hs * u(rng), hs * u(rng), hs * u(rng)}, thj[3] = {-thi[0], -thi[1], -thi[2]};
  double Mi[3], Mj[3];
  const bool ci = eval_epsd(pij, 0.1, nf.K_n, std::fabs(nf.F), gij.n, wi, wj, dt, thi, Mi);
  const bool cj = eval_epsd(pji, 0.1, nf.K_n, std::fabs(nf.F), gji.n, wj, wi, dt, thj, Mj);
  EXPECT_EQ(ci, cj);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(Mj[k], -Mi[k]);
    EXPECT_EQ(thj[k], -thi[k]);
  }
  eval_rconst(pij, 0.1, std::fabs(nf.F), gij.n, wi, wj, 1.0, Mi);
  eval_rconst(pji, 0.1, std::fabs(nf.F), gji.n, wj, wi, 1.0, Mj);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(Mj[k], -Mi[k]);
}
}  // namespace

TEST(HertzMindlinPair, MirrorGivesExactlyNegatedForces)
{
  // EXPECT_EQ on doubles: the property must hold bit for bit (no tolerance).
  std::mt19937_64 rng(2024);
  int n_slid = 0, n_tensile = 0;
  for (int k = 0; k < 2000; ++k) {
    check_mirror<true, true, true, false>(rng, n_slid, n_tensile);
    check_mirror<true, true, true, true>(rng, n_slid, n_tensile);
    check_mirror<false, false, true, false>(rng, n_slid, n_tensile);
    check_mirror<true, false, false, false>(rng, n_slid, n_tensile);
  }
  // the random states must exercise both stick and slip, and tensile contacts
  EXPECT_GT(n_slid, 500);
  EXPECT_LT(n_slid, 7500);
  EXPECT_GT(n_tensile, 50);
}

TEST(HertzMindlinPair, ContactVelocityAndTorqueSigns)
{
  // Sphere i (radius 1, on top, n = +z) spinning with w = (0, 1, 0) over a resting j: the contact
  // point of i at −a_i z moves with w × (−a_i z) = −a_i x  (exact small integers).
  const double n[3] = {0.0, 0.0, 1.0}, zero[3] = {0.0, 0.0, 0.0}, w[3] = {0.0, 1.0, 0.0};
  double vr[3];
  contact_velocity(zero, zero, w, zero, n, 1.0, 2.0, vr);
  EXPECT_EQ(vr[0], -1.0);
  EXPECT_EQ(vr[1], 0.0);
  EXPECT_EQ(vr[2], 0.0);
  // friction on i along +x at the bottom of i spins it about −y: T_i = (−a_i n) × F = −a_i y
  const double F[3] = {1.0, 0.0, 0.0};
  double Ti[3], Tj[3];
  contact_torques(n, F, 1.0, 2.0, Ti, Tj);
  EXPECT_EQ(Ti[1], -1.0);
  EXPECT_EQ(Tj[1], -2.0);  // −F on j at +a_j n: (a_j z) × (−x) = −a_j y
}

// ==========================================================================================
// Sphere sliding on a flat: reaches rolling without slipping at v = 5/7 v0
// ==========================================================================================

TEST(HertzMindlinPair, SlidingSphereOnFlatRollsAtFiveSevenths)
{
  // Steel sphere R = 1 cm under gravity on a steel half-space (R_j = m_j = inf, n = +z), launched
  // at v0 = 1 m/s without spin.  Kinetic friction decelerates it (−lambda g) and spins it up
  // (torque lambda m g R, I = 2/5 m R²) until v = w R at v = 5/7 v0, t* = 2 v0/(7 lambda g).
  // Normal and tangential damping (e = 0.5) remove the small-amplitude vibrations.
  const double R = 0.01, g = 9.81, v0 = 1.0, lambda = 0.3;
  SphereProps s = steel_sphere(R);
  SphereProps wall{E_STEEL, NU_STEEL, shear_modulus_from(E_STEEL, NU_STEEL), INFINITY, INFINITY};
  const double psi = damping_ratio_from_restitution(0.5);
  const ContactPair p = make_contact_pair(s, wall, psi, psi, lambda);
  ASSERT_EQ(p.R_star, R);
  ASSERT_EQ(p.m_star, s.m);
  const double I = 0.4 * s.m * R * R;
  // start at the static overlap
  const double D0 = std::pow(s.m * g / (4.0 / 3.0 * p.E_star * std::sqrt(R)), 2.0 / 3.0);
  double x[3] = {0.0, 0.0, R - D0}, v[3] = {v0, 0.0, 0.0}, w[3] = {0.0, 0.0, 0.0};
  double f[3] = {0.0, 0.0, 0.0}, T[3] = {0.0, 0.0, 0.0}, h[3] = {0.0, 0.0, 0.0};
  const double zero[3] = {0.0, 0.0, 0.0};
  const double t_star = 2.0 * v0 / (7.0 * lambda * g);
  const double dt = 1e-6;  // normal/tangential vibration periods ~ 3e-4 s: ~300 steps each
  const long nsteps = static_cast<long>(2.0 * t_star / dt);
  bool slid_early = false, slid_late = false;
  auto forces = [&](double dtt) {
    ContactGeometry geo;
    geo.n[2] = 1.0;
    geo.D = R - x[2];
    geo.a_i = R - 0.5 * geo.D;
    geo.a_j = 0.0;
    for (int k = 0; k < 3; ++k) f[k] = T[k] = 0.0;
    bool slid = false;
    if (geo.D > 0.0) {
      const PairResult r = hertz_mindlin_pair<true, true, true>(p, geo, v, zero, w, zero, dtt, h);
      for (int k = 0; k < 3; ++k) {
        f[k] = r.F_i[k];
        T[k] = r.T_i[k];
      }
      slid = r.slid;
    } else {
      h[0] = h[1] = h[2] = 0.0;
    }
    f[2] -= s.m * g;
    return slid;
  };
  forces(dt);
  h[0] = h[1] = h[2] = 0.0;
  for (long step = 1; step <= nsteps; ++step) {
    for (int k = 0; k < 3; ++k) {
      v[k] += 0.5 * dt * f[k] / s.m;
      w[k] += 0.5 * dt * T[k] / I;
      x[k] += dt * v[k];
    }
    const bool slid = forces(dt);
    for (int k = 0; k < 3; ++k) {
      v[k] += 0.5 * dt * f[k] / s.m;
      w[k] += 0.5 * dt * T[k] / I;
    }
    const double t = step * dt;
    if (t < 0.5 * t_star) slid_early = slid_early || slid;
    if (t > 1.2 * t_star) slid_late = slid_late || slid;
    if (std::fabs(t - 0.5 * t_star) < 0.5 * dt) {
      // mid-slide: v = v0 − lambda g t (1 %: the normal force fluctuates by < 1e-3 of m g)
      EXPECT_NEAR(v[0], v0 - lambda * g * t, 1e-2 * v0);
      EXPECT_NEAR(w[1] * R, 2.5 * lambda * g * t, 1e-2 * v0);
    }
  }
  std::printf("  rolling: v = %.6f (5/7 v0 = %.6f), w R = %.6f\n", v[0], 5.0 / 7.0 * v0, w[1] * R);
  EXPECT_TRUE(slid_early);
  EXPECT_FALSE(slid_late);
  // 1 % (the brief's bound): the lever arm R − D/2 differs from R by 4e-6 relative and the
  // residual stick vibration has a velocity amplitude < 1e-3 v0.
  EXPECT_LT(rel_err(v[0], 5.0 / 7.0 * v0), 1e-2);
  EXPECT_LT(rel_err(w[1] * R, 5.0 / 7.0 * v0), 1e-2);
}

// ==========================================================================================
// Oblique impact in gross sliding: the rigid-body impulse ratio J_t = lambda J_n
// ==========================================================================================

namespace {
// A steel sphere (R = 1 cm, no spin, no gravity) hits a steel half-space (n = +z) at normal speed
// vn and tangential speed vt. Returns the impulse ratio J_t / J_n, measured from the change of
// the centre velocity, and the restitution. psi: the normal and tangential damping ratio.
template <bool AllowTensile>
std::pair<double, double> oblique_on_flat(double vn, double vt, double psi, double lambda, double dt_over_tc)
{
  const double R = 0.01;
  const SphereProps s = steel_sphere(R);
  const SphereProps wall{E_STEEL, NU_STEEL, shear_modulus_from(E_STEEL, NU_STEEL), INFINITY, INFINITY};
  const ContactPair p = make_contact_pair(s, wall, psi, psi, lambda);
  const double I = 0.4 * s.m * R * R;
  const double dt = dt_over_tc * hertz_contact_time(p.m_star, p.E_star, p.R_star, vn);
  double x[3] = {0.0, 0.0, R + 2.5 * vn * dt}, v[3] = {vt, 0.0, -vn}, w[3] = {0.0, 0.0, 0.0};
  double f[3] = {0.0, 0.0, 0.0}, T[3] = {0.0, 0.0, 0.0}, h[3] = {0.0, 0.0, 0.0};
  const double zero[3] = {0.0, 0.0, 0.0};
  bool touched = false;
  for (long step = 0; step < 1000000L; ++step) {
    for (int k = 0; k < 3; ++k) {
      v[k] += 0.5 * dt * f[k] / s.m;
      w[k] += 0.5 * dt * T[k] / I;
      x[k] += dt * v[k];
    }
    ContactGeometry geo;
    geo.n[2] = 1.0;
    geo.D = R - x[2];
    geo.a_i = R - 0.5 * geo.D;
    for (int k = 0; k < 3; ++k) f[k] = T[k] = 0.0;
    if (geo.D > 0.0) {
      touched = true;
      const PairResult r = hertz_mindlin_pair<true, true, true, AllowTensile>(p, geo, v, zero, w, zero, dt, h);
      for (int k = 0; k < 3; ++k) f[k] = r.F_i[k], T[k] = r.T_i[k];
    }
    for (int k = 0; k < 3; ++k) {
      v[k] += 0.5 * dt * f[k] / s.m;
      w[k] += 0.5 * dt * T[k] / I;
    }
    if (touched && geo.D <= 0.0) break;
  }
  return {(vt - v[0]) / (v[2] + vn), v[2] / vn};
}
}  // namespace

TEST(HertzMindlinPair, GrossSlidingGivesTheRigidBodyImpulseRatio)
{
  // A sphere that slides throughout the contact receives J_t = lambda J_n (rigid-body impact with
  // Coulomb friction, e.g. Stronge, "Impact Mechanics", 2000, ch. 4). It slides throughout when
  // the contact point's slip, which friction and the spin it gives reduce by J_t/m + R² J_t/I =
  // 3.5 J_t/m, never reaches zero: vt > 3.5 lambda (1 + e) vn. Checked from 1.5 to 20 times that
  // angle, for e = 0.1–0.95, with the tensile end of the default contact and with the clamp, each
  // with its own damping ratio for e. Tolerance 1% (the bound); at t_c/1000 the Verlet
  // step makes the dashpot impulse's closed-path integral vanish to O(dt), observed < 1e-3. The
  // rule it replaces (lambda |F|) is 6.7% high at e = 0.5 with the tensile end, and 28% at e = 0.1.
  const double lambda = 0.3, vn = 1.0;
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.95}) {
    const double threshold = 3.5 * lambda * (1.0 + e) * vn;
    for (double times : {1.5, 4.0, 20.0}) {
      const auto [ratio_t, e_t] =
          oblique_on_flat<true>(vn, times * threshold, damping_ratio_from_restitution(e), lambda, 1e-3);
      const auto [ratio_c, e_c] =
          oblique_on_flat<false>(vn, times * threshold, damping_ratio_from_clamped_restitution(e), lambda, 1e-3);
      std::printf("  e %.2f vt/vn %6.2f: J_t/(lambda J_n) tensile end %.5f (e %.4f), clamped %.5f (e %.4f)\n", e,
                  times * threshold / vn, ratio_t / lambda, e_t, ratio_c / lambda, e_c);
      EXPECT_NEAR(ratio_t / lambda, 1.0, 1e-2) << "tensile end, e " << e << ", vt/vn " << times * threshold;
      EXPECT_NEAR(ratio_c / lambda, 1.0, 1e-2) << "clamped, e " << e << ", vt/vn " << times * threshold;
    }
  }
}

TEST(HertzNormal, ClampedContactRestitutesTheRequestedE)
{
  // damping_ratio_from_clamped_restitution solves the clamped equation by its own RK4; here the
  // velocity-Verlet impact of two spheres (a different integrator, dimensional, at 1 and 10 m/s)
  // with that psi and the clamp must leave at e within 1e-3 (the bound) over e = 0.1–0.95.
  // The Verlet half-step velocity in the dashpot is an O(dt) error, about 2e-4 at t_c/4000.
  for (double e : {0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 0.95}) {
    const double psi = damping_ratio_from_clamped_restitution(e);
    EXPECT_GT(psi, damping_ratio_from_restitution(e)) << "the clamp needs more damping for the same e";
    for (double v : {1.0, 10.0}) {
      const ImpactResult r = impact_1d<true, false>(steel_sphere(0.01), steel_sphere(0.01), v, psi, 1.0 / 4000.0);
      const double e_meas = r.v_rel_out / r.v_rel_in;
      std::printf("  clamped with its own psi %.5f: e_req %.2f v %4.1f  e_meas %.5f\n", psi, e, v, e_meas);
      EXPECT_NEAR(e_meas, e, 1e-3) << "e=" << e << " v=" << v;
    }
  }
  EXPECT_EQ(damping_ratio_from_clamped_restitution(1.0), 0.0);
}

// ==========================================================================================
// Rolling resistance (elastic–plastic spring)
// ==========================================================================================

TEST(RollingResistance, SpringThenCap)
{
  // Small relative rotation: M = −k_r theta, k_r = 2.25 K_n mu_r² R*² (rel. 1e-14, roundings);
  // large: |M| = mu_r R* |F_n| (rel. 1e-14).
  const ContactPair p(1.1e11, 4.2e10, 5e-3, 0.016, 0.0, 0.0, 0.4);
  const double n[3] = {0.0, 0.0, 1.0}, wj[3] = {0.0, 0.0, 0.0}, mu_r = 0.05;
  const double K_n = 1e7, Fn = 10.0, k_r = 2.25 * K_n * mu_r * mu_r * 25e-6;
  {
    const double wi[3] = {1e-3, 0.0, 5.0};  // the twist component (along n) is not rolling
    double th[3] = {0.0, 0.0, 0.0}, M[3];
    EXPECT_FALSE(rolling_resistance_epsd(p, mu_r, K_n, Fn, n, wi, wj, 1e-6, th, M));
    EXPECT_NEAR(M[0], -k_r * 1e-9, 1e-14 * k_r * 1e-9);
    EXPECT_EQ(M[2], 0.0);
  }
  {
    const double wi[3] = {0.0, 1e3, 0.0};
    double th[3] = {0.0, 0.0, 0.0}, M[3];
    EXPECT_TRUE(rolling_resistance_epsd(p, mu_r, K_n, Fn, n, wi, wj, 1e-3, th, M));
    EXPECT_NEAR(M[1], -mu_r * 5e-3 * Fn, 1e-14 * mu_r * 5e-3 * Fn);
    EXPECT_NEAR(-k_r * th[1], M[1], 1e-14 * std::fabs(M[1]));
  }
}
