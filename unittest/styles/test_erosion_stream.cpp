// The particle-stream recipe of doc/erosion-streams.md (examples/erosion-stream/): stock fix deposit
// fires spheres from a molecule template at a PD block, stock fix evaporate removes spent ones,
// compute pdem/fragments reports the material loss. Checked here, on 1 and 2 ranks:
// - no inserted sphere overlaps any atom at the moment it is inserted (PD points, earlier spheres,
//   obstacles put in the inlet on purpose, three size classes);
// - the same seed gives the same insertion points (also on 1 and 2 ranks), another seed others;
// - the spheres have the requested speed and angle when inserted and when they reach the target,
//   and they do hit it (they bounce back), also when inserted in the middle of a run, larger than
//   any sphere present when it started (pdem/hertz/mindlin takes fix deposit's radii);
// - spent spheres are removed and counted: removed = inserted - present at every check, no atom
//   is lost, and the target mass equals main body + eroded mass (compute pdem/fragments) at every
//   check while the block erodes;
// - malformed arguments of the stock fixes end in clear LAMMPS errors.
#include "lammps_session.h"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <string>
#include <vector>

using PDEM::test::LammpsSession;

namespace {

constexpr double PI = 3.14159265358979323846;
constexpr double dx = 0.001;               // PD spacing; the block is 9 x 9 x 5 points (0..8, 0..8, 0..4)
constexpr int n_target = 9 * 9 * 5;        // 405 PD points, atom IDs 1..405
constexpr double ztop = 4 * dx;            // centres of the top layer
constexpr double rho_ball = 7945.0, rho_pd = 2200.0;

struct Stream {
  double speed = 60.0;      // m/s
  double angle = 90.0;      // degrees from the surface
  int count = 4;
  int every = 100;          // steps between spheres
  int seed = 4728;
  std::vector<double> diameters = {0.004};    // size classes, equally likely
  bool move = true;         // false: no integrator (nothing moves: spheres pile up in the inlet)
  bool remove = false;      // fix evaporate of spheres that leave the scene
  int obstacles = 0;        // spheres and loose PD points put on the inlet plane beforehand
  int loose = 0;            // loose PD points of the target beside the block (eroded from the start)
  double dt = 2e-8;
  double patch = 0.004;     // side of the impact patch, centred on the top face
  double G0 = 10.06;        // fracture energy of the block (J/m^2): the example deck's material

