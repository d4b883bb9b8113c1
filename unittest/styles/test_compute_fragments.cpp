// compute pdem/fragments on hand-built bodies whose components, counts and masses follow from the
// construction: a bar cut in two plus three loose points, a snake whose smallest label must cross
// the rank boundary five times, an impact that erodes a block (mass conservation at every output),
// on 1 and 2 ranks.
#include "lammps_session.h"

#include "library.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

using PDEM::test::LammpsSession;

namespace {

constexpr double dx = 0.001, V = 1e-9, rho = 2200.0, m = rho * V;    // every PD point: 2.2e-6 kg
constexpr double delta = 2.0001 * dx;    // partial_volume no: a family is every point within 2 dx

// Entries of the global vector (c_ID[k] in a deck is entry k-1 here).
enum {
  BODIES, FRAGMENTS, LOOSE, MAIN_MASS, MAIN_POINTS, MAIN_LABEL, TOTAL, ERODED, FRAGMENT_MASS, DEBRIS_MASS,
  LARGEST_FRAGMENT, DAMAGED_ATTACHED, NVALUES
};

// Masses are sums of at most 500 equal terms: round-off below 500 * 1.1e-16 ~ 6e-14 relative.
// The tolerance, 1e-12 of the mass of 300 points (6.6e-16 kg), covers that and the other summation
// order on 2 ranks, and is ten orders of magnitude below the mass of one point.
constexpr double mass_tol = 1e-12 * 300 * m;

std::string pd_preamble(const std::string &preamble, const std::string &box, const std::string &boundary = "s s s")
{
  return fmt::format(R"({}
units si
atom_style peri
atom_modify map array
boundary {}
lattice sc {}
{}
)",
                     preamble, boundary, dx, box);
}

std::string pd_material(double s0 = 1e-3)
{
  return fmt::format("set group all volume {}\nset group all mass {}\npair_style pdem/pmb {} partial_volume no\n"
                     "pair_coeff 1 1 E 22.35e9 rho {} s0 {}\n",
                     V, m, delta, rho, s0);
}

// A 12 x 4 x 6 bar (288 points, lattice sites 0..11, 0..3, 0..5) and three points at z = 20 dx,
// 5 dx apart and 14 dx above the bar: farther than the horizon from everything.
std::string cut_bar_scene(const std::string &preamble, double damage_threshold)
{
  return pd_preamble(preamble, "region box block 0 12 0 4 0 30\ncreate_box 1 box") + R"(
region bar block -0.5 11.5 -0.5 3.5 -0.5 5.5
create_atoms 1 region bar
create_atoms 1 single 0.001 0.001 0.020 units box
create_atoms 1 single 0.006 0.001 0.020 units box
create_atoms 1 single 0.011 0.001 0.020 units box
)" + pd_material() +
      fmt::format("compute frag all pdem/fragments damage_threshold {}\n"
                  "dump labels all custom 1000 /dev/null c_frag\nthermo_style custom step c_frag[*]\n"
                  "thermo_modify norm no\n",
                  damage_threshold);
}

// Families are built at `run 0`; the upper four layers (z >= 2 dx, 192 points) then move up by
// 0.1 dx, which stretches every bond crossing the plane z = 1.5 dx by more than 1% (critical
// stretch 0.1%): they break at the next `run 0`, and no other bond changes length.
const std::string cut = fmt::format("run 0\nregion top block INF INF INF INF 1.5 5.5\ngroup top region top\n"
                                    "displace_atoms top move 0 0 {} units box\nrun 0\n",
                                    0.1 * dx);

// A snake of five arms along x (16 x 2 x 2 points each, at z = 0, 5, 10, 15, 20 dx: 4 dx gaps,
// beyond the horizon), joined by 2 x 2 x 3 connectors alternately at the right end (x = 14, 15)
// and the left end (x = 0, 1): 5*64 + 4*12 = 368 points, one body. Split along x on 2 ranks, each
// arm crosses the rank boundary, so the smallest label has to travel left-right-left... through
// five rank crossings.
constexpr int snake_points = 5 * 16 * 2 * 2 + 4 * 2 * 2 * 3;
std::string snake(const std::string &preamble)
{
  std::string regions, names;
  for (int k = 0; k < 5; k++) {
    regions += fmt::format("region arm{} block -0.5 15.5 -0.5 1.5 {} {}\n", k, 5 * k - 0.5, 5 * k + 1.5);
    names += fmt::format(" arm{}", k);
  }
  for (int k = 0; k < 4; k++) {
    const double x0 = (k % 2 == 0) ? 13.5 : -0.5;
    regions += fmt::format("region link{} block {} {} -0.5 1.5 {} {}\n", k, x0, x0 + 2, 5 * k + 1.5, 5 * k + 4.5);
    names += fmt::format(" link{}", k);
  }
  return pd_preamble(preamble, "region box block -1 17 -1 3 -1 23\ncreate_box 1 box") + regions +
      "region snake union 9" + names + "\ncreate_atoms 1 region snake\n" + pd_material() +
      "compute frag all pdem/fragments\ndump labels all custom 1000 /dev/null c_frag\n"
      "thermo_style custom step c_frag[*]\nrun 0\n";
}

