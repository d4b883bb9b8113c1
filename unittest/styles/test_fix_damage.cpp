// fix pdem/damage: the HDF5 snapshot read back equals a LAMMPS dump of the same step (1 and 2
// ranks), restarts append, the threshold keeps only damaged points, the XDMF lists the snapshots.
#include "lammps_session.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using PDEM::test::LammpsSession;
using PDEM::test::scratch_path;

namespace {

// The breaking scene of the pdem/pmb tests, smaller.
std::string punched_block(const std::string &fix)
{
  return fmt::format(R"(
units si
atom_style peri
atom_modify map array
boundary s s s
lattice sc 0.0005
region box block 0 12 0 6 0 6
create_box 1 box
create_atoms 1 box
set group all volume 1.25e-10
set group all mass 2.75e-7
pair_style pdem/pmb 0.0015001
pair_coeff 1 1 E 22.35e9 rho 2200 s0 5e-4
compute dmg all pdem/damage/atom
region punch block 4 8 2 4 4 INF
group punch region punch
velocity punch set 0 0 -20 units box
fix nve all nve
variable speed atom sqrt(vx*vx+vy*vy+vz*vz)
timestep 1e-8
{}
)",
                     fix);
}

std::vector<double> read_dataset(hid_t file, const std::string &path, hid_t type = H5T_NATIVE_DOUBLE)
{
  hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (set < 0) return {};
  hid_t space = H5Dget_space(set);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<double> out(n);
  if (type == H5T_NATIVE_DOUBLE) {
    H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  } else {
    std::vector<long long> ints(n);
    H5Dread(set, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, ints.data());
    for (hssize_t k = 0; k < n; k++) out[k] = static_cast<double>(ints[k]);
  }
  H5Sclose(space);
  H5Dclose(set);
  return out;
}

std::vector<std::string> snapshot_names(const std::string &file)
{
  std::vector<std::string> names;
  hid_t h5 = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  H5Literate(h5, H5_INDEX_NAME, H5_ITER_INC, nullptr,
             [](hid_t, const char *name, const H5L_info_t *, void *data) -> herr_t {
               static_cast<std::vector<std::string> *>(data)->push_back(name);
               return 0;
             },
             &names);
  H5Fclose(h5);
  return names;
}

// Rows of the last snapshot of a dump custom file: id -> values after the id.
std::map<long long, std::vector<double>> read_dump(const std::string &path)
{
  std::map<long long, std::vector<double>> rows;
  std::ifstream in(path);
  std::string line;
  bool atoms = false;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM:", 0) == 0) {
      atoms = line.rfind("ITEM: ATOMS", 0) == 0;
      if (atoms) rows.clear();    // keep the last snapshot only
      continue;
    }
    if (!atoms) continue;
    std::istringstream words(line);
    long long id;
    words >> id;
    double v;
    while (words >> v) rows[id].push_back(v);
  }
  return rows;
}

int count_of(const std::string &text, const std::string &what)
{
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) n++;
  return n;
}

}    // namespace

// The snapshot equals `dump custom` of the same step to the last bit (the dump is written with
// %.17g, which round-trips doubles), on 1 rank and on 2.
TEST(FixDamage, SnapshotEqualsTheDumpOfTheSameStep)
{
  const std::string h5 = scratch_path("punch.h5"), dump = scratch_path("punch.dump");
  {
    LammpsSession lmp;
    lmp.run(punched_block(fmt::format("fix out all pdem/damage 50 {} fields v_speed", h5)));
    lmp.run(fmt::format("dump d all custom 100 {} id type x y z vx vy vz c_dmg v_speed\n"
                        "dump_modify d sort id format float %.17g\nrun 100",
                        dump));
  }
  if (PDEM::test::LammpsSession::world_rank() != 0) return;
  const auto rows = read_dump(dump);
  hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const std::string g = "/step_000000000100/";
  const auto id = read_dataset(file, g + "id", H5T_NATIVE_LLONG), type = read_dataset(file, g + "type", H5T_NATIVE_LLONG);
  const auto x = read_dataset(file, g + "x"), v = read_dataset(file, g + "v"), damage = read_dataset(file, g + "damage");
  const auto speed = read_dataset(file, g + "v_speed"), u = read_dataset(file, g + "u"), x0 = read_dataset(file, g + "x0");
  H5Fclose(file);
  ASSERT_EQ(id.size(), rows.size());
  double max_damage = 0.0;
  for (size_t k = 0; k < id.size(); k++) {
    const auto &row = rows.at(static_cast<long long>(id[k]));
    EXPECT_EQ(type[k], row[0]);
    for (int d = 0; d < 3; d++) {
      EXPECT_EQ(x[3 * k + d], row[1 + d]);
      EXPECT_EQ(v[3 * k + d], row[4 + d]);
      EXPECT_NEAR(u[3 * k + d], x[3 * k + d] - x0[3 * k + d], 1e-18);    // no periodic wrap here
    }
    EXPECT_EQ(damage[k], row[7]);
    EXPECT_EQ(speed[k], row[8]);
    max_damage = std::max(max_damage, damage[k]);
  }
  EXPECT_GT(max_damage, 0.0) << "the scene must break bonds";
  EXPECT_EQ(snapshot_names(h5).size(), 3u) << "steps 0, 50, 100";
}

