// Linear peridynamic solid (LPS), an ordinary state-based law for any Poisson ratio: the law of
// one point's family.
//
// Pure functions, no LAMMPS (Silling, Epton, Weckner, Xu & Askari 2007, J. Elasticity 88:151).
// With damage (this code's convention, doc/theory.md 7.3): the weighted volume stays that of the
// reference family and a broken bond drops out of the dilatation and force sums. Doc:
// doc/theory.md section 7. All quantities SI.
//
// For a point i and its family of partners j (reference bond length xi, current length r,
// extension e = r - xi, weight w_j = beta_ij V_j, influence omega(xi)):
//   weighted volume  m_i     = sum_j omega xi^2 w_j                 (reference family)
//   dilatation       theta_i = 3 / m_i sum_j omega xi e w_j          (intact bonds)
//   deviatoric ext.  e^d     = e - theta_i xi / 3
//   force state      t_ij    = 3 K theta_i omega xi / m_i + 15 G omega e^d / m_i
//   energy density   W_i     = K theta_i^2 / 2 + 15 G / (2 m_i) sum_j omega (e^d)^2 w_j
// The force on i from bond ij is V_i w_j (t_ij + t_ji) along the unit vector from i to j, which is
// -dE/dx_i of E = sum_i V_i W_i (m fixed): the derivative of W_i in e_ij is t_ij w_j, because the
// deviatoric extensions are orthogonal to xi in the weighted sum (sum_j omega xi e^d w_j = 0).
#ifndef PDEM_LAWS_LPS_H
#define PDEM_LAWS_LPS_H

#include <cmath>

namespace PDEM {
namespace laws {

// The influence function omega(xi). inverse: omega = delta / xi (stock LAMMPS peri/lps uses 1/xi,
// the same law: a constant factor of omega cancels in omega / m), with which the law at nu = 1/4
// is bond-based PMB (see continuum_weighted_volume()). uniform: omega = 1.
enum class Influence { uniform, inverse };

inline double influence(Influence kind, double xi, double horizon)
{
  return kind == Influence::inverse ? horizon / xi : 1.0;
}

// Isotropic elasticity: K and G from E and nu (nu in (-1, 1/2)).
inline double bulk_modulus(double youngs, double poisson) { return youngs / (3.0 * (1.0 - 2.0 * poisson)); }
inline double shear_modulus(double youngs, double poisson) { return youngs / (2.0 * (1.0 + poisson)); }

// One bond's part of its end's weighted volume and of its dilatation sum; omega_w = omega w_j.
inline double weighted_volume_part(double omega_w, double xi) { return omega_w * xi * xi; }
inline double dilatation_part(double omega_w, double xi, double extension) { return omega_w * xi * extension; }
// theta = 3 / m * (the sum of the dilatation parts); a point without family volume does not dilate.
inline double dilatation(double dilatation_sum, double weighted_volume)
{
  return weighted_volume > 0.0 ? 3.0 * dilatation_sum / weighted_volume : 0.0;
}

inline double deviatoric_extension(double extension, double theta, double xi) { return extension - theta * xi / 3.0; }

// The scalar force state t_ij (force per volume squared): 3 K theta omega xi / m + 15 G omega e^d / m.
inline double force_state(double bulk, double shear, double theta, double weighted_volume, double omega, double xi,
                          double extension)
{
  if (!(weighted_volume > 0.0)) return 0.0;
  const double ed = deviatoric_extension(extension, theta, xi);
  return (3.0 * bulk * theta * xi + 15.0 * shear * ed) * omega / weighted_volume;
}

// The force state factored per point, for loops: t_ij = omega (xi P_i + e Q_i) with the point's
// volumetric coefficient P = (3K - 5G) theta / m and deviatoric coefficient Q = 15 G / m, so that a
// bond's pair t_ij + t_ji = omega (xi (P_i + P_j) + e (Q_i + Q_j)) needs two numbers per end.
inline double volumetric_coefficient(double bulk, double shear, double theta, double weighted_volume)
{
  return weighted_volume > 0.0 ? (3.0 * bulk - 5.0 * shear) * theta / weighted_volume : 0.0;
}
inline double deviatoric_coefficient(double shear, double weighted_volume)
{
  return weighted_volume > 0.0 ? 15.0 * shear / weighted_volume : 0.0;
}
// The pair t_ij + t_ji per unit omega xi, from the two ends' coefficient sums and the stretch
// s = e / xi: (P_i + P_j) + s (Q_i + Q_j).
inline double pair_state_per_omega_xi(double volumetric_sum, double deviatoric_sum, double stretch)
{
  return volumetric_sum + stretch * deviatoric_sum;
}

// One bond's part of the deviatoric energy sum, omega w (e^d)^2.
inline double deviatoric_energy_part(double omega_w, double extension, double theta, double xi)
{
  const double ed = deviatoric_extension(extension, theta, xi);
  return omega_w * ed * ed;
}

// The same sum from one pass over the bonds, before theta is known: sum omega w (e - theta xi/3)^2
// = sum omega w e^2 - (2 theta / 3) sum omega w xi e + (theta^2 / 9) m = sum omega w e^2 - m theta^2 / 9
// (the middle sum is theta m / 3). `extension_square_sum` is sum omega w e^2 over the intact bonds.
inline double deviatoric_sum_from_squares(double extension_square_sum, double theta, double weighted_volume)
{
  return extension_square_sum - weighted_volume * theta * theta / 9.0;
}

// W_i = K theta^2 / 2 + 15 G / (2 m) * (the sum of the deviatoric energy parts).
inline double energy_density(double bulk, double shear, double theta, double weighted_volume, double deviatoric_sum)
{
  const double volumetric = 0.5 * bulk * theta * theta;
  return weighted_volume > 0.0 ? volumetric + 7.5 * shear * deviatoric_sum / weighted_volume : volumetric;
}

// At nu = 1/4 (G = 3K/5) the force state is t = 9 K omega e / m: bond-based. With omega = delta/xi
// and the weighted volume of a complete continuum family, m = int_0^delta (delta/xi) xi^2 4 pi xi^2
// dxi = pi delta^5, the pair t_ij + t_ji = 18 K e / (pi delta^4 xi) = c s with PMB's micromodulus
// c = 18 K / (pi delta^4). For a point whose m differs (a lattice sum, a cut family) the
// equivalent micromodulus is 18 K delta / m.
inline double continuum_weighted_volume(Influence kind, double horizon)
{
  const double d2 = horizon * horizon, d5 = d2 * d2 * horizon;
  constexpr double pi = 3.14159265358979323846;
  return kind == Influence::inverse ? pi * d5 : 4.0 * pi * d5 / 5.0;
}

// Stable step: the Silling-Askari bound of the bond-based material with the same P-wave modulus
// M = K + 4G/3 (the fastest wave sets the step), whose micromodulus is 18 K' / (pi delta^4) with
// K' = 5 M / 9 (at nu = 1/4, M = 9K/5). At nu = 1/4 with omega = delta/xi this is exactly the
// PMB law's step; elsewhere an estimate, checked by runs at the step it gives (doc/theory.md).
inline double stable_step_micromodulus(double bulk, double shear, double horizon)
{
  constexpr double pi = 3.14159265358979323846;
  const double p_wave = bulk + 4.0 * shear / 3.0, d2 = horizon * horizon;
  return 18.0 * (5.0 * p_wave / 9.0) / (pi * d2 * d2);
}

}    // namespace laws
}    // namespace PDEM

#endif