std::vector<double> values_of(LammpsSession &lmp)
{
  std::vector<double> v(NVALUES);
  for (int k = 0; k < NVALUES; k++) v[k] = lmp.global_compute("frag", k);
  return v;
}

// The local array (label, points, mass per body), all ranks' rows; collective over the session.
struct BodyRow {
  double label, points, mass;
};
std::vector<BodyRow> bodies_of(LammpsSession &lmp, MPI_Comm comm)
{
  auto *rows = static_cast<int *>(lammps_extract_compute(lmp.handle(), "frag", LMP_STYLE_LOCAL, LMP_SIZE_ROWS));
  auto **array =
      static_cast<double **>(lammps_extract_compute(lmp.handle(), "frag", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY));
  const int n = rows ? *rows : 0;
  std::vector<double> mine;
  for (int r = 0; r < n; r++) mine.insert(mine.end(), {array[r][0], array[r][1], array[r][2]});
  int np = 1;
  MPI_Comm_size(comm, &np);
  std::vector<int> counts(np), offsets(np, 0);
  const int count = static_cast<int>(mine.size());
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  for (int p = 1; p < np; p++) offsets[p] = offsets[p - 1] + counts[p - 1];
  std::vector<double> all(offsets[np - 1] + counts[np - 1]);
  MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, comm);
  std::vector<BodyRow> out;
  for (size_t k = 0; k < all.size(); k += 3) out.push_back({all[k], all[k + 1], all[k + 2]});
  std::sort(out.begin(), out.end(), [](const BodyRow &a, const BodyRow &b) { return a.label < b.label; });
  return out;
}

// Which body each point belongs to, from the labels, as the index (in lattice-site order) of the
// body's first point: independent of atom IDs, which differ with the number of ranks.
std::vector<int> partition_by_site(const std::vector<double> &x, const std::vector<double> &labels)
{
  const size_t n = labels.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](size_t i) {
    return std::make_tuple(std::lround(x[3 * i + 2] / (0.01 * dx)), std::lround(x[3 * i + 1] / (0.01 * dx)),
                           std::lround(x[3 * i] / (0.01 * dx)));
  };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key(a) < key(b); });
  std::map<double, int> first;
  std::vector<int> body;
  for (size_t k = 0; k < n; k++) {
    const double l = labels[order[k]];
    if (!first.count(l)) first[l] = static_cast<int>(k);
    body.push_back(first[l]);
  }
  return body;
}

// Brute force over the reference positions: the broken share of each point's family when every
// bond crossing z = cut breaks (equal volumes, no partial volumes: a count ratio).
std::vector<double> damage_after_cut(const std::vector<double> &x0, double cut)
{
  const size_t n = x0.size() / 3;
  std::vector<double> damage(n, 0.0);
  for (size_t i = 0; i < n; i++) {
    int family = 0, crossing = 0;
    for (size_t j = 0; j < n; j++) {
      if (j == i) continue;
      double r2 = 0.0;
      for (int d = 0; d < 3; d++) r2 += std::pow(x0[3 * j + d] - x0[3 * i + d], 2);
      if (std::sqrt(r2) > delta) continue;
      family++;
      crossing += (x0[3 * i + 2] < cut) != (x0[3 * j + 2] < cut);
    }
    damage[i] = family ? double(crossing) / family : 0.0;
  }
  return damage;
}

}    // namespace