  double rmax() const { return 0.5 * *std::max_element(diameters.begin(), diameters.end()); }
  double rmean() const
  {
    double s = 0.0;
    for (double d : diameters) s += 0.5 * d;
    return s / diameters.size();
  }
  // The inlet plane: 2 Rmax (the `near` distance) + dx/4 above the top layer, shifted upstream so
  // that a sphere of the mean size reaches contact height over the patch (as in the example deck).
  double zin() const { return ztop + 2 * rmax() + 0.25 * dx; }
  double shift() const
  {
    const double a = angle * PI / 180.0;
    return (zin() - (ztop + 0.5 * dx + rmean())) * std::cos(a) / std::sin(a);
  }
  double vx() const { return speed * std::cos(angle * PI / 180.0); }
  double vz() const { return -speed * std::sin(angle * PI / 180.0); }
};

// A molecule file of one sphere of diameter 1 and the mass of a steel sphere of that diameter. One
// file per MPI rank, so that no rank waits for another (a 1-rank session runs on rank 0 alone);
// LAMMPS reads it on the session's rank 0 only.
std::string molecule_file()
{
  const std::string path = PDEM::test::scratch_path(fmt::format("sphere.{}.mol", LammpsSession::world_rank()));
  std::ofstream out(path);
  out << fmt::format("one sphere of diameter 1\n\n1 atoms\n\nCoords\n\n1 0 0 0\n\nTypes\n\n1 1\n\n"
                     "Diameters\n\n1 1.0\n\nMasses\n\n1 {:.17g}\n",
                     rho_ball * PI / 6.0);
  return path;
}

// The scene: the PD block (bottom layer held), obstacles, the stream.
std::string scene(const Stream &s, const std::string &preamble = "")
{
  const double c = 4 * dx, h = 0.5 * s.patch, zin = s.zin(), m = s.rmax() + dx;
  std::string mol = "molecule ball";
  for (double d : s.diameters) mol += fmt::format(" {} scale {}", molecule_file(), d);
  std::string molfrac;
  if (s.diameters.size() > 1) {
    molfrac = " molfrac";
    for (size_t k = 0; k < s.diameters.size(); k++)
      molfrac += fmt::format(" {:.15g}", k + 1 < s.diameters.size() ? 1.0 / s.diameters.size()
                                                                   : 1.0 - (s.diameters.size() - 1.0) / s.diameters.size());
  }
  // Loose points of the target: 3.5 dx beside the block's side x = 0 (beyond the horizon, 2 dx),
  // near its bottom, out of the stream's way.
  std::string loose;
  for (int k = 0; k < s.loose; k++) loose += fmt::format("create_atoms 1 single {} {} {} units box\n", -3.5 * dx, 2.0 * k * dx, dx);
  // Obstacles on the inlet plane, over the patch: spheres of the largest class (held, not stream
  // spheres) and loose PD points (farther than the horizon from the block: no bonds).
  std::string obstacles;
  for (int k = 0; k < s.obstacles; k++) {
    const double ox = c - s.shift() + (k % 2 ? 0.35 : -0.35) * s.patch, oy = c + ((k / 2) % 2 ? 0.35 : -0.35) * s.patch;
    if (k % 3 == 2)
      obstacles += fmt::format("create_atoms 1 single {} {} {} units box\n", ox, oy, zin + 0.2 * dx);
    else
      obstacles += fmt::format("create_atoms 2 single {} {} {} units box\n", ox, oy, zin);
  }
  return fmt::format(R"({preamble}
units si
atom_style hybrid sphere peri
atom_modify map array
boundary m m m
comm_modify vel yes
neighbor 0.0002 multi
lattice sc {dx}
region box block -12 20 -8 16 -8 20
create_box 2 box
neigh_modify collection/type 2 1 2
region block block 0 8 0 8 0 4
create_atoms 1 region block
{loose}
group target type 1
group balls type 2
{obstacles}
group fixed type 2
set type 1 diameter {dx}
set type 1 volume {V}
set type 1 mass {mpd}
set group fixed diameter {dmax}
set group fixed density {rho_ball}
set group fixed volume 1.0
region bottom block INF INF INF INF -0.5 0.5
group support region bottom
group held union support fixed
{mol}
region inlet block {ixlo} {ixhi} {iylo} {iyhi} {zin} {zin} units box
region gone block {sxlo} {sxhi} {sylo} {syhi} {szlo} {szhi} side out units box
pair_style hybrid/overlay pdem/pmb 0.002000002 pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E 22.35e9 rho {rho_pd} G0 {G0}
pair_coeff 1 1 pdem/hertz/mindlin E 22.35e9 nu 0.25 restitution 0.9 friction 0.092
pair_coeff 2 2 pdem/hertz/mindlin E 205e9 nu 0.3 restitution 0.9 friction 0.092
pair_coeff 1 2 pdem/hertz/mindlin restitution 0.9 friction 0.092
{nve}
fix hold held setforce 0 0 0
fix stream balls deposit {count} 1 {every} {seed} region inlet near {near} attempt 100 vx {vx} {vx} vy 0 0 vz {vz} {vz} mol ball{molfrac} id next units box
{evaporate}
compute frag target pdem/fragments
variable inserted equal f_stream
variable present equal count(balls)
thermo_style custom step atoms f_stream c_frag[7] c_frag[4] c_frag[8]
thermo_modify norm no lost error
thermo 1000
timestep {dt}
)",
                     fmt::arg("preamble", preamble), fmt::arg("dx", dx), fmt::arg("V", dx * dx * dx),
                     fmt::arg("mpd", rho_pd * dx * dx * dx), fmt::arg("dmax", 2 * s.rmax()),
                     fmt::arg("rho_ball", rho_ball), fmt::arg("rho_pd", rho_pd),
                     fmt::arg("obstacles", obstacles), fmt::arg("loose", loose), fmt::arg("mol", mol), fmt::arg("molfrac", molfrac),
                     fmt::arg("ixlo", c - h - s.shift()), fmt::arg("ixhi", c + h - s.shift()),
                     fmt::arg("iylo", c - h), fmt::arg("iyhi", c + h), fmt::arg("zin", zin),
                     fmt::arg("sxlo", std::min(-m, c - h - s.shift() - s.rmax())), fmt::arg("sxhi", 8 * dx + m),
                     fmt::arg("sylo", -m), fmt::arg("syhi", 8 * dx + m), fmt::arg("szlo", -m),
                     fmt::arg("szhi", zin + s.rmax()), fmt::arg("nve", s.move ? "fix nve all nve/sphere" : ""),
                     fmt::arg("count", s.count), fmt::arg("every", s.every), fmt::arg("seed", s.seed),
                     fmt::arg("near", fmt::format("{:.17g}", 2 * s.rmax())), fmt::arg("vx", fmt::format("{:.17g}", s.vx())),
                     fmt::arg("vz", fmt::format("{:.17g}", s.vz())),
                     fmt::arg("evaporate", s.remove ? "fix gone balls evaporate 50 1000000 gone 1\nvariable removed equal f_gone" : ""),
                     fmt::arg("dt", s.dt), fmt::arg("G0", s.G0));
}

