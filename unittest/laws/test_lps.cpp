// Unit tests for src/laws/lps.h (no LAMMPS): the linear peridynamic solid against linear
// elasticity (a homogeneous deformation of a complete family, integrated by quadrature over the
// horizon, gives W = K theta^2 / 2 + G eps_d : eps_d for any nu), its reduction to bond-based PMB
// at nu = 1/4 (laws/pmb.h's micromodulus, derived there from the same elastic energy), and the
// pair force V_i w_j (t_ij + t_ji) against finite differences of the energy sum_i V_i W_i.
#include "laws/lps.h"
#include "laws/pmb.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

using namespace PDEM::laws;

namespace {

using Vec = std::array<double, 3>;
constexpr double horizon = 1.5e-3;

struct Bond {
  Vec xi;          // reference bond vector X_j - X_i
  double weight;   // beta V_j
};

double norm(const Vec &v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

Vec deformed(const double h[3][3], const Vec &x)
{
  Vec y{};
  for (int a = 0; a < 3; a++) y[a] = x[a] + h[a][0] * x[0] + h[a][1] * x[1] + h[a][2] * x[2];
  return y;
}

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n from the Chebyshev guess).
void gauss_legendre(int n, std::vector<double> &node, std::vector<double> &weight)
{
  node.assign(n, 0.0);
  weight.assign(n, 0.0);
  for (int k = 0; k < n; k++) {
    double x = std::cos(M_PI * (k + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; it++) {
      double p0 = 1.0, p1 = x;
      for (int l = 2; l <= n; l++) {
        const double p2 = ((2 * l - 1) * x * p1 - (l - 1) * p0) / l;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double step = p1 / dp;
      x -= step;
      if (std::fabs(step) < 1e-16) break;
    }
    node[k] = x;
    weight[k] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
}

// A complete continuum family as a quadrature over the horizon sphere: Gauss-Legendre in xi (6
// nodes) and in cos(theta) (10 nodes), the trapezoid rule in phi (24 nodes). Under a small
// homogeneous strain the integrands of m, the dilatation and the energy are polynomials in xi and
// cos(theta) of degree at most 8 and trigonometric polynomials of degree at most 4 in phi, which
// these rules integrate exactly: what is left is round-off.
std::vector<Bond> continuum_family()
{
  std::vector<double> rn, rw, mn, mw;
  gauss_legendre(6, rn, rw);
  gauss_legendre(10, mn, mw);
  const int nphi = 24;
  std::vector<Bond> family;
  for (size_t a = 0; a < rn.size(); a++) {
    const double r = 0.5 * horizon * (rn[a] + 1.0), dr = 0.5 * horizon * rw[a];
    for (size_t b = 0; b < mn.size(); b++) {
      const double mu = mn[b], sine = std::sqrt(1.0 - mu * mu);
      for (int c = 0; c < nphi; c++) {
        const double phi = 2.0 * M_PI * c / nphi;
        family.push_back({{r * sine * std::cos(phi), r * sine * std::sin(phi), r * mu},
                          r * r * dr * mw[b] * 2.0 * M_PI / nphi});
      }
    }
  }
  return family;
}

// The energy density of a point whose family is deformed homogeneously by x -> x + H x.
double energy_density_under(const std::vector<Bond> &family, const double h[3][3], Influence kind, double bulk,
                            double shear, double *theta_out = nullptr)
{
  double m = 0.0, sum = 0.0;
  for (const Bond &b : family) {
    const double xi = norm(b.xi), omega_w = influence(kind, xi, horizon) * b.weight;
    m += weighted_volume_part(omega_w, xi);
    sum += dilatation_part(omega_w, xi, norm(deformed(h, b.xi)) - xi);
  }
  const double theta = dilatation(sum, m);
  double dev = 0.0;
  for (const Bond &b : family) {
    const double xi = norm(b.xi), omega_w = influence(kind, xi, horizon) * b.weight;
    dev += deviatoric_energy_part(omega_w, norm(deformed(h, b.xi)) - xi, theta, xi);
  }
  if (theta_out) *theta_out = theta;
  return energy_density(bulk, shear, theta, m, dev);
}

}    // namespace

// Under x -> (1 + eps) x every bond's extension is eps xi exactly, so theta = 3 eps for any family
// (here a lattice point at the corner of a block: a quarter of its family is missing) and the
// deviatoric extensions vanish: W = 9 K eps^2 / 2, to round-off.
TEST(LpsLaw, AnIsotropicExpansionDilatesAnyFamilyByThreeTimesTheStrain)
{
  const double dx = 0.5e-3, eps = 1e-3, bulk = 40e9, shear = 20e9;
  std::vector<Bond> corner;
  for (int a = 0; a <= 4; a++)
    for (int b = 0; b <= 4; b++)
      for (int c = -4; c <= 4; c++) {
        const Vec xi{a * dx, b * dx, c * dx};
        const double r = norm(xi);
        if (r == 0.0) continue;
        const double beta = partial_volume_factor(r, horizon, dx);
        if (beta > 0.0) corner.push_back({xi, beta * dx * dx * dx});
      }
  const double h[3][3] = {{eps, 0, 0}, {0, eps, 0}, {0, 0, eps}};
  for (const Influence kind : {Influence::uniform, Influence::inverse}) {
    double theta = 0.0;
    const double w = energy_density_under(corner, h, kind, bulk, shear, &theta);
    EXPECT_NEAR(theta / (3.0 * eps), 1.0, 1e-12);
    EXPECT_NEAR(w / (4.5 * bulk * eps * eps), 1.0, 1e-12);
  }
}

// A complete family under a small homogeneous strain gives linear elasticity's energy density for
// any Poisson ratio: a shear gamma gives G gamma^2 / 2 (theta = 0 to first order), a uniaxial
// strain (K + 4G/3) gamma^2 / 2. The quadrature is exact for these integrands, so what is left is
// the strain's second order, the extension |xi + H xi| - |xi| beyond its linear part: relative
// O(gamma) = 1e-6; tolerance 1e-5.
TEST(LpsLaw, ACompleteFamilyGivesTheElasticEnergyOfAnyStrainForAnyPoissonRatio)
{
  const std::vector<Bond> family = continuum_family();
  const double youngs = 70e9, gamma = 1e-6;
  for (const double nu : {0.1, 0.25, 0.33, 0.45}) {
    const double bulk = bulk_modulus(youngs, nu), shear = shear_modulus(youngs, nu);
    for (const Influence kind : {Influence::uniform, Influence::inverse}) {
      const double simple_shear[3][3] = {{0, gamma, 0}, {0, 0, 0}, {0, 0, 0}};
      const double uniaxial[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, gamma}};
      EXPECT_NEAR(energy_density_under(family, simple_shear, kind, bulk, shear) / (0.5 * shear * gamma * gamma), 1.0,
                  1e-5)
          << "nu " << nu;
      EXPECT_NEAR(energy_density_under(family, uniaxial, kind, bulk, shear) /
                      (0.5 * (bulk + 4.0 * shear / 3.0) * gamma * gamma),
                  1.0, 1e-5)
          << "nu " << nu;
    }
  }
}

// The weighted volume of a complete family, int omega xi^2 dV, by the exact quadrature: round-off.
TEST(LpsLaw, ContinuumWeightedVolumeIsTheIntegralOverTheHorizon)
{
  const std::vector<Bond> family = continuum_family();
  for (const Influence kind : {Influence::uniform, Influence::inverse}) {
    double m = 0.0;
    for (const Bond &b : family) m += weighted_volume_part(influence(kind, norm(b.xi), horizon) * b.weight, norm(b.xi));
    EXPECT_NEAR(m / continuum_weighted_volume(kind, horizon), 1.0, 1e-12);
  }
}

// At nu = 1/4 the force state loses its dilatation: t = 9 K omega e / m whatever theta is. With
// omega = delta/xi and m = pi delta^5, a bond's pair t_ij + t_ji is PMB's c s (laws/pmb.h: c from E
// with K = 2E/3), and the stable-step micromodulus is c itself.
TEST(LpsLaw, AtAQuarterPoissonRatioWithInverseInfluenceItIsPmb)
{
  const double youngs = 22.35e9, bulk = bulk_modulus(youngs, 0.25), shear = shear_modulus(youngs, 0.25);
  const double m = continuum_weighted_volume(Influence::inverse, horizon), c = micromodulus(youngs, horizon);
  for (const double xi : {0.3e-3, 0.9e-3, 1.5e-3})
    for (const double s : {-2e-3, 1e-4, 5e-4}) {
      const double omega = influence(Influence::inverse, xi, horizon), e = s * xi;
      // Any two dilatations of the two ends: they cancel at nu = 1/4.
      const double pair = force_state(bulk, shear, 3e-4, m, omega, xi, e) + force_state(bulk, shear, -7e-4, m, omega, xi, e);
      EXPECT_NEAR(pair / (c * s), 1.0, 1e-12);
    }
  EXPECT_NEAR(stable_step_micromodulus(bulk, shear, horizon) / c, 1.0, 1e-12);
}

// A small body (a 4 x 4 x 4 lattice block, families cut by its faces, partial volumes) deformed at
// random: the force on each point, sum_j V_i w_j (t_ij + t_ji) along the deformed bond, equals
// -dE/dx_i of E = sum_i V_i W_i by central differences. Tolerance 1e-6 of the largest force: the
// differences err by O(h^2 E''') with h = 1e-4 of the displacements' scale, ~1e-8, and round-off in
// E(x +- h) / (2h) by ~1e-16 |E| / h, below 1e-9 of the forces.
TEST(LpsLaw, ForcesAreTheNegativeGradientOfTheEnergy)
{
  const double dx = 0.5e-3, vol = dx * dx * dx, youngs = 70e9, nu = 0.33;
  const double bulk = bulk_modulus(youngs, nu), shear = shear_modulus(youngs, nu);
  std::vector<Vec> ref;
  for (int a = 0; a < 4; a++)
    for (int b = 0; b < 4; b++)
      for (int c = 0; c < 4; c++) ref.push_back({a * dx, b * dx, c * dx});
  const int n = static_cast<int>(ref.size());
  std::mt19937 random(7);
  std::uniform_real_distribution<double> jitter(-1e-3 * dx, 1e-3 * dx);
  std::vector<Vec> x = ref;
  for (Vec &p : x)
    for (double &v : p) v += jitter(random);

  for (const Influence kind : {Influence::uniform, Influence::inverse}) {
    auto bond_weight = [&](int i, int j) {
      Vec d{ref[j][0] - ref[i][0], ref[j][1] - ref[i][1], ref[j][2] - ref[i][2]};
      const double xi = norm(d);
      return xi > 0.0 ? partial_volume_factor(xi, horizon, dx) * vol : 0.0;
    };
    std::vector<double> m(n, 0.0);
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) {
        const double w = bond_weight(i, j);
        if (w == 0.0) continue;
        const double xi = norm({ref[j][0] - ref[i][0], ref[j][1] - ref[i][1], ref[j][2] - ref[i][2]});
        m[i] += weighted_volume_part(influence(kind, xi, horizon) * w, xi);
      }
    auto thetas = [&](const std::vector<Vec> &y) {
      std::vector<double> theta(n, 0.0);
      for (int i = 0; i < n; i++) {
        double sum = 0.0;
        for (int j = 0; j < n; j++) {
          const double w = bond_weight(i, j);
          if (w == 0.0) continue;
          const double xi = norm({ref[j][0] - ref[i][0], ref[j][1] - ref[i][1], ref[j][2] - ref[i][2]});
          const double r = norm({y[j][0] - y[i][0], y[j][1] - y[i][1], y[j][2] - y[i][2]});
          sum += dilatation_part(influence(kind, xi, horizon) * w, xi, r - xi);
        }
        theta[i] = dilatation(sum, m[i]);
      }
      return theta;
    };
    auto energy = [&](const std::vector<Vec> &y) {
      const std::vector<double> theta = thetas(y);
      double total = 0.0;
      for (int i = 0; i < n; i++) {
        double dev = 0.0;
        for (int j = 0; j < n; j++) {
          const double w = bond_weight(i, j);
          if (w == 0.0) continue;
          const double xi = norm({ref[j][0] - ref[i][0], ref[j][1] - ref[i][1], ref[j][2] - ref[i][2]});
          const double r = norm({y[j][0] - y[i][0], y[j][1] - y[i][1], y[j][2] - y[i][2]});
          dev += deviatoric_energy_part(influence(kind, xi, horizon) * w, r - xi, theta[i], xi);
        }
        total += vol * energy_density(bulk, shear, theta[i], m[i], dev);
      }
      return total;
    };
    // Analytic forces.
    const std::vector<double> theta = thetas(x);
    std::vector<Vec> force(n, Vec{0, 0, 0});
    double largest = 0.0;
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) {
        const double w = bond_weight(i, j);
        if (w == 0.0) continue;
        const double xi = norm({ref[j][0] - ref[i][0], ref[j][1] - ref[i][1], ref[j][2] - ref[i][2]});
        const Vec d{x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]};
        const double r = norm(d), omega = influence(kind, xi, horizon);
        // w_j = beta V_j, w_i = beta V_i: equal here (one volume), so V_i w_j = V_j w_i.
        const double pair = force_state(bulk, shear, theta[i], m[i], omega, xi, r - xi) +
            force_state(bulk, shear, theta[j], m[j], omega, xi, r - xi);
        for (int a = 0; a < 3; a++) force[i][a] += vol * w * pair * d[a] / r;
      }
    for (const Vec &f : force) largest = std::max(largest, norm(f));
    ASSERT_GT(largest, 0.0);
    const double h = 1e-4 * 1e-3 * dx;
    for (const int i : {0, 21, 42, 63})
      for (int a = 0; a < 3; a++) {
        std::vector<Vec> plus = x, minus = x;
        plus[i][a] += h;
        minus[i][a] -= h;
        const double numeric = -(energy(plus) - energy(minus)) / (2.0 * h);
        EXPECT_NEAR(force[i][a], numeric, 1e-6 * largest) << "point " << i << " axis " << a;
      }
  }
}