// The cut bar: two bodies of 96 and 192 points and three loose points, with masses, labels and
// the damaged mass still attached all derived from the construction.
TEST(ComputeFragments, CutBarAndThreeLoosePoints)
{
  const double threshold = 0.2;
  LammpsSession lmp;
  lmp.run(cut_bar_scene("processors * 1 1", threshold));
  const auto x0 = lmp.gather("x", 3);    // reference positions (IDs follow the creation on this many ranks)
  ASSERT_EQ(lmp.natoms(), 291);
  lmp.run(cut);

  // The bodies by construction: bottom (z < 1.5 dx), top (1.5 dx < z < 6 dx), each loose point.
  const int n = 291;
  auto body_of = [&](int i) { const double z = x0[3 * i + 2]; return z < 1.5 * dx ? 0 : z < 6 * dx ? 1 : 2 + i; };
  std::map<int, int> smallest_id, size;
  for (int i = 0; i < n; i++) {
    const int b = body_of(i);
    size[b]++;
    if (!smallest_id.count(b)) smallest_id[b] = i + 1;    // IDs ascend with i
  }
  ASSERT_EQ(size[0], 96);
  ASSERT_EQ(size[1], 192);
  ASSERT_EQ(size.size(), 5u);

  // Damage of the top points by brute force; the threshold must not sit on any value (margin 1e-6,
  // far above the round-off of the code's volume sums, ~1e-15).
  const auto damage = damage_after_cut(x0, 1.5 * dx);
  int damaged_top = 0;
  for (int i = 0; i < n; i++) {
    EXPECT_GT(std::fabs(damage[i] - threshold), 1e-6);
    if (body_of(i) == 1 && damage[i] > threshold) damaged_top++;
  }
  EXPECT_EQ(damaged_top, 48) << "the bottom layer of the top body (12 x 4 points) has 10 of ~32 bonds cut";

  const auto v = values_of(lmp);
  EXPECT_EQ(v[BODIES], 5);
  EXPECT_EQ(v[FRAGMENTS], 1);    // min_points 2: the 96-point body; the loose points are debris
  EXPECT_EQ(v[LOOSE], 3);
  EXPECT_NEAR(v[MAIN_MASS], 192 * m, mass_tol);
  EXPECT_EQ(v[MAIN_POINTS], 192);
  EXPECT_EQ(v[MAIN_LABEL], smallest_id[1]);
  EXPECT_NEAR(v[TOTAL], 291 * m, mass_tol);
  EXPECT_NEAR(v[ERODED], 99 * m, mass_tol);
  EXPECT_NEAR(v[FRAGMENT_MASS], 96 * m, mass_tol);
  EXPECT_NEAR(v[DEBRIS_MASS], 3 * m, mass_tol);
  EXPECT_NEAR(v[LARGEST_FRAGMENT], 96 * m, mass_tol);
  EXPECT_NEAR(v[DAMAGED_ATTACHED], damaged_top * m, mass_tol);
  EXPECT_NEAR(v[TOTAL], v[MAIN_MASS] + v[ERODED], mass_tol);

  // Per atom: the smallest atom ID of the point's body.
  const auto labels = lmp.gather("c_frag", 1);
  int wrong = 0;
  for (int i = 0; i < n; i++) wrong += labels[i] != smallest_id[body_of(i)];
  EXPECT_EQ(wrong, 0) << "points whose label is not the smallest ID of their body";

  // Local array: one row per body, over all ranks.
  const auto rows = bodies_of(lmp, MPI_COMM_WORLD);
  ASSERT_EQ(rows.size(), 5u);
  for (const auto &row : rows) {
    const auto it = std::find_if(smallest_id.begin(), smallest_id.end(),
                                 [&](const auto &e) { return e.second == row.label; });
    ASSERT_NE(it, smallest_id.end()) << "row label " << row.label;
    EXPECT_EQ(row.points, size[it->first]);
    EXPECT_NEAR(row.mass, size[it->first] * m, mass_tol);
  }

  // The same scene counted with min_points 100: the 96-point body becomes debris.
  lmp.run("compute big all pdem/fragments min_points 100\nthermo_style custom step c_big[2] c_big[10]\nrun 0");
  EXPECT_EQ(lmp.global_compute("big", FRAGMENTS), 0);
  EXPECT_NEAR(lmp.global_compute("big", DEBRIS_MASS), 99 * m, mass_tol);
}

