// Unit tests for src/pd/pmb_rows.h (no LAMMPS): the lattice-row bond loop, on every instruction
// set this CPU has (portable, AVX2, AVX-512), against a plain scalar loop over the same bonds
// written from laws/pmb.h. The scene is a box of simple cubic points (spacing h, horizon 3 h, the
// decks' lattice), one row per lattice line along x, with holes where a partner is outside the
// box, 5% of the bonds broken before, and random displacements that stretch bonds to about 3 s0,
// so that some break in the sweep. Rows of 13 points end inside a vector (8 doubles, 16 floats);
// rows of 70 cross the 64-bond blocks of the portable and AVX2 loops.
#include "laws/pmb.h"
#include "pd/pmb_rows.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <set>
#include <vector>

using namespace PDEM;

namespace {

constexpr double h = 1e-3, s0 = 5e-3;

struct Scene {
  int points = 0, size = 0;    // lattice points; array length (holes' partners past the box, padding)
  RowBonds bonds;
  std::vector<double> ref[3], x[3], raise;
};

// L x M x N points, index i + L (j + M k); displacements up to 1.5 s0 h per component.
Scene lattice_scene(int L, int M, int N, double alpha, unsigned seed)
{
  Scene scene;
  scene.points = L * M * N;
  struct Offset {
    int a, b, c, d;
  };
  std::vector<Offset> family;
  for (int a = -3; a <= 3; a++)
    for (int b = -3; b <= 3; b++)
      for (int c = -3; c <= 3; c++) {
        const int d = a + L * (b + M * c);
        if (a * a + b * b + c * c <= 9 && d > 0) family.push_back({a, b, c, d});
      }
  std::sort(family.begin(), family.end(), [](const Offset &u, const Offset &v) { return u.d < v.d; });
  scene.size = scene.points + family.back().d + row_padding;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), chance(0.0, 1.0);
  for (int d = 0; d < 3; d++) scene.ref[d].assign(scene.size, 100.0), scene.x[d].assign(scene.size, 100.0);
  for (int k = 0; k < N; k++)
    for (int j = 0; j < M; j++)
      for (int i = 0; i < L; i++) {
        const int p = i + L * (j + M * k);
        const int site[3] = {i, j, k};
        for (int d = 0; d < 3; d++) {
          scene.ref[d][p] = site[d] * h;
          scene.x[d][p] = scene.ref[d][p] + 1.5 * s0 * h * unit(rng);
        }
      }
  // Past the partners of the holes, the padding that only the AVX-512 loop reads (past a row's
  // end): values that must not reach a sum, as a caller's arrays may hold there (its next block:
  // raises of points without bonds are inf).
  for (int p = scene.size - row_padding; p < scene.size; p++)
    for (int d = 0; d < 3; d++) scene.x[d][p] = std::numeric_limits<double>::quiet_NaN();
  scene.raise.assign(scene.size, HUGE_VAL);
  for (int p = 0; p < scene.points; p++) scene.raise[p] = 0.3 * s0 * unit(rng);
  RowBonds &bonds = scene.bonds;
  bonds.any_alpha = alpha > 0.0;
  for (int k = 0; k < N; k++)
    for (int j = 0; j < M; j++) {
      Row row;
      row.start = L * (j + M * k), row.length = L;
      row.first_offset = static_cast<int>(bonds.offsets.size()), row.noffsets = static_cast<int>(family.size());
      row.first_bond = bonds.size();
      for (const Offset &o : family) {
        const double xi = h * std::sqrt(double(o.a * o.a + o.b * o.b + o.c * o.c));
        // k = c beta V V xi: any positive constants, different per offset.
        RowOffset offset{o.d, 2.0e3 * xi * (1.0 + 0.1 * (o.d % 7)), 1.0 / xi, s0, alpha};
        const double bond[3] = {o.a * h, o.b * h, o.c * h};
        offset.set_reference(bond);
        bonds.offsets.push_back(offset);
        for (int i = 0; i < L; i++) {
          const bool inside = i + o.a >= 0 && i + o.a < L && j + o.b >= 0 && j + o.b < M && k + o.c >= 0 && k + o.c < N;
          bonds.intact.push_back(inside && chance(rng) > 0.05 ? 1 : 0);
        }
      }
      bonds.rows.push_back(row);
    }
  return scene;
}

// The sweep's results for one scene.
struct Result {
  std::vector<double> f[3], raise_next;
  std::vector<std::uint8_t> intact;
  std::set<std::pair<int, int>> over_limit;
  double energy = 0.0;
  double margin = HUGE_VAL;    // reference only: the smallest |s - limit| of an intact bond
};

constexpr double force_start = 0.25, raise_start = -std::numeric_limits<double>::infinity();

