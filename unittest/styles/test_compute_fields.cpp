// compute pdem/fields/atom against motions whose fields are known: an affine map (F and strain in
// closed form), a uniaxial-stress stretch (bond-based PD's linear-elastic limit, and the stress
// definition summed here by brute force), a sphere pressed on a plate (action = reaction), and a
// point whose bonds all broke (the defined output).
#include "lammps_session.h"

#include "laws/pmb.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <string>
#include <vector>

using PDEM::test::LammpsSession;

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double E = 22.35e9, rho = 2200.0, dx = 0.001, delta = 0.0030001;

// A simple cubic PD block of (n+1)^3 points, spacing 1 mm, critical stretch s0 (by default
// unbreakable), and the compute `f` with the values asked for.
std::string block(int n, const std::string &values, const std::string &preamble = "", double s0 = 1.0)
{
  return fmt::format(R"({3}
units si
atom_style peri
atom_modify map array
boundary s s s
lattice sc {0}
region box block 0 {1} 0 {1} 0 {1}
create_box 1 box
create_atoms 1 box
set group all volume {4}
set group all mass {5}
pair_style pdem/pmb {6}
pair_coeff 1 1 E {7} rho {8} s0 {9}
fix nve all nve
compute f all pdem/fields/atom {2}
run 0
)",
                     dx, n, values, preamble, dx * dx * dx, rho * dx * dx * dx, delta, E, rho, s0);
}

// Moves every point by (G X) with X its position when this is called: x -> (I + G) x.
std::string affine_move(const Eigen::Matrix3d &G)
{
  std::string s = "fix ref all store/state 0 x y z\n";
  const char *axis[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; a++)
    s += fmt::format("variable d{} atom {}*f_ref[1]+{}*f_ref[2]+{}*f_ref[3]\n", axis[a], G(a, 0), G(a, 1), G(a, 2));
  return s + "displace_atoms all move v_dx v_dy v_dz units box\nunfix ref\nrun 0\n";
}

// The compute's `ncols` columns, each per atom in ID order.
std::vector<std::vector<double>> columns(LammpsSession &lmp, int ncols)
{
  const auto flat = lmp.gather("c_f", ncols);
  std::vector<std::vector<double>> out(ncols, std::vector<double>(flat.size() / ncols));
  for (size_t i = 0; i < flat.size() / ncols; i++)
    for (int c = 0; c < ncols; c++) out[c][i] = flat[i * ncols + c];
  return out;
}

}    // namespace

// Any affine motion, a finite rotation included: F = F0 and E = 1/2 (F0^T F0 - I) at every point,
// surface points too (the least-squares fit of a family reproduces linear fields exactly, whether
// the family is complete or cut by the surface). Tolerance: round-off, 1e-12 on O(1) entries.
TEST(ComputeFields, AffineMotionGivesTheImposedGradientEverywhere)
{
  LammpsSession lmp;
  lmp.run(block(6, "F strain valid"));
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 2).normalized()).toRotationMatrix();
  Eigen::Matrix3d U;
  U << 1.002, 3e-4, -1e-4, 3e-4, 0.999, 2e-4, -1e-4, 2e-4, 1.001;
  const Eigen::Matrix3d F0 = R * U;
  lmp.run(affine_move(F0 - Eigen::Matrix3d::Identity()));
  const auto all = columns(lmp, 9 + 6 + 1);
  const std::vector<std::vector<double>> F(all.begin(), all.begin() + 9), strain(all.begin() + 9, all.begin() + 15),
      valid(all.begin() + 15, all.end());
  const Eigen::Matrix3d E0 = 0.5 * (F0.transpose() * F0 - Eigen::Matrix3d::Identity());
  const double E0v[6] = {E0(0, 0), E0(1, 1), E0(2, 2), E0(0, 1), E0(0, 2), E0(1, 2)};
  double worst_F = 0.0, worst_E = 0.0;
  for (size_t i = 0; i < valid[0].size(); i++) {
    EXPECT_EQ(valid[0][i], 1.0) << "atom " << i + 1;
    for (int k = 0; k < 9; k++) worst_F = std::max(worst_F, std::fabs(F[k][i] - F0(k / 3, k % 3)));
    for (int k = 0; k < 6; k++) worst_E = std::max(worst_E, std::fabs(strain[k][i] - E0v[k]));
  }
  EXPECT_LT(worst_F, 1e-12);
  EXPECT_LT(worst_E, 1e-12);
  EXPECT_EQ(lmp.global_compute("f"), 0.0) << "no singular shape tensor in a full block";
  if (lmp.rank() == 0) std::printf("affine motion: max |F - F0| %.2e, max |E - E0| %.2e\n", worst_F, worst_E);
}