// The factored form the loops use, omega (xi P + e Q), is the force state, for any theta, m, nu.
TEST(LpsLaw, FactoredForceStateIsTheForceState)
{
  const double youngs = 70e9;
  for (const double nu : {-0.3, 0.1, 0.25, 0.33, 0.49})
    for (const double theta : {-2e-3, 0.0, 7e-4}) {
      const double bulk = bulk_modulus(youngs, nu), shear = shear_modulus(youngs, nu), m = 3.3e-13;
      const double omega = 1.7, xi = 0.9e-3, e = 4e-7;
      const double p = volumetric_coefficient(bulk, shear, theta, m), q = deviatoric_coefficient(shear, m);
      const double factored = omega * xi * pair_state_per_omega_xi(p, q, e / xi);
      const double direct = force_state(bulk, shear, theta, m, omega, xi, e);
      EXPECT_NEAR(factored, direct, 1e-12 * (std::fabs(direct) + omega * 15.0 * shear * std::fabs(e) / m));
    }
}

// The one-pass form of the deviatoric sum equals the sum of the deviatoric parts on a cut lattice
// family under a random deformation (round-off of the cancellation: 1e-10 of the squares' sum).
TEST(LpsLaw, DeviatoricSumFromSquaresIsTheSumOfTheDeviatoricParts)
{
  const double dx = 0.5e-3;
  std::mt19937 random(11);
  std::uniform_real_distribution<double> strain(-1e-3, 1e-3);
  double h[3][3];
  for (auto &row : h)
    for (double &v : row) v = strain(random);
  for (const Influence kind : {Influence::uniform, Influence::inverse}) {
    double m = 0.0, dil = 0.0, squares = 0.0;
    std::vector<std::pair<double, double>> bonds;    // (omega w, xi), e
    std::vector<double> ext;
    for (int a = -3; a <= 3; a++)
      for (int b = 0; b <= 3; b++)
        for (int c = -3; c <= 3; c++) {
          const Vec xi_v{a * dx, b * dx, c * dx};
          const double xi = norm(xi_v);
          const double beta = xi > 0.0 ? partial_volume_factor(xi, horizon, dx) : 0.0;
          if (beta == 0.0) continue;
          const double omega_w = influence(kind, xi, horizon) * beta * dx * dx * dx, e = norm(deformed(h, xi_v)) - xi;
          m += weighted_volume_part(omega_w, xi);
          dil += dilatation_part(omega_w, xi, e);
          squares += omega_w * e * e;
          bonds.push_back({omega_w, xi});
          ext.push_back(e);
        }
    const double theta = dilatation(dil, m);
    double direct = 0.0;
    for (size_t k = 0; k < bonds.size(); k++) direct += deviatoric_energy_part(bonds[k].first, ext[k], theta, bonds[k].second);
    EXPECT_NEAR(deviatoric_sum_from_squares(squares, theta, m), direct, 1e-10 * squares);
    EXPECT_GT(direct, 1e-3 * squares) << "a deformation with a deviatoric part";
  }
}