// The scalar loop: each intact slot's bond by laws/pmb.h, in double precision.
Result reference_sweep(const Scene &scene)
{
  Result out;
  for (int d = 0; d < 3; d++) out.f[d].assign(scene.size, force_start);
  out.raise_next.assign(scene.size, raise_start);
  out.intact = scene.bonds.intact;
  for (int r = 0; r < static_cast<int>(scene.bonds.rows.size()); r++) {
    const Row &row = scene.bonds.rows[r];
    for (int q = 0; q < row.noffsets; q++) {
      const RowOffset &o = scene.bonds.offsets[row.first_offset + q];
      for (int t = 0; t < row.length; t++) {
        std::uint8_t &flag = out.intact[row.first_bond + static_cast<long>(q) * row.length + t];
        if (!flag) continue;
        const int a = row.start + t, b = a + o.offset;
        double e[3], len2 = 0.0;
        for (int d = 0; d < 3; d++) e[d] = scene.x[d][b] - scene.x[d][a], len2 += e[d] * e[d];
        const double len = std::sqrt(len2);
        const double s = laws::stretch(len, 1.0 / o.inv_ref_length);
        double limit = o.crit_stretch;
        if (o.alpha > 0.0) {
          const double raise = -o.alpha * s;
          out.raise_next[a] = std::max(out.raise_next[a], raise);
          out.raise_next[b] = std::max(out.raise_next[b], raise);
          limit += std::min(scene.raise[a], scene.raise[b]);
        }
        out.margin = std::min(out.margin, std::fabs(s - limit));
        if (laws::bond_breaks(s, limit)) {
          flag = 0;
          out.over_limit.insert({r, q});
          continue;
        }
        const double force = laws::bond_force(o.stiffness_length * o.inv_ref_length, s);
        for (int d = 0; d < 3; d++) out.f[d][a] += force * e[d] / len, out.f[d][b] -= force * e[d] / len;
        out.energy += laws::bond_energy(o.stiffness_length, s);
      }
    }
  }
  return out;
}

// row_bond_forces in double (Real = double: positions) or mixed precision (float: displacements).
template <class Real> Result row_sweep(const Scene &scene, RowIsa isa)
{
  std::vector<Real> x[3], f[3];
  for (int d = 0; d < 3; d++) {
    x[d].resize(scene.size);
    for (int p = 0; p < scene.size; p++)
      x[d][p] = std::is_same_v<Real, float> ? static_cast<Real>(scene.x[d][p] - scene.ref[d][p])
                                            : static_cast<Real>(scene.x[d][p]);
    f[d].assign(scene.size, Real(force_start));
  }
  std::vector<Real> raise(scene.raise.begin(), scene.raise.end()), raise_next(scene.size, Real(raise_start));
  std::conditional_t<std::is_same_v<Real, float>, RowPointsMixed, RowPoints> p{
      x[0].data(), x[1].data(), x[2].data(), f[0].data(), f[1].data(), f[2].data()};
  if (scene.bonds.any_alpha) p.raise = raise.data(), p.raise_next = raise_next.data();
  RowBonds bonds = scene.bonds;
  std::vector<std::pair<int, int>> over;
  Result out;
  out.energy = row_bond_forces(bonds, p, over, true, isa);
  for (int d = 0; d < 3; d++) out.f[d].assign(f[d].begin(), f[d].end());
  out.raise_next.assign(raise_next.begin(), raise_next.end());
  out.intact = bonds.intact;
  out.over_limit.insert(over.begin(), over.end());
  EXPECT_EQ(out.over_limit.size(), over.size()) << "each (row, offset) reported once";
  return out;
}

double largest_bond_force_constant(const Scene &scene)
{
  double k = 0.0;
  for (const RowOffset &o : scene.bonds.offsets) k = std::max(k, o.stiffness_length * o.inv_ref_length);
  return k;
}

// Compares a sweep with the reference: break decisions exactly (no bond is within `margin` of its
// limit), forces to force_tol * k/xi (max), raises to raise_tol, energy to energy_tol of itself;
// the arrays past the scene's points (holes' partners, padding) unchanged.
void expect_matches(const Scene &scene, const Result &got, const Result &want, double force_tol, double raise_tol,
                    double energy_tol)
{
  EXPECT_EQ(got.over_limit, want.over_limit);
  long differ = 0;
  for (size_t k = 0; k < want.intact.size(); k++) differ += got.intact[k] != want.intact[k];
  EXPECT_EQ(differ, 0) << "intact flags that differ";
  const double k_max = largest_bond_force_constant(scene);
  double worst_force = 0.0, worst_raise = 0.0;
  for (int p = 0; p < scene.size; p++) {
    for (int d = 0; d < 3; d++) worst_force = std::max(worst_force, std::fabs(got.f[d][p] - want.f[d][p]));
    if (std::isinf(want.raise_next[p])) EXPECT_EQ(got.raise_next[p], want.raise_next[p]) << "point " << p;
    else worst_raise = std::max(worst_raise, std::fabs(got.raise_next[p] - want.raise_next[p]));
  }
  EXPECT_LE(worst_force, force_tol * k_max);
  EXPECT_LE(worst_raise, raise_tol);
  EXPECT_NEAR(got.energy, want.energy, energy_tol * want.energy);
  for (int p = scene.points; p < scene.size; p++)
    for (int d = 0; d < 3; d++) ASSERT_EQ(got.f[d][p], force_start) << "force past the points, at " << p;
}

