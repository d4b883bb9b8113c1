// Hertz–Mindlin contact law between two spheres (or a sphere and a flat), header-only.
//
// Physics: doc/theory.md section 3.  Normal force: Hertz (1882); tangential no-slip
// stiffness: Mindlin (1949); Coulomb cap; damping of the "Hertz dashpot" kind C = psi sqrt(m* K)
// with the damping ratio taken from a coefficient of restitution (Tsuji, Tanaka & Ishida 1992,
// Powder Technol. 71:239; the 2 sqrt(5/6) form as used by Thornton et al. 2013, Powder Technol.
// 233:30).  Impact time and peak overlap: Johnson, "Contact Mechanics" (1985), §11.1.
//
// No LAMMPS includes: these are pure functions of the pair state so that they can be unit-tested
// against closed-form results (unittest/laws/test_hertz_mindlin.cpp).
//
// ---------------------------------------------------------------------------------------------
// Conventions (read these before calling anything)
//   * n is the unit normal pointing FROM j TO i:  n = (x_i − x_j)/|x_i − x_j|.
//   * D (overlap) = r_i + r_j − |x_i − x_j| > 0 while in contact.
//   * v_n = (v_i − v_j)·n is the normal SEPARATION rate (v_n = −dD/dt): negative while the
//     spheres approach.  The damped normal force on i along +n is F = F_el − C_n v_n, so the
//     dashpot pushes apart while approaching (v_n < 0) and pulls while separating.
//   * Forces returned are forces ON i.  The force on j is exactly the negative.
//   * Tangential history D_t (3 doubles) is the tangential displacement of i relative to j at
//     the contact point.  The copy that j would keep for the same pair is exactly −D_t.
//   * Lever arms: the contact point lies on the line of centres at a_i = r_i − D/2 from x_i and
//     a_j = r_j − D/2 from x_j (a_i + a_j = |x_i − x_j|, so the pair conserves angular momentum).
//     Torque on i: T_i = (−a_i n) × F_i = −a_i (n × F_i); on j: T_j = −a_j (n × F_i).
//
// Mirror property.  A LAMMPS style that evaluates each pair twice (once from each atom) needs the
// two evaluations to give exactly opposite forces.  Every function below is written so that the
// call from j's side (n → −n, i ↔ j swapped, history → −history) yields bitwise negated forces
// and history: only commutative sums (a+b == b+a), products with negated factors, and the same
// operation order on both sides; IEEE round-to-nearest is symmetric under negation.  Keep it so
// when editing: never write, e.g., v_i − v_j in one place and −v_j + v_i in another.
// FMA contraction (GCC's default -ffp-contract=fast outside strict ISO mode, with an FMA-capable
// -march) turns a*b + c*d into fma(a, b, c*d), which is NOT commutative: a sum of two products
// whose roles swap between i and j must go through symmetric_sum_of_products().  Expressions in
// which only signs flip (fma(−a, b, −c) = −fma(a, b, c)) are safe.  With contraction on, the two
// evaluations must also run through the same compiled code (one loop body): two copies inlined
// side by side can be contracted differently.  -ffp-contract=off removes both caveats.  The unit
// test checks the property; it passes with -O2, and with -O3 -march=native.
// ---------------------------------------------------------------------------------------------
#pragma once

#include <algorithm>
#include <cmath>