struct Insertion {
  int id = 0;
  double x[3] = {0, 0, 0}, v[3] = {0, 0, 0}, r = 0.0;
};

int inserted(LammpsSession &lmp) { return static_cast<int>(std::lround(lmp.equal_variable("inserted"))); }

// Smallest (distance - r_i - r_j) between atom `id` and every other atom, and the atom reaching it.
std::pair<double, int> closest(const std::vector<double> &x, const std::vector<double> &r, int id)
{
  std::pair<double, int> best{INFINITY, 0};
  const size_t i = id - 1;
  for (size_t j = 0; j < r.size(); j++) {
    if (j == i) continue;
    const double d = std::sqrt(std::pow(x[3 * i] - x[3 * j], 2) + std::pow(x[3 * i + 1] - x[3 * j + 1], 2) +
                               std::pow(x[3 * i + 2] - x[3 * j + 2], 2));
    if (d - r[i] - r[j] < best.first) best = {d - r[i] - r[j], static_cast<int>(j + 1)};
  }
  return best;
}

// Runs the stream slot by slot and records every inserted sphere at the end of the step that
// inserted it. fix deposit inserts in pre_exchange, after this step's position update and before
// its forces; only velocities change after that, so positions at the end of that step are the
// positions at insertion, for every atom. Checks that the new sphere overlaps nothing, then.
std::vector<Insertion> run_stream(LammpsSession &lmp, const Stream &s, int slots)
{
  std::vector<Insertion> out;
  const int before = lmp.natoms() - inserted(lmp);    // target, obstacles
  int have = 0;
  for (int slot = 0; slot < slots && have < s.count && !::testing::Test::HasFailure(); slot++) {
    // Insertions at steps 1, 1 + every, 1 + 2 every, ...: each run ends on an insertion step.
    lmp.run(fmt::format("run {} post no", slot == 0 ? 1 : s.every));
    const int now = inserted(lmp);
    if (now == have) continue;    // no free position in this slot (fix deposit warns and goes on)
    EXPECT_EQ(now, have + 1);
    have = now;
    const auto x = lmp.gather("x", 3), v = lmp.gather("v", 3), r = lmp.gather("radius", 1);
    Insertion ins;
    ins.id = before + have;    // `id next`: stream spheres follow every atom present at the start
    for (int k = 0; k < 3; k++) ins.x[k] = x[3 * (ins.id - 1) + k], ins.v[k] = v[3 * (ins.id - 1) + k];
    ins.r = r[ins.id - 1];
    const auto [gap, other] = closest(x, r, ins.id);
    // No tolerance: fix deposit refused every position closer than `near` = 2 Rmax to an atom
    // centre, which is at least r_i + r_j for every pair here (equality has probability zero).
    EXPECT_GE(gap, 0.0) << "sphere " << ins.id << " inserted overlapping atom " << other << " by " << -gap << " m";
    out.push_back(ins);
  }
  return out;
}

}    // namespace

