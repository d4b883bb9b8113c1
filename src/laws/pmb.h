// Bond-based prototype micro-elastic brittle (PMB) peridynamics: the law of one bond.
//
// Pure functions, no LAMMPS (Silling 2000, J. Mech. Phys. Solids 48:175; Silling & Askari 2005,
// Comput. Struct. 83:1526; Walayat et al. 2023, eq. 6, for the plastic bond). Doc: doc/pair_pdem_pmb.md.
// All quantities SI. A "bond" joins points i and j; xi = |X_j - X_i| is its reference length.
#ifndef PDEM_LAWS_PMB_H
#define PDEM_LAWS_PMB_H

#include <cmath>

namespace PDEM {
namespace laws {

constexpr double pi = 3.14159265358979323846;

// Bond-based PD in 3D fixes Poisson's ratio at 1/4, so K = E / (3 (1 - 2 nu)) = 2E/3.
constexpr double bond_based_poisson_ratio = 0.25;

inline double bulk_modulus_from_youngs(double youngs)
{
  return youngs / (3.0 * (1.0 - 2.0 * bond_based_poisson_ratio));
}

// Micro-modulus c = 18 K / (pi delta^4) (3D, constant micro-modulus).
inline double micromodulus(double youngs, double horizon)
{
  const double d2 = horizon * horizon;
  return 18.0 * bulk_modulus_from_youngs(youngs) / (pi * d2 * d2);
}

// Critical stretch from the fracture energy: s0 = sqrt(5 G0 / (9 K delta)).
inline double critical_stretch_from_fracture_energy(double g0, double youngs, double horizon)
{
  return std::sqrt(5.0 * g0 / (9.0 * bulk_modulus_from_youngs(youngs) * horizon));
}

// Inverse of the above: the fracture energy a critical stretch implies.
inline double fracture_energy_from_critical_stretch(double s0, double youngs, double horizon)
{
  return 9.0 * bulk_modulus_from_youngs(youngs) * horizon * s0 * s0 / 5.0;
}

// Partial-volume factor of a partner at reference distance xi, for lattice spacing dx:
// the fraction of the partner's cubic cell inside the horizon, approximated along the bond,
// beta = (delta + dx/2 - xi) / dx on delta - dx/2 < xi <= delta + dx/2, 1 inside, 0 outside.
inline double partial_volume_factor(double xi, double horizon, double dx)
{
  const double half = 0.5 * dx;
  if (xi <= horizon - half) return 1.0;
  if (xi > horizon + half) return 0.0;
  return (horizon + half - xi) / dx;
}

// Family volume of a point with a complete family on a simple cubic lattice of spacing dx:
// sum of beta V over the lattice points within the horizon (with or without partial volumes).
inline double lattice_family_volume(double horizon, double dx, bool partial_volumes)
{
  const double reach = horizon + (partial_volumes ? 0.5 * dx : 0.0);
  const int n = static_cast<int>(reach / dx) + 1;
  double sum = 0.0;
  for (int a = -n; a <= n; a++)
    for (int b = -n; b <= n; b++)
      for (int c = -n; c <= n; c++) {
        if (a == 0 && b == 0 && c == 0) continue;
        const double xi = dx * std::sqrt(double(a * a + b * b + c * c));
        sum += partial_volumes ? partial_volume_factor(xi, horizon, dx) : (xi <= horizon ? 1.0 : 0.0);
      }
  return sum * dx * dx * dx;
}

// Surface correction, volume method (Le & Bobaru 2018, Comput. Mech. 61:499): a point whose family
// is cut by a free surface has less family volume than one in the bulk and so is too soft; its
// bonds are stiffened by f = V_bulk / V_family, and a bond by the mean of its two ends' factors.
inline double surface_correction_factor(double bulk_family_volume, double family_volume)
{
  return family_volume > 0.0 ? bulk_family_volume / family_volume : 1.0;
}

// Silling & Askari (2005) stability: dt_i = sqrt(2 rho_i / sum_j (V_j c / xi_ij)).
// `stiffness_sum` is sum_j V_j c_ij / xi_ij over the intact family of i.
inline double stable_time_step(double density, double stiffness_sum)
{
  return stiffness_sum > 0.0 ? std::sqrt(2.0 * density / stiffness_sum) : HUGE_VAL;
}

inline double stretch(double length, double ref_length) { return (length - ref_length) / ref_length; }
// The same with 1/xi precomputed (the force loop keeps it per bond to avoid a division).
template <class Real> inline Real stretch_from_inverse(Real length, Real inv_ref_length)
{
  return length * inv_ref_length - Real(1);
}
// The same without the cancellation of r/xi - 1 for a small deformation (single precision):
// from grown = r^2 - xi^2 = 2 xi.eta + eta.eta formed from the displacement difference eta,
// s = grown / (xi (r + xi)).
template <class Real> inline Real stretch_from_growth(Real grown, Real inv_ref_length, Real length, Real ref_length)
{
  return grown * inv_ref_length / (length + ref_length);
}

// Elastic-perfectly-plastic bond (Walayat et al. 2023, eq. 6): the elastic part of the stretch,
// s - s_p, is capped at +/- s_y; beyond it the permanent set s_p follows. Returns s - s_p.
// A perfectly elastic bond is the limit s_y -> infinity (s_p stays 0).
inline double elastic_stretch_with_yield(double s, double yield_stretch, double &plastic_set)
{
  double elastic = s - plastic_set;
  if (elastic > yield_stretch) {
    plastic_set = s - yield_stretch;
    elastic = yield_stretch;
  } else if (elastic < -yield_stretch) {
    plastic_set = s + yield_stretch;
    elastic = -yield_stretch;
  }
  return elastic;
}

// The bond law every PMB loop evaluates (the bond list, the lattice rows in double and single
// precision, and the consumers' view of a bond), templated on the precision. Each bond keeps
// k = c beta V_i V_j (the bond's stiffness, a force per unit stretch) folded with its length.

// Force on i per unit of (x_j - x_i), in N/m: the bond force k s divided by the bond's length r.
template <class Real> inline Real bond_force_per_length(Real bond_stiffness, Real elastic_stretch, Real length)
{
  return bond_stiffness * elastic_stretch / length;
}

// Force magnitude on i along the unit vector from i to j: f = c s V_i V_j beta (a force, in N).
inline double bond_force(double bond_stiffness, double elastic_stretch)
{
  return bond_stiffness * elastic_stretch;
}

// Strain energy stored in the bond: w = 1/2 k s^2 xi (shared equally by its two ends), from
// `stiffness_length` = k xi, the product the loops keep per bond. For a plastic bond this is the
// recoverable (elastic) part only.
template <class Real> inline Real bond_energy(Real stiffness_length, Real elastic_stretch)
{
  return Real(0.5) * stiffness_length * elastic_stretch * elastic_stretch;
}

// Breaking is decided on the total stretch: once s > the limit the bond is gone for ever.
template <class Real> inline bool bond_breaks(Real s, Real limit) { return s > limit; }

// Compression raise of the critical stretch (Silling & Askari 2005, s0 = s00 - alpha s_min): a bond
// of stretch s raises its ends' limits to at least -alpha s; a bond breaks when
// s > s0 + min(raise_i, raise_j), the raises of the previous step.
template <class Real> inline Real compression_raise(Real alpha, Real s) { return -alpha * s; }
template <class Real> inline Real raised_limit(Real s0, Real raise_i, Real raise_j)
{
  return s0 + (raise_i < raise_j ? raise_i : raise_j);
}

}    // namespace laws
}    // namespace PDEM

#endif