namespace {

// Uniaxial-stress stretch of a 14 mm cube: u = eps (x, -nu y, -nu z) about its centre, nu = 1/4.
constexpr double eps = 1e-4, nu = 0.25;
constexpr int cube = 14;

Eigen::Matrix3d uniaxial_gradient()
{
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  G(0, 0) = eps, G(1, 1) = -nu * eps, G(2, 2) = -nu * eps;
  return G;
}

std::vector<std::vector<double>> stretched_cube_stress(LammpsSession &lmp, const std::string &preamble)
{
  lmp.run(block(cube, "stress vonmises principal", preamble));
  lmp.run(affine_move(uniaxial_gradient()));
  return columns(lmp, 6 + 1 + 3);
}

}    // namespace

// sigma_i = 1/(2 V_i) sum_j f_ij (x) y_ij over the intact family.
//  (a) Every point, against the same definition summed here from the positions, independently of
//      the plugin's bond list: equal to round-off (1e-9 of E eps: sums of ~100 bonds of relative
//      error 1e-16, each stretch carrying 1e-16/eps).
//  (b) Interior points (complete families), against the bond-based PD prediction for this lattice:
//      the linear lattice sum sigma = 1/2 c sum_n beta V (n.eps.n) n (x) xi_n over the lattice
//      vectors of a complete family, formed here from the lattice alone. Tolerance 1e-3 of E eps:
//      the linearisation error of stretch and bond direction is O(eps) = 1e-4 relative.
//  (c) That prediction against the continuum limit of bond-based PD, linear elasticity with
//      nu = 1/4 (sigma_xx = E eps, no lateral stress for this motion). A 3-spacing lattice sum
//      misses the integral by a few per cent; the test prints the excess and allows 10%.
TEST(ComputeFields, BondForceStressMatchesItsDefinitionAndThePDPrediction)
{
  LammpsSession lmp;
  const auto s = stretched_cube_stress(lmp, "");
  const auto x = lmp.gather("x", 3), x0 = lmp.gather("x0", 3);
  const size_t n = x.size() / 3;
  const double c = 12.0 * E / (pi * std::pow(delta, 4)), V = dx * dx * dx, scale = E * eps;

  // (b) the lattice prediction for a complete family.
  const Eigen::Matrix3d strain = uniaxial_gradient();
  Eigen::Matrix3d predicted = Eigen::Matrix3d::Zero();
  for (int a = -4; a <= 4; a++)
    for (int b = -4; b <= 4; b++)
      for (int k = -4; k <= 4; k++) {
        if (!a && !b && !k) continue;
        const Eigen::Vector3d xi = dx * Eigen::Vector3d(a, b, k);
        const double beta = PDEM::laws::partial_volume_factor(xi.norm(), delta, dx);
        if (beta <= 0.0) continue;
        const Eigen::Vector3d unit = xi.normalized();
        predicted += 0.5 * c * beta * V * unit.dot(strain * unit) * unit * xi.transpose();
      }

  double worst_definition = 0.0, worst_prediction = 0.0, worst_vm = 0.0;
  int interior = 0;
  for (size_t i = 0; i < n; i++) {
    Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
    for (size_t j = 0; j < n; j++) {
      if (j == i) continue;
      const Eigen::Vector3d xi(x0[3 * j] - x0[3 * i], x0[3 * j + 1] - x0[3 * i + 1], x0[3 * j + 2] - x0[3 * i + 2]);
      const double r0 = xi.norm();
      const double beta = PDEM::laws::partial_volume_factor(r0, delta, dx);
      if (beta <= 0.0) continue;
      const Eigen::Vector3d y(x[3 * j] - x[3 * i], x[3 * j + 1] - x[3 * i + 1], x[3 * j + 2] - x[3 * i + 2]);
      const double stretch = (y.norm() - r0) / r0;
      // Real force of the bond on i: c s beta V_i V_j along y.
      const Eigen::Vector3d f = c * stretch * beta * V * V * y.normalized();
      sigma += 0.5 / V * f * y.transpose();
    }
    const double mine[6] = {sigma(0, 0), sigma(1, 1), sigma(2, 2), sigma(0, 1), sigma(0, 2), sigma(1, 2)};
    for (int k = 0; k < 6; k++) worst_definition = std::max(worst_definition, std::fabs(s[k][i] - mine[k]) / scale);
    // Complete families: a horizon (3 spacings) or more from every face.
    bool inside = true;
    for (int d = 0; d < 3; d++) inside = inside && x0[3 * i + d] > 3 * dx - 1e-9 && x0[3 * i + d] < (cube - 3) * dx + 1e-9;
    if (!inside) continue;
    interior++;
    const double lattice[6] = {predicted(0, 0), predicted(1, 1), predicted(2, 2),
                               predicted(0, 1), predicted(0, 2), predicted(1, 2)};
    for (int k = 0; k < 6; k++) worst_prediction = std::max(worst_prediction, std::fabs(s[k][i] - lattice[k]) / scale);
    // Near-uniaxial: von Mises and the largest principal value are close to sigma_xx.
    const double lateral = std::max(std::fabs(s[1][i]), std::fabs(s[2][i]));
    worst_vm = std::max({worst_vm, (std::fabs(s[6][i] - s[0][i]) - lateral) / scale, (std::fabs(s[7][i] - s[0][i]) - lateral) / scale});
  }
  EXPECT_LT(worst_definition, 1e-9);
  // The same values through a thermo-style reduction (compute reduce over the per-atom array).
  lmp.run("compute vmmax all reduce max c_f[7]\nthermo_style custom step c_vmmax\nrun 0");
  EXPECT_EQ(lmp.global_compute("vmmax"), *std::max_element(s[6].begin(), s[6].end()));
  EXPECT_EQ(interior, 9 * 9 * 9);
  EXPECT_LT(worst_prediction, 1e-3);
  EXPECT_LT(worst_vm, 1e-3) << "von Mises and sigma_1 differ from sigma_xx by no more than the lateral stress";
  // (c)
  const double excess = predicted(0, 0) / scale - 1.0, lateral = std::max(std::fabs(predicted(1, 1)), std::fabs(predicted(2, 2))) / scale;
  EXPECT_LT(std::fabs(excess), 0.10);
  EXPECT_LT(lateral, 0.10);
  if (lmp.rank() == 0)
    std::printf("uniaxial stress: definition %.2e, interior vs lattice prediction %.2e (of E eps); lattice "
                "prediction vs continuum: sigma_xx %+.4f, lateral %.4f of E eps\n",
                worst_definition, worst_prediction, excess, lateral);
}