// Nothing moves (no integrator): every sphere stays where it was put, so later ones must find room
// among the earlier ones, two obstacle spheres and a loose PD point on the inlet plane, and the
// block. Three size classes (3, 4, 5 mm). Many positions are refused; none that was accepted
// overlaps anything.
TEST(ErosionStream, InsertedSpheresNeverOverlapExistingAtoms)
{
  Stream s;
  s.move = false;
  s.count = 12;
  s.every = 2;
  s.obstacles = 3;
  s.diameters = {0.003, 0.004, 0.005};
  s.patch = 0.016;    // room for about ten 5 mm spheres on the inlet plane
  LammpsSession lmp;
  lmp.run(scene(s));
  const auto ins = run_stream(lmp, s, 60);
  EXPECT_GE(ins.size(), 4u) << "too few insertions to test anything";
  // Every pair, at the end: nothing moved since insertion.
  const auto x = lmp.gather("x", 3), r = lmp.gather("radius", 1);
  for (int id = 1; id <= lmp.natoms(); id++) {
    if (id <= n_target) continue;    // PD points of the block are lattice neighbours: they touch
    const auto [gap, other] = closest(x, r, id);
    EXPECT_GE(gap, 0.0) << "atom " << id << " overlaps atom " << other;
  }
  // All three classes were drawn, and each inserted radius is one of them (diameter x 1/2 exactly).
  std::vector<int> per_class(3, 0);
  for (const auto &i : ins)
    for (int k = 0; k < 3; k++)
      if (i.r == 0.5 * s.diameters[k]) per_class[k]++;
  int total = 0;
  for (int n : per_class) total += n;
  EXPECT_EQ(total, static_cast<int>(ins.size()));
  if (LammpsSession::world_rank() == 0)
    std::printf("inserted %zu spheres; per class %d %d %d\n", ins.size(), per_class[0], per_class[1], per_class[2]);
}

// The moving stream at 30 degrees: insertion positions from the seed alone (same seed, same
// points; another seed, other points); the same on 1 and 2 ranks.
TEST(ErosionStream, SeedDecidesTheInsertionPoints)
{
  Stream s;
  s.angle = 30.0;
  s.count = 4;
  s.every = 1000;       // 20 us: the last sphere is 1.2 mm on, so a free position is found (near = 4 mm)
  s.patch = 0.008;
  auto points = [&](int seed, const std::string &preamble, MPI_Comm comm = MPI_COMM_WORLD) {
    Stream t = s;
    t.seed = seed;
    LammpsSession lmp(PDEM_PLUGIN_FILE, comm);
    lmp.run(scene(t, preamble));
    return run_stream(lmp, t, 8);
  };
  const auto a = points(4728, ""), b = points(4728, ""), c = points(91, "");
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), a.size());
  ASSERT_EQ(c.size(), a.size());
  double farthest = 0.0;
  for (size_t k = 0; k < a.size(); k++) {
    for (int d = 0; d < 3; d++) EXPECT_EQ(a[k].x[d], b[k].x[d]) << "sphere " << k << " component " << d;
    farthest = std::max({farthest, std::fabs(a[k].x[0] - c[k].x[0]), std::fabs(a[k].x[1] - c[k].x[1])});
  }
  // Uniform points on an 8 mm square: two seeds agreeing to 0.1 mm for all four is out of the question.
  EXPECT_GT(farthest, 1e-4);
  // The same draws on every rank (fix deposit's generator is global): 1 rank = 2 ranks, exactly.
  PDEM::test::compare_one_and_all_ranks(
      [&](LammpsSession &lmp, const std::string &preamble) {
        lmp.run(scene(s, preamble));
        return run_stream(lmp, s, 8);
      },
      [&](const std::vector<Insertion> &one, const std::vector<Insertion> &all, const std::string &newton) {
        ASSERT_EQ(one.size(), all.size()) << newton;
        for (size_t k = 0; k < one.size(); k++)
          for (int d = 0; d < 3; d++) EXPECT_EQ(one[k].x[d], all[k].x[d]) << newton << " sphere " << k;
      });
}