namespace PDEM {
namespace laws {

// ---- small vector helpers (double[3], as LAMMPS stores x, v, omega) ------------------------

inline double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

inline void cross3(const double a[3], const double b[3], double c[3])
{
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

inline double norm3(const double a[3]) { return std::sqrt(dot3(a, a)); }

// a x + b y evaluated in an order fixed by the operands, not by which one is "i": swapping
// (a, x) <-> (b, y) gives the same bits.  Plain a*x + b*y would too, except that with FMA
// contraction (-ffp-contract=fast, the GCC default for -std=gnu++17 with -march supporting FMA)
// it becomes fma(a, x, b*y), which is not symmetric; measured to break the mirror test.
inline double symmetric_sum_of_products(double a, double x, double b, double y)
{
  if (a < b || (a == b && x < y)) return a * x + b * y;
  return b * y + a * x;
}

// ---- effective properties (doc/theory.md 3.2) -------------------------------------------------
// All are symmetric in i, j bitwise: each is built from commutative + and *.

// 1/E* = (1 − nu_i²)/E_i + (1 − nu_j²)/E_j.  E = inf (rigid body) contributes 0.
inline double effective_modulus(double E_i, double nu_i, double E_j, double nu_j)
{
  return 1.0 / ((1.0 - nu_i * nu_i) / E_i + (1.0 - nu_j * nu_j) / E_j);
}

// 1/G* = (2 − nu_i)/G_i + (2 − nu_j)/G_j  (Mindlin 1949).
inline double effective_shear_modulus(double G_i, double nu_i, double G_j, double nu_j)
{
  return 1.0 / ((2.0 - nu_i) / G_i + (2.0 - nu_j) / G_j);
}

// Isotropic elasticity: G = E / (2 (1 + nu)).
inline double shear_modulus_from(double E, double nu) { return E / (2.0 * (1.0 + nu)); }

// a b / (a + b), i.e. 1/(1/a + 1/b); an infinite value (flat wall, fixed body) gives the other.
inline double harmonic_pair(double a, double b)
{
  if (std::isinf(a)) return b;
  if (std::isinf(b)) return a;
  return (a * b) / (a + b);
}

// 1/R* = 1/r_i + 1/r_j  (r_j = inf for a flat).
inline double effective_radius(double r_i, double r_j) { return harmonic_pair(r_i, r_j); }

// 1/m* = 1/m_i + 1/m_j  (m_j = inf for a fixed wall).
inline double effective_mass(double m_i, double m_j) { return harmonic_pair(m_i, m_j); }

// Damping ratio of the Hertz dashpot C = psi sqrt(m* K_n) for a coefficient of restitution e:
//   psi = 2 sqrt(5/6) (−ln e) / sqrt(pi² + ln² e)
// (Tsuji et al. 1992 form with the linear-dashpot beta = ln e / sqrt(ln² e + pi²); doc/theory.md 3.4).
// The resulting restitution is independent of impact speed (the damped Hertz equation has no
// velocity scale) and equals e when the contact ends at D = 0, i.e. when the normal force may
// turn tensile at the end of the contact (AllowTensile = true below).  With the clamp F >= 0 the
// particles separate earlier and this psi gives a HIGHER restitution than e (see the unit test:
// about 0.397 for e = 0.3, 0.550 for 0.5, 0.718 for 0.7, 0.902 for 0.9); a clamped contact takes
// its psi from damping_ratio_from_clamped_restitution below.
// e is meant in (0, 1]; e = 1 gives 0, e <= 0 gives the e -> 0 limit 2 sqrt(5/6).
inline double damping_ratio_from_restitution(double e)
{
  const double pi = 3.14159265358979323846;
  if (e >= 1.0) return 0.0;
  if (!(e > 0.0)) return 2.0 * std::sqrt(5.0 / 6.0);
  const double l = std::log(e);
  return 2.0 * std::sqrt(5.0 / 6.0) * (-l) / std::sqrt(pi * pi + l * l);
}

// Restitution of the damped Hertz contact whose total force is clamped at F >= 0 (pair_style
// pdem/hertz/mindlin limit_damping): the contact ends when F_el − C_n v_n reaches 0 while the
// spheres separate, before D = 0, so the dashpot never pulls and e is higher than the formula
// above says. Like the unclamped one the clamped equation has no velocity scale: with D = L x,
// t = T tau, L/T the impact speed and T = (m*/(2 E* sqrt R*))^(2/5) it reads
//   x'' = −(2/3) x^{3/2} − psi x^{1/4} x',   x(0) = 0, x'(0) = 1,
// and e = −x' when the force first reaches zero (or x reaches 0). Integrated here by classical
// Runge–Kutta with `steps_per_unit` steps per unit of tau (the elastic contact lasts 2.94): the
// error is O(h) from the x^{1/4} factor at the start, 3e-6 in e at the default.
inline double clamped_contact_restitution(double psi, int steps_per_unit = 4000)
{
  const double h = 1.0 / steps_per_unit;
  // Clamped force per unit mass (x' > 0 while approaching, so the dashpot adds then).
  auto force = [psi](double x, double u) {
    if (!(x > 0.0)) return 0.0;
    const double sx = std::sqrt(x);
    return std::max((2.0 / 3.0) * x * sx + psi * std::sqrt(sx) * u, 0.0);
  };
  double x = 0.0, u = 1.0;
  for (long step = 0; step < 100L * steps_per_unit; ++step) {    // a contact lasts < 3 units
    const double a1 = -force(x, u);
    const double a2 = -force(x + 0.5 * h * u, u + 0.5 * h * a1);
    const double a3 = -force(x + 0.5 * h * (u + 0.5 * h * a1), u + 0.5 * h * a2);
    const double a4 = -force(x + h * (u + 0.5 * h * a2), u + h * a3);
    x += h * (u + h * (a1 + a2 + a3) / 6.0);
    u += h * (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0;
    if (u < 0.0 && force(x, u) <= 0.0) return -u;    // separating with no force left: free flight
  }
  return -u;
}

// The damping ratio for which the clamped contact above restitutes e, by bisection on a bracket
// where clamped_contact_restitution decreases monotonically (psi in [0, 64]: e from 1 down to
// about 3e-4). e >= 1 gives 0; e below the bracket's end gives its end.
inline double damping_ratio_from_clamped_restitution(double e)
{
  if (e >= 1.0) return 0.0;
  double lo = 0.0, hi = 64.0;
  for (int it = 0; it < 50 && hi - lo > 1e-9 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (clamped_contact_restitution(mid) > e) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

// ---- elastic Hertz impact, closed form (Johnson 1985 §11.1; doc/theory.md 3.12) -------------
// For two bodies approaching at relative normal speed v, no damping, no friction.

inline double hertz_max_overlap(double m_star, double E_star, double R_star, double v)
{
  return std::pow(15.0 * m_star * v * v / (16.0 * E_star * std::sqrt(R_star)), 0.4);
}

// D_max / v = (15 m*/(16 E* sqrt R*))^(2/5) v^(-1/5), written so that it cannot underflow: the
// quotient of the formula above is 0/v = 0 once v^2 underflows (v below ~1e-154, as ahead of a
// stress-wave front), where the true value grows without bound as v -> 0.
inline double hertz_max_overlap_per_speed(double m_star, double E_star, double R_star, double v)
{
  return std::pow(15.0 * m_star / (16.0 * E_star * std::sqrt(R_star)), 0.4) * std::pow(v, -0.2);
}

inline double hertz_max_force(double E_star, double R_star, double D_max)
{
  return 4.0 / 3.0 * E_star * std::sqrt(R_star) * D_max * std::sqrt(D_max);
}

// t_c = 2.9433 D_max / v; the constant is 2 ∫_0^1 dx / sqrt(1 − x^{5/2})
//   = 2 sqrt(pi) Gamma(7/5) / Gamma(9/10) = 2.9432752 (energy integral of the Hertz impact).
// fix pdem/adapt resolves a contact half period pi sqrt(m*/K_n) instead (doc/theory.md 4.2).
inline double hertz_contact_time(double m_star, double E_star, double R_star, double v)
{
  return 2.9432751843247 * hertz_max_overlap_per_speed(m_star, E_star, R_star, v);
}

// Largest step that resolves one contact (fix pdem/adapt, doc/theory.md 4.2): touching (gap < 0,
// overlap −gap), `steps` steps per half period pi sqrt(m*/K_n); approaching at `closing` > 0, the
// time to close the gap plus 1/steps of the Hertz peak overlap at that speed, so that the first
// step in contact overlaps at most D_max/steps. HUGE_VAL for a pair that separates.
inline double contact_step_limit(double m_star, double E_star, double R_star, double gap, double closing,
                                 double steps)
{
  const double pi = 3.14159265358979323846;
  if (gap < 0.0) return pi * std::sqrt(m_star / (2.0 * E_star * std::sqrt(R_star * -gap))) / steps;
  if (!(closing > 0.0)) return HUGE_VAL;
  return gap / closing + hertz_max_overlap_per_speed(m_star, E_star, R_star, closing) / steps;
}

// ---- pair constants, derived once ----------------------------------------------------------

struct ContactPair {
  double E_star = 0.0;  // effective Young's modulus
  double G_star = 0.0;  // effective shear modulus
  double R_star = 0.0;  // effective radius
  double m_star = 0.0;  // effective mass
  double psi_n = 0.0;   // normal damping ratio
  double psi_t = 0.0;   // tangential damping ratio
  double lambda = 0.0;  // Coulomb friction coefficient

  // derived: K_n = kn_pref sqrt(D), K_t = kt_pref sqrt(D), C = c*_pref sqrt(K)
  double kn_pref = 0.0;  // 2 E* sqrt(R*)
  double kt_pref = 0.0;  // 8 G* sqrt(R*)
  double cn_pref = 0.0;  // psi_n sqrt(m*)
  double ct_pref = 0.0;  // psi_t sqrt(m*)

  ContactPair() = default;
  ContactPair(double E_star_, double G_star_, double R_star_, double m_star_, double psi_n_,
              double psi_t_, double lambda_) :
      E_star(E_star_), G_star(G_star_), R_star(R_star_), m_star(m_star_), psi_n(psi_n_),
      psi_t(psi_t_), lambda(lambda_)
  {
    const double sR = std::sqrt(R_star);
    const double sm = std::sqrt(m_star);
    kn_pref = 2.0 * E_star * sR;
    kt_pref = 8.0 * G_star * sR;
    cn_pref = psi_n * sm;
    ct_pref = psi_t * sm;
  }
};

// Per-sphere material and geometry, for the convenience constructor below.
struct SphereProps {
  double E, nu, G, r, m;  // G: give shear_modulus_from(E, nu) for an isotropic solid
};

inline ContactPair make_contact_pair(const SphereProps &i, const SphereProps &j, double psi_n,
                                     double psi_t, double lambda)
{
  return ContactPair(effective_modulus(i.E, i.nu, j.E, j.nu),
                     effective_shear_modulus(i.G, i.nu, j.G, j.nu), effective_radius(i.r, j.r),
                     effective_mass(i.m, j.m), psi_n, psi_t, lambda);
}

// ---- geometry ------------------------------------------------------------------------------

struct ContactGeometry {
  double n[3] = {0.0, 0.0, 0.0};  // unit normal, from j to i
  double dist = 0.0;              // |x_i − x_j|
  double D = 0.0;                 // overlap r_i + r_j − dist
  double a_i = 0.0;               // lever arm x_i -> contact point (along −n)
  double a_j = 0.0;               // lever arm x_j -> contact point (along +n)
};

// Fills g and returns true when the spheres overlap (D > 0).
inline bool sphere_sphere_geometry(const double x_i[3], const double x_j[3], double r_i, double r_j,
                                   ContactGeometry &g)
{
  const double d[3] = {x_i[0] - x_j[0], x_i[1] - x_j[1], x_i[2] - x_j[2]};
  g.dist = norm3(d);
  g.D = (r_i + r_j) - g.dist;
  if (!(g.D > 0.0) || g.dist <= 0.0) return false;
  for (int k = 0; k < 3; ++k) g.n[k] = d[k] / g.dist;
  g.a_i = r_i - 0.5 * g.D;
  g.a_j = r_j - 0.5 * g.D;
  return true;
}

// Relative velocity of i with respect to j at the contact point:
//   v_rel = (v_i + w_i × (−a_i n)) − (v_j + w_j × (a_j n)) = (v_i − v_j) − (a_i w_i + a_j w_j) × n
// The sum a_i w_i + a_j w_j is formed in an operand-fixed order, so that the call from j's side
// gives exactly −v_rel even with FMA contraction.
inline void contact_velocity(const double v_i[3], const double v_j[3], const double w_i[3],
                             const double w_j[3], const double n[3], double a_i, double a_j,
                             double v_rel[3])
{
  const double W[3] = {symmetric_sum_of_products(a_i, w_i[0], a_j, w_j[0]),
                       symmetric_sum_of_products(a_i, w_i[1], a_j, w_j[1]),
                       symmetric_sum_of_products(a_i, w_i[2], a_j, w_j[2])};
  double c[3];
  cross3(W, n, c);
  for (int k = 0; k < 3; ++k) v_rel[k] = (v_i[k] - v_j[k]) - c[k];
}

// Normal separation rate v_n = (v_i − v_j)·n (from centre velocities: rotation has no normal
// component) and tangential part v_t = v_rel − (v_rel·n) n of the contact velocity.
inline double normal_rate(const double v_i[3], const double v_j[3], const double n[3])
{
  const double dv[3] = {v_i[0] - v_j[0], v_i[1] - v_j[1], v_i[2] - v_j[2]};
  return dot3(dv, n);
}

inline void tangential_part(const double v[3], const double n[3], double v_t[3])
{
  const double vn = dot3(v, n);
  for (int k = 0; k < 3; ++k) v_t[k] = v[k] - vn * n[k];
}

// ---- normal force --------------------------------------------------------------------------

struct NormalForce {
  double F = 0.0;     // total normal force on i along +n (>= 0 unless AllowTensile)
  double F_el = 0.0;  // elastic Hertz part 4/3 E* sqrt(R*) D^{3/2}
  double K_n = 0.0;   // tangent stiffness 2 E* sqrt(R* D)
};

// Hertz normal force with optional dashpot C_n = psi_n sqrt(m* K_n):
//   F = 4/3 E* sqrt(R*) D^{3/2} − C_n v_n,   v_n = (v_i − v_j)·n (separation rate, see top).
// Damped = false compiles the dashpot away (and ignores v_n).
// AllowTensile = false (default) clamps F >= 0: a contact cannot pull.  The restitution formula
// above assumes the contact ends at D = 0, i.e. AllowTensile = true; with the clamp the contact
// ends once F reaches 0 (before D = 0) and the achieved restitution is higher than requested.
template <bool Damped, bool AllowTensile = false>
inline NormalForce hertz_normal(const ContactPair &p, double D, double v_n)
{
  NormalForce r;
  const double sD = std::sqrt(D);
  r.K_n = p.kn_pref * sD;
  r.F_el = (2.0 / 3.0) * r.K_n * D;  // = 4/3 E* sqrt(R*) D^{3/2}
  r.F = r.F_el;
  if constexpr (Damped) r.F = r.F_el - p.cn_pref * std::sqrt(r.K_n) * v_n;
  if constexpr (!AllowTensile) r.F = std::max(r.F, 0.0);
  return r;
}

// Normal stiffness K_n = dF_el/dD = 2 E* sqrt(R* D) (rolling resistance and time steps use it).
inline double hertz_normal_stiffness(const ContactPair &p, double D) { return p.kn_pref * std::sqrt(D); }

// Elastic energy of the normal spring, the work of F_el from 0 to D: 2/5 F_el D.
inline double hertz_elastic_energy(const ContactPair &p, double D)
{
  return 0.4 * (4.0 / 3.0) * p.E_star * std::sqrt(p.R_star) * D * std::sqrt(D) * D;
}

// ---- tangential (Mindlin no-slip stiffness + Coulomb cap) -----------------------------------

// The normal force that bounds friction (the Coulomb cap lambda F_b) and rolling resistance.
// Chosen so that a contact that slides throughout gives the rigid-body impulse ratio J_t = lambda
// J_n, J_n = ∫F dt the normal impulse (doc/theory.md 3.7):
//   * clamped (AllowTensile = false): F_b = F >= 0, the total force, whose integral is J_n;
//   * tensile allowed: F_b = F_el. The dashpot's impulse over a contact that opens and closes at
//     D = 0 is ∫C_n(D) (dD/dt) dt = ∫C_n(D) dD = 0, so ∫F_el dt = J_n exactly. |F| would let the
//     dashpot's pull raise the cap (J_t/J_n − lambda = +6.7% of lambda at e = 0.5), and max(F, 0)
//     would still count the dashpot's push without its pull (+3.4%).
// F_b >= 0 in both cases, so friction never takes a tensile force for its bound.
template <bool AllowTensile>
inline double friction_bounding_force(const NormalForce &nf)
{
  if constexpr (AllowTensile) return nf.F_el;
  return nf.F;
}

// Step (a): bring an old history vector into the current tangent plane (normal n), keeping its
// magnitude: the pair has rotated as a whole, the stored spring must not shrink.  A history
// parallel to n (degenerate) is dropped.
inline void rotate_history_into_plane(double h[3], const double n[3])
{
  const double h2 = dot3(h, h);
  if (h2 == 0.0) return;
  const double hn = dot3(h, n);
  double t[3];
  for (int k = 0; k < 3; ++k) t[k] = h[k] - hn * n[k];
  const double t2 = dot3(t, t);
  if (t2 == 0.0) {
    h[0] = h[1] = h[2] = 0.0;
    return;
  }
  const double s = std::sqrt(h2 / t2);
  for (int k = 0; k < 3; ++k) h[k] = t[k] * s;
}

// Energy of the tangential spring, 1/2 K_t |D_t|^2 with K_t = 8 G* sqrt(R* D) at the current
// overlap (the stored displacement D_t is the contact history).
inline double mindlin_spring_energy(const ContactPair &p, double D, const double D_t[3])
{
  return 0.5 * p.kt_pref * std::sqrt(D) * dot3(D_t, D_t);
}

// Steps (a)–(d) for one time step.  history: tangential displacement D_t (in/out).
// v_t: tangential relative contact velocity of i w.r.t. j; Fn_abs: the normal force that bounds
// friction (friction_bounding_force; >= 0).
//   (a) rotate history into the tangent plane, (b) D_t += v_t dt, (c) F_t = −K_t D_t − C_t v_t,
//   (d) if |F_t| > lambda |F_n|: F_t *= lambda |F_n| / |F_t|, D_t = −F_t/K_t.
// K_t = 8 G* sqrt(R* D), C_t = psi_t sqrt(m* K_t).  Returns true when the contact slid.
// Damped = false removes C_t; Coulomb = false removes the cap (infinitely rough contact).
template <bool Damped, bool Coulomb = true>
inline bool mindlin_tangential(const ContactPair &p, double D, double Fn_abs, const double n[3],
                               const double v_t[3], double dt, double history[3], double F_t[3])
{
  rotate_history_into_plane(history, n);
  for (int k = 0; k < 3; ++k) history[k] += v_t[k] * dt;

  const double K_t = p.kt_pref * std::sqrt(D);
  double C_t = 0.0;
  if constexpr (Damped) C_t = p.ct_pref * std::sqrt(K_t);

  for (int k = 0; k < 3; ++k) {
    if constexpr (Damped)
      F_t[k] = -(K_t * history[k] + C_t * v_t[k]);
    else
      F_t[k] = -(K_t * history[k]);
  }

  if constexpr (Coulomb) {
    const double Fmax = p.lambda * Fn_abs;
    const double F2 = dot3(F_t, F_t);
    if (F2 > Fmax * Fmax) {
      const double s = Fmax / std::sqrt(F2);
      for (int k = 0; k < 3; ++k) F_t[k] *= s;
      // While sliding the spring alone carries the Coulomb force, D_t = −F_t/K_t: on reversal the
      // contact sticks again from the Coulomb limit. (Leaving the dashpot its share, D_t = −(F_t +
      // C_t v_t)/K_t, stores a spring opposite to the slip whenever C_t |v_t| exceeds the cap, as
      // at the start of a fast sliding impact; with K_t growing by sqrt(D) the next step's friction
      // then points along the slip: J_t came out 13% short of lambda J_n at e = 0.5.)
      for (int k = 0; k < 3; ++k) history[k] = -F_t[k] / K_t;
      return true;
    }
  }
  return false;
}

// ---- torques -------------------------------------------------------------------------------

// Torques from the tangential force F_i (on i) acting at the contact point:
//   T_i = (−a_i n) × F_i = −a_i (n × F_i),   T_j = (a_j n) × (−F_i) = −a_j (n × F_i).
// Computed from j's side (−n, −F_i) the cross product is bitwise the same, so T_j agrees.
inline void contact_torques(const double n[3], const double F_i[3], double a_i, double a_j,
                            double T_i[3], double T_j[3])
{
  double c[3];
  cross3(n, F_i, c);
  for (int k = 0; k < 3; ++k) {
    T_i[k] = -a_i * c[k];
    T_j[k] = -a_j * c[k];
  }
}

// ---- full pair evaluation ------------------------------------------------------------------

struct PairResult {
  double F_i[3] = {0.0, 0.0, 0.0};  // total force on i (force on j = −F_i)
  double T_i[3] = {0.0, 0.0, 0.0};  // torque on i
  double T_j[3] = {0.0, 0.0, 0.0};  // torque on j
  double F_n = 0.0;                 // normal force magnitude along n (signed if tensile allowed)
  double F_bound = 0.0;             // the normal force that bounds friction and rolling (>= 0)
  bool slid = false;
};

// One Hertz–Mindlin contact for one time step.  history: D_t of i relative to j (in/out),
// ignored when Friction = false (frictionless contact: no tangential force, no torque).
// v, w: centre velocities and angular velocities; the geometry from sphere_sphere_geometry (or
// built by hand for a flat wall: n = wall normal, D = r_i − distance, a_j unused if w_j = 0).
template <bool NormalDamping, bool TangentialDamping, bool Friction, bool AllowTensile = false>
inline PairResult hertz_mindlin_pair(const ContactPair &p, const ContactGeometry &g,
                                     const double v_i[3], const double v_j[3], const double w_i[3],
                                     const double w_j[3], double dt, double history[3])
{
  PairResult r;
  const double v_n = normal_rate(v_i, v_j, g.n);
  const NormalForce nf = hertz_normal<NormalDamping, AllowTensile>(p, g.D, v_n);
  r.F_n = nf.F;
  r.F_bound = friction_bounding_force<AllowTensile>(nf);
  for (int k = 0; k < 3; ++k) r.F_i[k] = nf.F * g.n[k];

  if constexpr (Friction) {
    double v_rel[3], v_t[3], F_t[3];
    contact_velocity(v_i, v_j, w_i, w_j, g.n, g.a_i, g.a_j, v_rel);
    tangential_part(v_rel, g.n, v_t);
    r.slid = mindlin_tangential<TangentialDamping, true>(p, g.D, r.F_bound, g.n, v_t, dt, history, F_t);
    for (int k = 0; k < 3; ++k) r.F_i[k] += F_t[k];
    contact_torques(g.n, F_t, g.a_i, g.a_j, r.T_i, r.T_j);
  }
  return r;
}

// ---- rolling resistance (optional, separate) -----------------------------------------------
//
// Elastic–plastic spring (Ai, Chen, Rotter & Ooi 2011, "Assessment of rolling resistance models
// in discrete element simulations", Powder Technol. 206:269, model C without its viscous part;
// Iwashita & Oda 1998):
//   relative rolling rotation  theta_r += w_r dt,  w_r = tangential part of (w_i − w_j)
//   spring stiffness           k_r = 2.25 K_n mu_r² R*²   (Ai et al. eq. 11, with the Hertz K_n)
//   torque on i                M_i = −k_r theta_r, capped |M_i| <= mu_r R* |F_n|, and on the cap
//                              theta_r = −M_i / k_r (as for the tangential spring); M_j = −M_i.
// Unlike the constant-torque model (below) it lets a sphere come to rest without chattering.
// theta_r is one more per-contact history (3 doubles), kept by j as −theta_r.  Returns true when
// the torque is at its cap (full rolling).
inline bool rolling_resistance_epsd(const ContactPair &p, double mu_r, double K_n, double Fn_abs,
                                    const double n[3], const double w_i[3], const double w_j[3],
                                    double dt, double theta_r[3], double M_i[3])
{
  const double dw[3] = {w_i[0] - w_j[0], w_i[1] - w_j[1], w_i[2] - w_j[2]};
  double w_r[3];
  tangential_part(dw, n, w_r);
  rotate_history_into_plane(theta_r, n);
  for (int k = 0; k < 3; ++k) theta_r[k] += w_r[k] * dt;
  const double k_r = 2.25 * K_n * (mu_r * mu_r) * (p.R_star * p.R_star);
  for (int k = 0; k < 3; ++k) M_i[k] = -(k_r * theta_r[k]);
  const double Mmax = mu_r * p.R_star * Fn_abs;
  const double M2 = dot3(M_i, M_i);
  if (M2 > Mmax * Mmax) {
    const double s = Mmax / std::sqrt(M2);
    for (int k = 0; k < 3; ++k) M_i[k] *= s;
    for (int k = 0; k < 3; ++k) theta_r[k] = (k_r > 0.0) ? -M_i[k] / k_r : 0.0;
    return true;
  }
  return false;
}

// Constant-torque rolling resistance (Ai et al. 2011, model A; Zhou et al. 1999):
//   M_i = −mu_r R* |F_n| w_r / |w_r|,  w_r = tangential part of (w_i − w_j);  M_j = −M_i.
// No history, but it reverses sign every step once w_r ≈ 0 (chatter); w_eps sets a rate below
// which the torque is scaled down linearly (w_eps = 0 disables that).
inline void rolling_resistance_constant(const ContactPair &p, double mu_r, double Fn_abs,
                                        const double n[3], const double w_i[3],
                                        const double w_j[3], double w_eps, double M_i[3])
{
  const double dw[3] = {w_i[0] - w_j[0], w_i[1] - w_j[1], w_i[2] - w_j[2]};
  double w_r[3];
  tangential_part(dw, n, w_r);
  const double wm = norm3(w_r);
  const double Mmax = mu_r * p.R_star * Fn_abs;
  double s = 0.0;
  if (wm > 0.0) s = (wm > w_eps) ? Mmax / wm : Mmax / w_eps;
  for (int k = 0; k < 3; ++k) M_i[k] = -(s * w_r[k]);
}

}  // namespace laws
}  // namespace PDEM