std::vector<RowIsa> available_isas()
{
  std::vector<RowIsa> isas;
  for (RowIsa isa : {RowIsa::portable, RowIsa::avx2, RowIsa::avx512})
    if (row_isa_available(isa)) isas.push_back(isa);
  return isas;
}

struct Case {
  int L, M, N;
  double alpha;
};
const Case cases[] = {{13, 7, 7, 0.0}, {13, 7, 7, 0.25}, {70, 4, 7, 0.25}};

}    // namespace

// Double precision. A bond's force is (k/xi) s along the bond; the loops differ from the
// reference in the last bits of r (AVX-512: the Newton-refined 1/r is within 2 ulp), so in s by
// at most 4 ulp of 1 (9e-16) and in each bond's force by 9e-16 (k/xi); a point sums at most 122
// bonds: 1e-13 (k/xi)max is that worst case (measured: 2.2e-15). Raises, -alpha s: 1e-15 (the
// bound 2.2e-16; measured 1e-16). Energy, sum 1/2 k s^2 over ~3e4 bonds: 1e-12 of itself
// (measured 5e-15).
TEST(PmbRows, EveryInstructionSetGivesTheScalarLoopsForces)
{
  const std::vector<RowIsa> isas = available_isas();
  ASSERT_FALSE(isas.empty());
  for (const Case &c : cases) {
    const Scene scene = lattice_scene(c.L, c.M, c.N, c.alpha, 11);
    const Result want = reference_sweep(scene);
    ASSERT_GT(want.over_limit.size(), 10u) << "the scene must break bonds in the sweep";
    ASSERT_GT(want.margin, 1e-12) << "a bond at its limit to round-off: choose another seed";
    for (RowIsa isa : isas) {
      SCOPED_TRACE(std::string(row_isa_name(isa)) + ", rows of " + std::to_string(c.L) + ", alpha " +
                   std::to_string(c.alpha));
      expect_matches(scene, row_sweep<double>(scene, isa), want, 1e-13, 1e-15, 1e-12);
    }
  }
}

// Mixed precision (pmb_rows.h): single-precision displacements (|u| <= 1.5 s0 h here) give s to
// about 1e-7 of itself plus 6e-8 |u|/xi: 2e-9 absolute at s = 3 s0, so each bond's force to
// 2e-9 (k/xi) and a point's sum of 122 bonds to 3e-7 at worst: the tolerance (measured: 2.8e-8).
// No bond of the scene is within 1e-7 of its limit, so every break decision is the reference's.
// Raises, -alpha s: 1e-8 (measured 1e-9); energy to 1e-6 of itself (measured 1.9e-7).
TEST(PmbRows, EveryInstructionSetInMixedPrecisionFollowsTheScalarLoop)
{
  for (const Case &c : cases) {
    const Scene scene = lattice_scene(c.L, c.M, c.N, c.alpha, 11);
    const Result want = reference_sweep(scene);
    ASSERT_GT(want.margin, 1e-7) << "a bond within single-precision reach of its limit: choose another seed";
    for (RowIsa isa : available_isas()) {
      SCOPED_TRACE(std::string(row_isa_name(isa)) + ", rows of " + std::to_string(c.L) + ", alpha " +
                   std::to_string(c.alpha));
      expect_matches(scene, row_sweep<float>(scene, isa), want, 3e-7, 1e-8, 1e-6);
    }
  }
}

// The best instruction set is one the CPU has; the portable loop is always there. Names map to
// instruction sets both ways (PDEM_ROWS_ISA).
TEST(PmbRows, TheChosenInstructionSetIsAvailable)
{
  EXPECT_TRUE(row_isa_available(RowIsa::portable));
  EXPECT_TRUE(row_isa_available(best_row_isa()));
  for (RowIsa isa : {RowIsa::portable, RowIsa::avx2, RowIsa::avx512}) {
    RowIsa named = RowIsa::portable;
    EXPECT_TRUE(row_isa_named(row_isa_name(isa), named));
    EXPECT_EQ(named, isa);
    // The tests above cover only the loops this CPU has: say which they left out.
    if (!row_isa_available(isa)) std::printf("not tested on this CPU: the %s row loop\n", row_isa_name(isa));
  }
  RowIsa kept = RowIsa::avx2;
  EXPECT_FALSE(row_isa_named("AVX512", kept));
  EXPECT_EQ(kept, RowIsa::avx2);
  std::printf("row loop on this CPU: %s\n", row_isa_name(best_row_isa()));
}