// A run continued with read_restart appends to the file; the XDMF lists every snapshot.
TEST(FixDamage, RestartAppendsAndXdmfListsEverySnapshot)
{
  const std::string h5 = scratch_path("append.h5"), restart = scratch_path("append.restart");
  const std::string fix = fmt::format("fix out all pdem/damage 50 {}", h5);
  {
    LammpsSession lmp;
    lmp.run(punched_block(fix) + "run 100\nwrite_restart " + restart);
  }
  {
    LammpsSession lmp;
    lmp.run("read_restart " + restart + "\ncompute dmg all pdem/damage/atom\nfix nve all nve\n" + fix + "\nrun 100");
  }
  if (PDEM::test::LammpsSession::world_rank() != 0) return;
  const auto names = snapshot_names(h5);
  const std::vector<std::string> expected = {"step_000000000000", "step_000000000050", "step_000000000100",
                                             "step_000000000150", "step_000000000200"};
  EXPECT_EQ(names, expected);
  std::ifstream in(h5.substr(0, h5.size() - 3) + ".xmf");
  std::stringstream text;
  text << in.rdbuf();
  const std::string xdmf = text.str();
  EXPECT_EQ(xdmf.rfind("<?xml", 0), 0u);
  EXPECT_EQ(count_of(xdmf, "<Grid Name=\"step_"), 5);
  EXPECT_EQ(count_of(xdmf, "<Grid"), count_of(xdmf, "</Grid>"));
  EXPECT_EQ(count_of(xdmf, "Dimensions=\"637 3\""), 5 * 3) << "x, displacement, velocity of 637 points";
  EXPECT_NE(xdmf.find("append.h5:/step_000000000200/damage"), std::string::npos);
}

// A run continued from a restart file written inside the first run (restart N): the first run's
// snapshots past the restart point, here its last state at step 175 (`last yes`), are removed;
// the continuation writes its own from there.
TEST(FixDamage, ContinuationDropsSnapshotsPastItsRestartPoint)
{
  const std::string h5 = scratch_path("continued.h5"), restart = scratch_path("continued.*.restart");
  std::string at100 = restart;
  at100.replace(at100.find('*'), 1, "100");
  {
    LammpsSession lmp;
    lmp.run(punched_block(fmt::format("fix out all pdem/damage 50 {} last yes", h5)) + "restart 100 " + restart +
            "\nrun 175");
  }
  if (PDEM::test::LammpsSession::world_rank() == 0) {
    const std::vector<std::string> first = {"step_000000000000", "step_000000000050", "step_000000000100",
                                            "step_000000000150", "step_000000000175"};
    ASSERT_EQ(snapshot_names(h5), first);
  }
  {
    LammpsSession lmp;
    lmp.run("read_restart " + at100 + "\ncompute dmg all pdem/damage/atom\nfix nve all nve\n" +
            fmt::format("fix out all pdem/damage 50 {}", h5) + "\nrun 100");
  }
  if (PDEM::test::LammpsSession::world_rank() != 0) return;
  const std::vector<std::string> expected = {"step_000000000000", "step_000000000050", "step_000000000100",
                                             "step_000000000150", "step_000000000200"};
  EXPECT_EQ(snapshot_names(h5), expected);
}

// With a threshold only points damaged beyond it are written.
TEST(FixDamage, ThresholdKeepsOnlyDamagedPoints)
{
  const std::string h5 = scratch_path("cracks.h5");
  int damaged = 0;
  {
    LammpsSession lmp;
    lmp.run(punched_block(fmt::format("fix out all pdem/damage 100 {} threshold 0.3", h5)));
    lmp.run("variable cracked atom c_dmg>0.3\ncompute ncracked all reduce sum v_cracked\n"
            "thermo_style custom step c_ncracked\nrun 100");
    damaged = static_cast<int>(lmp.global_compute("ncracked"));
  }
  if (PDEM::test::LammpsSession::world_rank() != 0) return;
  hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const auto damage = read_dataset(file, "/step_000000000100/damage");
  H5Fclose(file);
  EXPECT_GT(damaged, 0);
  EXPECT_EQ(static_cast<int>(damage.size()), damaged);
  for (double d : damage) EXPECT_GT(d, 0.3);
}