// Before the cut the bar is one body, and a group restricts the graph: the bottom two layers alone
// are one body of 96 points (bonds to the points above, outside the group, connect nothing).
TEST(ComputeFragments, IntactBarIsOneBodyAndTheGroupRestrictsIt)
{
  LammpsSession lmp;
  lmp.run(pd_preamble("", "region box block 0 12 0 4 0 30\ncreate_box 1 box") +
          "region bar block -0.5 11.5 -0.5 3.5 -0.5 5.5\ncreate_atoms 1 region bar\n" + pd_material() +
          "region low block INF INF INF INF INF 1.5\ngroup low region low\n"
          "compute frag all pdem/fragments\ncompute low low pdem/fragments\n"
          "thermo_style custom step c_frag[1] c_low[1]\nrun 0");
  EXPECT_EQ(lmp.global_compute("frag", BODIES), 1);
  EXPECT_EQ(lmp.global_compute("frag", MAIN_POINTS), 288);
  EXPECT_EQ(lmp.global_compute("frag", ERODED), 0.0);    // no other body: an empty sum, exactly 0
  EXPECT_EQ(lmp.global_compute("frag", DAMAGED_ATTACHED), 0.0);
  EXPECT_EQ(lmp.global_compute("low", BODIES), 1);
  EXPECT_EQ(lmp.global_compute("low", MAIN_POINTS), 96);
  EXPECT_NEAR(lmp.global_compute("low", TOTAL), 96 * m, mass_tol);
}

// The snake is one body on any number of ranks: every label is atom 1's.
TEST(ComputeFragments, SnakeAcrossTheRankBoundaryIsOneBody)
{
  LammpsSession lmp;
  lmp.run(snake("processors * 1 1"));
  ASSERT_EQ(lmp.natoms(), snake_points);
  const auto v = values_of(lmp);
  EXPECT_EQ(v[BODIES], 1);
  EXPECT_EQ(v[MAIN_POINTS], snake_points);
  EXPECT_EQ(v[MAIN_LABEL], 1);
  EXPECT_NEAR(v[MAIN_MASS], snake_points * m, mass_tol);
  EXPECT_EQ(v[ERODED], 0.0);
  const auto labels = lmp.gather("c_frag", 1);
  EXPECT_EQ(std::count(labels.begin(), labels.end(), 1.0), snake_points);
}

// A cut across a bar makes two bodies; across a ring (the bar periodic along x) it makes none,
// the two sides stay joined through the periodic boundary. The right half moves +0.1 dx along x:
// bonds across x = 5.5 dx stretch by > 3% and break; those across the periodic boundary are
// compressed and hold.
TEST(ComputeFragments, CutAcrossARingLeavesOneBody)
{
  for (const std::string boundary : {"s s s", "p s s"}) {
    LammpsSession lmp;
    lmp.run(pd_preamble("processors * 1 1", "region box block 0 12 0 4 0 6\ncreate_box 1 box", boundary) +
            "region bar block -0.5 11.5 -0.5 3.5 -0.5 5.5\ncreate_atoms 1 region bar\n" + pd_material() +
            "compute frag all pdem/fragments\nthermo_style custom step c_frag[1]\nrun 0\n"
            "region right block 5.5 INF INF INF INF INF\ngroup right region right\n" +
            fmt::format("displace_atoms right move {} 0 0 units box\nrun 0", 0.1 * dx));
    ASSERT_EQ(lmp.natoms(), 288);
    const bool ring = boundary[0] == 'p';
    EXPECT_EQ(lmp.global_compute("frag", BODIES), ring ? 1 : 2) << boundary;
    EXPECT_NEAR(lmp.global_compute("frag", MAIN_MASS), (ring ? 288 : 144) * m, mass_tol) << boundary;
    EXPECT_NEAR(lmp.global_compute("frag", ERODED), (ring ? 0 : 144) * m, mass_tol) << boundary;
  }
}

namespace {
struct Counted {
  std::vector<double> values;
  std::vector<int> partition;
};
Counted count_scene(LammpsSession &lmp, const std::string &scene)
{
  lmp.run(scene);
  Counted c{values_of(lmp), {}};
  c.partition = partition_by_site(lmp.gather("x", 3), lmp.gather("c_frag", 1));
  return c;
}
void expect_same(const Counted &serial, const Counted &parallel, const std::string &what)
{
  for (int k = 0; k < NVALUES; k++) {
    if (k == MAIN_LABEL) continue;    // atom IDs depend on how many ranks created the atoms
    const std::string entry = fmt::format("{}: entry {}", what, k + 1);
    if (k == MAIN_MASS || k >= TOTAL) EXPECT_NEAR(serial.values[k], parallel.values[k], mass_tol) << entry;
    else EXPECT_EQ(serial.values[k], parallel.values[k]) << entry;
  }
  EXPECT_EQ(serial.partition, parallel.partition) << what << ": the points are grouped into other bodies";
}
}    // namespace