// Each sphere has the requested speed and angle when inserted, keeps it in flight, and still has it
// at the last check before it first touches the target; then it bounces off.
TEST(ErosionStream, SpheresArriveWithTheRequestedSpeedAndAngle)
{
  for (const double angle : {90.0, 30.0}) {
    Stream s;
    s.angle = angle;
    s.count = 1;
    LammpsSession lmp;
    lmp.run(scene(s));
    const auto ins = run_stream(lmp, s, 1);
    ASSERT_EQ(ins.size(), 1u);
    // fix deposit sets the components given (lo = hi) and no force acts before contact: the only
    // round-off is in cos, sin, sqrt and atan2 of the check itself, ~1e-16 relative; 1e-12 allowed.
    auto expect_requested = [&](const double *v, const char *when) {
      const double speed = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      EXPECT_NEAR(speed, s.speed, 1e-12 * s.speed) << when << ", angle " << angle;
      EXPECT_NEAR(std::atan2(-v[2], v[0]) * 180.0 / PI, angle, 1e-12 * 90.0) << when << ", angle " << angle;
      EXPECT_EQ(v[1], 0.0) << when;
    };
    expect_requested(ins[0].v, "at insertion");
    // Step on in chunks of 10 until the sphere first overlaps an atom; the velocity at the check
    // before that is the arrival velocity.
    double arrival[3] = {ins[0].v[0], ins[0].v[1], ins[0].v[2]};
    bool touched = false;
    for (int chunk = 0; chunk < 2000 && !touched; chunk++) {
      lmp.run("run 10 pre no post no");
      const auto x = lmp.gather("x", 3), v = lmp.gather("v", 3), r = lmp.gather("radius", 1);
      if (closest(x, r, ins[0].id).first < 0.0) touched = true;
      else
        for (int k = 0; k < 3; k++) arrival[k] = v[3 * (ins[0].id - 1) + k];
    }
    ASSERT_TRUE(touched) << "the sphere never reached the target";
    expect_requested(arrival, "on arrival");
    // It hits the block: the normal velocity reverses (the contact pushes back).
    double vz = -1.0;
    for (int chunk = 0; chunk < 200 && vz < 0.0; chunk++) {
      lmp.run("run 20 pre no post no");
      vz = lmp.gather("v", 3)[3 * (ins[0].id - 1) + 2];
    }
    EXPECT_GT(vz, 0.0) << "angle " << angle << ": the sphere did not bounce off the block";
  }
}

// A sphere that fix deposit inserts during a run, larger than every type-2 atom present when the run
// started (there is none), must be seen by the PD points: pdem/hertz/mindlin sizes its contact
// cutoffs from the atoms present and from the radii fix deposit reports. One continuous run (the
// sphere is inserted at step 1 and reaches the block at about step 1460): it bounces off. Before
// the radii were taken from fix deposit it ran through at full speed (vz = -60 m/s at step 3000).
TEST(ErosionStream, SphereInsertedDuringARunIsSeenByTheTarget)
{
  Stream s;
  s.count = 1;
  LammpsSession lmp;
  lmp.run(scene(s) + "run 3000");
  EXPECT_EQ(inserted(lmp), 1);
  const int id = lmp.natoms();    // the stream sphere has the largest ID
  EXPECT_GT(lmp.gather("v", 3)[3 * (id - 1) + 2], 0.0) << "the sphere ran into the block";
}