// The same stretched cube on 1 rank and on every rank (newton on/off): the same fields to round-off
// (bond sums in another order: 1e-12 of E eps).
TEST(ComputeFields, OneAndTwoRanksAgree)
{
  const int np = LammpsSession::world_size();
  if (np != 2) GTEST_SKIP() << "runs under mpirun -np 2 (ctest test_compute_fields_np2)";
  PDEM::test::compare_one_and_all_ranks(
      [](LammpsSession &lmp, const std::string &preamble) {
        // create_atoms numbers the points in another order on another processor grid: compare
        // point by point in the order of their reference positions.
        const auto fields = stretched_cube_stress(lmp, preamble);
        const auto x0 = lmp.gather("x0", 3);
        std::vector<size_t> order(x0.size() / 3);
        for (size_t i = 0; i < order.size(); i++) order[i] = i;
        std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
          return std::lexicographical_compare(&x0[3 * a], &x0[3 * a + 3], &x0[3 * b], &x0[3 * b + 3]);
        });
        std::vector<std::vector<double>> sorted(fields.size());
        for (size_t k = 0; k < fields.size(); k++)
          for (size_t i : order) sorted[k].push_back(fields[k][i]);
        return sorted;
      },
      [](const std::vector<std::vector<double>> &serial, const std::vector<std::vector<double>> &parallel,
         const std::string &newton) {
        double worst = 0.0;
        size_t where[2] = {0, 0};
        for (size_t k = 0; k < serial.size(); k++)
          for (size_t i = 0; i < serial[k].size(); i++) {
            const double d = std::fabs(serial[k][i] - parallel[k][i]) / (E * eps);
            if (d > worst) worst = d, where[0] = k, where[1] = i;
          }
        EXPECT_LT(worst, 1e-12) << newton << ": column " << where[0] + 1 << " of point " << where[1] + 1 << ": "
                                << serial[where[0]][where[1]] << " on 1 rank, " << parallel[where[0]][where[1]];
      });
}