// fix pdem/output is the same writer under the name that says what it does: the same snapshot
// as pdem/damage in the same run, and its errors name the style the deck used.
TEST(FixDamage, OutputIsTheSameWriterUnderItsOwnName)
{
  const std::string by_damage = scratch_path("by_damage.h5"), by_output = scratch_path("by_output.h5");
  {
    LammpsSession lmp;
    lmp.run(punched_block(fmt::format("fix a all pdem/damage 100 {}\nfix b all pdem/output 100 {}", by_damage,
                                      by_output)));
    lmp.run("run 100");
  }
  PDEM::test::expect_errors(punched_block(""), {{"fix out all pdem/output 0 x.h5", "fix pdem/output: N (every"}});
  if (PDEM::test::LammpsSession::world_rank() != 0) return;
  std::vector<double> damage[2];
  for (int k = 0; k < 2; k++) {
    hid_t file = H5Fopen((k == 0 ? by_damage : by_output).c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    damage[k] = read_dataset(file, "/step_000000000100/damage");
    H5Fclose(file);
  }
  ASSERT_FALSE(damage[0].empty());
  EXPECT_EQ(damage[0], damage[1]);
  EXPECT_GT(*std::max_element(damage[1].begin(), damage[1].end()), 0.0) << "the punch breaks bonds by step 100";
}

// The deflate level changes how the datasets are stored, never what they hold: files written at
// levels 0, 1 (the default) and 9 give equal datasets; level 0 stores them without a filter, the
// others with deflate at that level (read back from each dataset's creation properties).
TEST(FixDamage, CompressionLevelChangesStorageNotContent)
{
  const std::vector<std::string> levels = {"0", "", "9"};    // "": the default
  std::vector<std::string> files;
  {
    LammpsSession lmp;
    std::string fixes;
    for (size_t k = 0; k < levels.size(); k++) {
      files.push_back(scratch_path("level" + std::to_string(k) + ".h5"));
      fixes += fmt::format("fix out{} all pdem/damage 100 {}{}\n", k, files[k],
                           levels[k].empty() ? "" : " compress " + levels[k]);
    }
    lmp.run(punched_block(fixes));
    lmp.run("run 100");
  }
  PDEM::test::expect_errors(punched_block(""), {
      {"fix out all pdem/damage 10 x.h5 compress 10", "keyword compress expects a deflate level 0-9 (0: none), got 10"},
      {"fix out all pdem/damage 10 x.h5 compress fast", "keyword compress expects a deflate level 0-9"},
      {"fix out all pdem/damage 10 x.h5 compress", "keyword compress expects a deflate level 0-9"}});
  if (PDEM::test::LammpsSession::world_rank() != 0) return;
  // (filters, deflate level) of a dataset: level -1 without deflate.
  auto storage = [](hid_t file, const char *path) {
    hid_t set = H5Dopen2(file, path, H5P_DEFAULT);
    hid_t props = H5Dget_create_plist(set);
    const int nfilters = H5Pget_nfilters(props);
    int level = -1;
    for (int f = 0; f < nfilters; f++) {
      unsigned flags = 0, values[4] = {0, 0, 0, 0};
      size_t nvalues = 4;
      if (H5Pget_filter2(props, static_cast<unsigned>(f), &flags, &nvalues, values, 0, nullptr, nullptr) ==
          H5Z_FILTER_DEFLATE)
        level = static_cast<int>(values[0]);
    }
    H5Pclose(props);
    H5Dclose(set);
    return std::make_pair(nfilters, level);
  };
  const int expected_level[3] = {-1, 1, 9};
  std::vector<double> x[3], id[3];
  for (int k = 0; k < 3; k++) {
    hid_t file = H5Fopen(files[k].c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    x[k] = read_dataset(file, "/step_000000000100/x");
    id[k] = read_dataset(file, "/step_000000000100/id", H5T_NATIVE_LLONG);
    const auto [nfilters, level] = storage(file, "/step_000000000100/x");
    EXPECT_EQ(level, expected_level[k]) << files[k];
    if (k == 0) EXPECT_EQ(nfilters, 0) << "level 0: no filter at all";
    const auto [id_filters, id_level] = storage(file, "/step_000000000100/id");
    EXPECT_EQ(id_filters, k == 0 ? 0 : 2) << "integers: shuffle and deflate, or nothing";
    EXPECT_EQ(id_level, expected_level[k]);
    H5Fclose(file);
  }
  ASSERT_FALSE(x[0].empty());
  for (int k = 1; k < 3; k++) {
    EXPECT_EQ(x[k], x[0]);
    EXPECT_EQ(id[k], id[0]);
  }
}

// Global values named by `globals` are written as attributes of every snapshot: an equal-style
// variable of the step (known exactly), a compute's scalar and a compute's vector element (equal
// to what thermo reports at that step, bit for bit), also when `fields` comes first.
TEST(FixDamage, GlobalValuesAreAttributesOfEachSnapshot)
{
  const std::string h5 = scratch_path("globals.h5");
  double ke = 0.0, maxdmg = 0.0;
  {
    LammpsSession lmp;
    lmp.run(punched_block("variable twice equal 2*step\ncompute ke all ke\ncompute m all reduce max c_dmg c_dmg\n"
                          "fix out all pdem/damage 50 " + h5 + " fields v_speed globals v_twice c_ke c_m[2]\n"
                          "thermo_style custom step c_ke c_m[2]\nrun 100"));
    ke = lmp.global_compute("ke");
    maxdmg = lmp.global_compute("m", 1);
  }
  if (LammpsSession::world_rank() != 0) return;
  hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  auto attribute = [&](const std::string &group, const std::string &name) {
    double value = NAN;
    hid_t attr = H5Aopen_by_name(file, group.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    if (attr >= 0) H5Aread(attr, H5T_NATIVE_DOUBLE, &value), H5Aclose(attr);
    return value;
  };
  for (const int step : {0, 50, 100})
    EXPECT_EQ(attribute(fmt::format("/step_{:012d}", step), "v_twice"), 2.0 * step) << "step " << step;
  EXPECT_EQ(attribute("/step_000000000100", "c_ke"), ke);
  EXPECT_EQ(attribute("/step_000000000100", "c_m[2]"), maxdmg);
  EXPECT_GT(maxdmg, 0.0) << "the punch broke bonds by step 100";
  EXPECT_EQ(read_dataset(file, "/step_000000000100/v_speed").size(), read_dataset(file, "/step_000000000100/id").size());
  H5Fclose(file);
}

// `last yes` adds the step a run ends on; every snapshot carries each point's mass and volume.
TEST(FixDamage, LastSnapshotAndMassesAreWritten)
{
  const std::string h5 = scratch_path("last.h5");
  std::vector<double> mass;
  {
    LammpsSession lmp;
    lmp.run(punched_block("fix out all pdem/damage 50 " + h5 + " last yes\nrun 70"));
    mass = lmp.gather("rmass", 1);
  }
  if (LammpsSession::world_rank() != 0) return;
  const auto names = snapshot_names(h5);
  EXPECT_EQ(names, (std::vector<std::string>{"step_000000000000", "step_000000000050", "step_000000000070"}));
  hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_EQ(read_dataset(file, "/step_000000000070/mass"), mass) << "rows in atom-ID order, as gathered";
  const auto volume = read_dataset(file, "/step_000000000070/volume");
  ASSERT_EQ(volume.size(), mass.size());
  for (double v : volume) EXPECT_EQ(v, 1.25e-10);
  H5Fclose(file);
}

TEST(FixDamage, BadInputGivesClearErrors)
{
  const std::string h5 = scratch_path("bad.h5");
  PDEM::test::expect_errors(punched_block(""), {
      {"fix out all pdem/damage 10", "expected 'fix ID group pdem/damage N file.h5"},
      {"fix out all pdem/damage 0 " + h5, "N (every how many steps) must be a positive integer"},
      {"fix out all pdem/damage 10 out.txt", "must end in .h5 or .hdf5"},
      {"fix out all pdem/damage 10 " + h5 + " threshold 1.5", "keyword threshold expects a damage value in [0,1)"},
      {"fix out all pdem/damage 10 " + h5 + " threshold", "keyword threshold expects a damage value"},
      {"fix out all pdem/damage 10 " + h5 + " fields", "keyword fields needs at least one name"},
      {"fix out all pdem/damage 10 " + h5 + " fields speed", "must be c_ID, f_ID or v_name"},
      {"fix out all pdem/damage 10 " + h5 + " fields c_nope\nrun 0", "no compute with ID nope"},
      {"fix out all pdem/damage 10 " + h5 + " fields c_dmg[2]\nrun 0", "compute dmg has 0 per-atom columns"},
      {"fix out all pdem/damage 10 " + h5 + " fields v_nope\nrun 0", "no variable nope"},
      {"fix out all pdem/damage 10 " + h5 + " colour red", "unknown keyword 'colour'"},
      {"fix out all pdem/damage 10 " + h5 + " globals", "keyword globals needs at least one name"},
      {"fix out all pdem/damage 10 " + h5 + " last maybe", "keyword last expects yes or no"},
      {"fix out all pdem/damage 10 " + h5 + " globals ke", "global name 'ke' must be c_ID"},
      {"fix out all pdem/damage 10 " + h5 + " globals c_dmg\nrun 0", "compute dmg has no global scalar"},
      {"fix out all pdem/damage 10 " + h5 + " globals v_speed\nrun 0", "variable speed is not equal-style"},
      {"fix out all pdem/damage 10 " + h5 + " globals c_nope\nrun 0", "no compute with ID nope"},
  });
}