// 1 rank against 2 ranks (split along x, newton on and off): the same bodies, point by point.
TEST(ComputeFragments, OneAndTwoRanksAgree)
{
  const int np = LammpsSession::world_size();
  if (np != 2) GTEST_SKIP() << "runs under mpirun -np 2 (ctest test_compute_fragments_np2)";
  PDEM::test::compare_one_and_all_ranks(
      [](LammpsSession &lmp, const std::string &preamble) {
        return count_scene(lmp, cut_bar_scene(preamble, 0.2) + cut);
      },
      [](const Counted &serial, const Counted &parallel, const std::string &newton) {
        expect_same(serial, parallel, "cut bar, " + newton);
      });
  PDEM::test::compare_one_and_all_ranks(
      [](LammpsSession &lmp, const std::string &preamble) { return count_scene(lmp, snake(preamble)); },
      [](const Counted &serial, const Counted &parallel, const std::string &newton) {
        expect_same(serial, parallel, "snake, " + newton);
      });
}

namespace {
// A steel sphere (DEM, type 2) at 100 m/s into a 10 x 10 x 5 PD block (500 points, type 1) that
// it erodes over 1000 steps: material leaves the main body as loose points and fragments.
std::string impact(const std::string &extra)
{
  return PDEM::test::pd_deck_header("hybrid sphere peri", "multi") + fmt::format(R"(lattice sc {0}
region box block -1 11 -1 11 -1 20
region target block -0.5 9.5 -0.5 9.5 -0.5 4.5
create_box 2 box
neigh_modify collection/type 2 1 2
create_atoms 1 region target
set type 1 diameter {0}
set type 1 volume {1}
set type 1 mass {2}
create_atoms 2 single 0.0045 0.0045 0.0061 units box
set type 2 diameter 0.004
set type 2 density 7833
set type 2 volume 1.0
group ball type 2
velocity ball set 0 0 -100 units box
pair_style hybrid/overlay pdem/pmb {3} partial_volume no pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E 22.35e9 rho {4} s0 5e-3
pair_coeff 1 1 pdem/hertz/mindlin E 22.35e9 nu 0.25 friction 0.3
pair_coeff 2 2 pdem/hertz/mindlin E 200e9 nu 0.3
pair_coeff 1 2 pdem/hertz/mindlin restitution 0.9 friction 0.3
fix nve all nve/sphere
compute frag all pdem/fragments
thermo_style custom step c_frag[1] c_frag[4] c_frag[7] c_frag[8]
thermo_modify norm no
timestep 1e-8
{5}
)",
                     dx, V, m, delta, rho, extra);
}

std::vector<double> read_doubles(const std::string &file, const std::string &path)
{
  hid_t h5 = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (h5 < 0) return {};
  std::vector<double> out;
  hid_t set = H5Dopen2(h5, path.c_str(), H5P_DEFAULT);
  if (set >= 0) {
    hid_t space = H5Dget_space(set);
    out.resize(H5Sget_simple_extent_npoints(space));
    if (H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) out.clear();
    H5Sclose(space);
    H5Dclose(set);
  }
  H5Fclose(h5);
  return out;
}
}    // namespace

// Material loss is conserved at every output: total = main body + eroded = main + fragments +
// debris, the total is the PD points' mass alone (the sphere is not counted) and never changes,
// while the eroded mass only grows. The labels also go to the HDF5 file of fix pdem/damage.
TEST(ComputeFragments, MassIsConservedAtEveryOutput)
{
  const std::string file = PDEM::test::scratch_path("fragments.h5");
  LammpsSession lmp;
  lmp.run(impact(fmt::format("fix out all pdem/damage 100 {} fields c_frag", file)));
  double eroded_before = 0.0;
  int outputs_with_loss = 0;
  for (int out = 0; out <= 10; out++) {
    lmp.run(out == 0 ? "run 0" : "run 100");
    const auto v = values_of(lmp);
    const std::string at = fmt::format("output {}", out);
    EXPECT_NEAR(v[TOTAL], 500 * m, mass_tol) << at;
    EXPECT_NEAR(v[TOTAL], v[MAIN_MASS] + v[ERODED], mass_tol) << at;
    EXPECT_NEAR(v[ERODED], v[FRAGMENT_MASS] + v[DEBRIS_MASS], mass_tol) << at;
    EXPECT_GE(v[ERODED], eroded_before - mass_tol) << at << ": bonds never heal, so no mass comes back";
    EXPECT_LE(v[LOOSE], v[BODIES] - 1) << at;
    EXPECT_LE(v[DAMAGED_ATTACHED], v[MAIN_MASS] + mass_tol) << at;
    // The local rows add up to the same totals.
    const auto rows = bodies_of(lmp, MPI_COMM_WORLD);
    EXPECT_EQ(static_cast<double>(rows.size()), v[BODIES]) << at;
    double sum = 0.0;
    for (const auto &row : rows) sum += row.mass;
    EXPECT_NEAR(sum, v[TOTAL], mass_tol) << at;
    outputs_with_loss += v[ERODED] > 0.0;
    eroded_before = v[ERODED];
  }
  EXPECT_GE(outputs_with_loss, 3) << "the scene must erode the block";
  EXPECT_GT(lmp.global_compute("frag", MAIN_MASS), 0.5 * 500 * m) << "and leave a main body";

  // The last snapshot's labels are the compute's labels; the sphere (ID 501) has label 0.
  const auto labels = lmp.gather("c_frag", 1);
  const auto written = read_doubles(file, "/step_000000001000/c_frag");
  if (lmp.rank() == 0) {
    ASSERT_EQ(written.size(), labels.size());
    EXPECT_EQ(written, labels);
    EXPECT_EQ(labels.back(), 0.0);
  }
}