// A point whose bonds have all broken has no family: F = I, strain and stress 0, valid 0, counted
// once in the compute's scalar; no NaN anywhere.
TEST(ComputeFields, PointWithAllBondsBrokenGivesTheDefinedOutput)
{
  LammpsSession lmp;
  lmp.run(block(4, "F strain stress vonmises principal valid", "", 0.01));
  // Atom 1 (a corner) leaves, 2 cm away: every bond of it stretches past s0 and breaks.
  lmp.run("group one id 1\ndisplace_atoms one move -0.02 0 0 units box\nrun 1");
  const auto all = columns(lmp, 9 + 6 + 6 + 1 + 3 + 1);
  for (size_t k = 0; k < all.size(); k++)
    for (size_t i = 0; i < all[k].size(); i++) ASSERT_TRUE(std::isfinite(all[k][i])) << "column " << k + 1;
  for (int k = 0; k < 9; k++) EXPECT_EQ(all[k][0], (k % 4 == 0) ? 1.0 : 0.0) << "F of atom 1, entry " << k;
  for (int k = 9; k < 25; k++) EXPECT_EQ(all[k][0], 0.0) << "column " << k + 1 << " of atom 1";
  EXPECT_EQ(all[25][0], 0.0) << "atom 1 is not valid";
  EXPECT_EQ(all[25][1], 1.0) << "its neighbour still is";
  EXPECT_EQ(lmp.global_compute("f"), 1.0);
}

// A sphere pressed into a PD plate: the forces the points receive from it sum to minus the force
// on the sphere (its only force), with friction and damping on. Tolerance: round-off of a sum of
// a few dozen contact forces, 1e-12 of the total.
TEST(ComputeFields, ContactForcesOnThePlateBalanceTheSphere)
{
  LammpsSession lmp;
  lmp.run(PDEM::test::pd_deck_header("hybrid sphere peri", "multi") + R"(lattice sc 0.001
region box block -1 11 -1 11 -1 12
region plate block 0 10 0 10 0 2
create_box 2 box
neigh_modify collection/type 2 1 2
create_atoms 1 region plate
set type 1 diameter 0.001
set type 1 volume 1e-9
set type 1 mass 2.2e-6
create_atoms 2 single 0.0051 0.0049 0.004505 units box
set type 2 diameter 0.004
set type 2 density 7833
set type 2 volume 1.0
velocity all set 0 0 0 units box
set type 2 vx 0.3 vz -2.0
pair_style hybrid/overlay pdem/pmb 0.0030001 pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E 22.35e9 rho 2200 s0 1.0
pair_coeff 1 2 pdem/hertz/mindlin E 22.35e9 205e9 nu 0.25 0.3 restitution 0.7 friction 0.3
pair_coeff 2 2 pdem/hertz/mindlin E 205e9 nu 0.3
fix nve all nve/sphere
compute f all pdem/fields/atom contact
timestep 1e-8
run 1000
)");
  const auto contact = columns(lmp, 3);
  const auto f = lmp.gather("f", 3);
  const size_t sphere = contact[0].size() - 1;
  for (int d = 0; d < 3; d++) {
    double on_plate = 0.0;
    for (size_t i = 0; i < sphere; i++) on_plate += contact[d][i];
    const double on_sphere = f[3 * sphere + d];
    EXPECT_NEAR(on_plate, -on_sphere, 1e-12 * std::fabs(f[3 * sphere + 2])) << "component " << d;
    if (lmp.rank() == 0) std::printf("contact component %d: plate %.9g N, sphere %.9g N\n", d, on_plate, on_sphere);
  }
  EXPECT_GT(f[3 * sphere + 2], 1.0) << "the sphere is in contact (pushed up by > 1 N)";
}

TEST(ComputeFields, BadInputGivesClearErrors)
{
  const std::string plate = block(2, "F").substr(0, block(2, "F").find("compute f"));
  PDEM::test::expect_errors(plate, {
      {"compute g all pdem/fields/atom", "no values given"},
      {"compute g all pdem/fields/atom stress tension", "unknown value 'tension'"},
      {"compute g all pdem/fields/atom F F", "value 'F' is given twice"},
      {"compute g all pdem/fields/atom contact\nrun 0", "value 'contact' needs pair style pdem/hertz/mindlin"},
      {"compute g all pdem/fields/atom stress\nthermo_style custom step c_g\nrun 0", "needs one of the values F"},
  });
  PDEM::test::expect_errors("units si\natom_style peri\nregion b block 0 1 0 1 0 1\ncreate_box 1 b\n"
                            "pair_style zero 0.001\npair_coeff * *\n",
                            {{"compute g all pdem/fields/atom F\nrun 0", "needs pair style pdem/pmb"}});
}