// A normal-incidence stream at 30 m/s: spheres bounce off, leave the scene and are removed by fix
// evaporate. The example's material would be pulverised in a block this small (its debris then
// blocks the inlet): this block is ten times tougher (G0 = 100 J/m^2) and breaks only near the
// contacts. Three loose points of the target lie beside the block, so that the eroded mass is not
// zero from the start (the last sphere, slowed among the debris, leaves at step 52,500 on 1 rank).
// At every check: removed = inserted - present, no atom lost (atoms = before + inserted -
// removed), target mass = main body + eroded, target mass unchanged.
TEST(ErosionStream, SpentSpheresAreRemovedAndCountedAndMassIsConserved)
{
  Stream s;
  s.speed = 30.0;
  s.angle = 90.0;
  s.count = 3;
  s.every = 1000;
  s.remove = true;
  s.loose = 3;
  s.G0 = 100.0;
  LammpsSession lmp;
  lmp.run(scene(s) + "run 0 post no");
  const int before = lmp.natoms();
  const double target_mass = lmp.global_compute("frag", 6);
  // 405 points of 2.2e-6 kg: mass sums of at most 405 equal terms, round-off below 405 * 1.1e-16
  // relative; 1e-12 of the target mass allowed (also for the other summation order on 2 ranks).
  const double tol = 1e-12 * target_mass;
  EXPECT_NEAR(target_mass, (n_target + s.loose) * rho_pd * dx * dx * dx, tol);
  double eroded = 0.0;
  int removed = 0;
  for (int chunk = 0; chunk < 1600 && !::testing::Test::HasFailure(); chunk++) {
    lmp.run("run 50 post no");
    const int ins = inserted(lmp), present = static_cast<int>(std::lround(lmp.equal_variable("present")));
    removed = static_cast<int>(std::lround(lmp.equal_variable("removed")));
    EXPECT_EQ(removed, ins - present) << "step " << lmp.thermo("step");
    EXPECT_EQ(lmp.natoms(), before + ins - removed) << "step " << lmp.thermo("step");
    const double total = lmp.global_compute("frag", 6), main = lmp.global_compute("frag", 3);
    eroded = lmp.global_compute("frag", 7);
    EXPECT_NEAR(total, target_mass, tol) << "step " << lmp.thermo("step");
    EXPECT_NEAR(main + eroded, total, tol) << "step " << lmp.thermo("step");
    if (removed == s.count) break;
  }
  EXPECT_EQ(inserted(lmp), s.count);
  EXPECT_EQ(removed, s.count) << "every sphere should have bounced off and left the scene";
  EXPECT_GE(eroded, s.loose * rho_pd * dx * dx * dx - tol);
  if (LammpsSession::world_rank() == 0)
    std::printf("removed %d spheres at step %.0f; eroded %.4g kg of %.4g kg (%d points beside the block)\n", removed,
                lmp.thermo("step"), eroded, target_mass, s.loose);
}

// Malformed arguments of the stock fixes the recipe uses: each ends in a LAMMPS error naming it.
TEST(ErosionStream, MalformedArgumentsGiveClearErrors)
{
  Stream s;
  std::string base = scene(s);
  // The scene without its stream, so that each case defines its own.
  base = base.substr(0, base.find("fix stream"));
  const std::string v = fmt::format("vx 0 0 vy 0 0 vz {0} {0} mol ball id next units box", s.vz());
  PDEM::test::expect_errors(base, {
      {"fix s balls deposit 4 1 100 4728 near 0.004 " + v, "Must specify a region in fix deposit"},
      {"fix s balls deposit 4 1 100 4728 region nosuch near 0.004 " + v, "nosuch"},
      {"region far block 1 2 1 2 1 2 units box\nfix s balls deposit 4 1 100 4728 region far " + v,
       "Deposition region extends outside simulation box"},
      {"fix s balls deposit 4 1 100 4728 region inlet vx 0 0 mol nosuch", "Molecule template ID for fix deposit does not exist"},
      {"fix s balls deposit 4 1 100 0 region inlet " + v, "fix deposit"},
      {"fix s balls deposit 4 1 100 4728 region inlet " + v + " molfrac 0.5 0.6", "fix deposit"},
      {"fix g balls evaporate 50 1000 nosuch 1", "nosuch"},
      {"fix g balls evaporate 0 1000 gone 1", "fix evaporate"},
  });
}