// Malformed arguments and misuse give errors that name the keyword and the expected form.
TEST(ComputeFragments, BadInputGivesClearErrors)
{
  const std::string scene = pd_preamble("", "region box block 0 3 0 3 0 3\ncreate_box 1 box\ncreate_atoms 1 box") +
      pd_material();
  const std::string c = "compute f all pdem/fragments";
  PDEM::test::expect_errors(scene, {
      {c + " damage_threshold", "keyword damage_threshold needs a value"},
      {c + " damage_threshold lots",
       "keyword damage_threshold expects a number (damage of a point, in [0,1)), got 'lots'"},
      {c + " damage_threshold -0.1", "keyword damage_threshold expects a number >= 0"},
      {c + " damage_threshold 1", "keyword damage_threshold expects a number in [0,1)"},
      {c + " min_points", "keyword min_points needs a value (a whole number >= 1)"},
      {c + " min_points 0", "keyword min_points expects a whole number >= 1"},
      {c + " min_points 2.5",
       "keyword min_points expects a whole number >= 1 (smallest body counted as a fragment), got '2.5'"},
      {c + " colour red", "unknown keyword 'colour' (known: damage_threshold min_points)"},
      {c + " damage_threshold 0.5 min_points", "keyword min_points needs a value"},
      // Before the first run there are no bond families: LAMMPS refuses to invoke the compute.
      {c + "\nvariable n equal c_f[1]\nprint \"${n}\"", "initialization by a run"},
  });
  // Without pair pdem/pmb there are no bonds to follow.
  {
    LammpsSession lmp;
    lmp.run(pd_preamble("", "region box block 0 3 0 3 0 3\ncreate_box 1 box\ncreate_atoms 1 box") +
            "set group all volume 1e-9\nset group all mass 2.2e-6\npair_style zero 0.001\npair_coeff * *");
    const std::string err = lmp.error_of(c + "\nthermo_style custom step c_f[1]\nrun 0");
    EXPECT_NE(err.find("compute pdem/fragments needs pair style pdem/pmb"), std::string::npos) << err;
  }
}

// Between runs, after a command that moved atoms to other ranks (ghosts dropped), the compute
// refuses to follow bonds through stale ghost lists, and says what to do.
TEST(ComputeFragments, StaleGhostsBetweenRunsGiveAClearError)
{
  const int np = LammpsSession::world_size();
  if (np < 2) GTEST_SKIP() << "ghosts are needed only on several ranks (non-periodic box)";
  LammpsSession lmp;
  // reset_timestep: the values of step 0 (from thermo) are not reused, the compute runs anew.
  lmp.run(cut_bar_scene("processors * 1 1", 0.5) + "run 0\nundump labels\ndisplace_atoms all move 1e-6 0 0 units box\n"
          "reset_timestep 1");
  lammps_extract_compute(lmp.handle(), "frag", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR);
  ASSERT_TRUE(lammps_has_error(lmp.handle()));
  char message[2048];
  lammps_get_last_error_message(lmp.handle(), message, sizeof(message));
  EXPECT_NE(std::string(message).find("there are no ghost atoms"), std::string::npos) << message;
  lmp.run("run 0");    // a run brings the ghosts back
  EXPECT_EQ(lmp.global_compute("frag", BODIES), 4);
}
