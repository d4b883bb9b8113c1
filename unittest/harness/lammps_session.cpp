#include "lammps_session.h"

#include "library.h"

#include <gtest/gtest.h>
#include <fmt/format.h>

#include <algorithm>
#include <numeric>
#include <tuple>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace PDEM::test {

namespace {
// LAMMPS before 22Jul2025 (e.g. the 4Feb2025 Open MPI host) keeps its list of loaded plugins for
// the whole process: a second instance opened while the first lives ignores `plugin load` and
// knows none of our styles. So a test holds one session at a time, checked here on every host.
int live_sessions_with_plugin = 0;
}  // namespace

LammpsSession::LammpsSession(const std::string &plugin, MPI_Comm comm)
{
  if (!plugin.empty()) {
    if (live_sessions_with_plugin > 0)
      ADD_FAILURE() << "a second LammpsSession was opened while another lives: older LAMMPS hosts "
                       "ignore its 'plugin load' (close the first one in a scope before)";
    ++live_sessions_with_plugin;
    holds_plugin = true;
  }
  MPI_Comm_rank(comm, &me);
  MPI_Comm_size(comm, &np);
  const char *verbose = std::getenv("PDEM_TEST_VERBOSE");
  const bool show = verbose && std::string(verbose) == "1";
  std::vector<std::string> args = {"pdem-test", "-log", "none", "-nocite"};
  if (!show) args.insert(args.end(), {"-screen", "none"});
  std::vector<char *> argv;
  for (auto &a : args) argv.push_back(a.data());
  lmp = lammps_open(static_cast<int>(argv.size()), argv.data(), comm, nullptr);
  if (!lmp) {
    ADD_FAILURE() << "lammps_open failed";
    return;
  }
  if (!plugin.empty()) run("plugin load " + plugin);
}

LammpsSession::~LammpsSession()
{
  if (lmp) lammps_close(lmp);
  if (holds_plugin) --live_sessions_with_plugin;
}

std::string LammpsSession::last_error()
{
  if (!lammps_has_error(lmp)) return "";
  char buffer[4096];
  lammps_get_last_error_message(lmp, buffer, sizeof(buffer));
  return buffer;
}

// Runs commands line by line up to the first error; returns its message ("" if none came).
std::string LammpsSession::execute(const std::string &commands)
{
  std::istringstream in(commands);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    lammps_command(lmp, line.c_str());
    const std::string err = last_error();
    if (!err.empty()) return "in '" + line + "':\n  " + err;
  }
  return "";
}

void LammpsSession::run(const std::string &commands)
{
  const std::string err = execute(commands);
  if (!err.empty()) ADD_FAILURE() << "LAMMPS command failed " << err;
}

std::string LammpsSession::error_of(const std::string &commands) { return execute(commands); }

void expect_errors(const std::string &scene, const std::vector<ExpectedError> &cases)
{
  for (const auto &c : cases) {
    LammpsSession lmp;
    lmp.run(scene);
    const std::string err = lmp.error_of(c.commands);
    EXPECT_NE(err.find(c.expected), std::string::npos) << "commands: " << c.commands << "\n got: " << err;
  }
}

std::string error_reading_another_layout(const std::string &scene, const std::string &needle)
{
  const std::string file = scratch_path("layout.restart");
  {
    LammpsSession lmp;
    lmp.run(scene + "\nrun 0\nwrite_restart " + file);
  }
  int rank = 0, found = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0) {
    std::string bytes = read_file(file);
    size_t at = std::string::npos;
    for (size_t p = bytes.find(needle); p != std::string::npos; p = bytes.find(needle, p + 1)) found++, at = p;
    if (found == 1) {
      bytes[at] = static_cast<char>(bytes[at] ^ 0x7f);    // the lowest byte (little-endian): the version
      std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
    }
  }
  MPI_Bcast(&found, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (found != 1) return fmt::format("the layout tag occurs {} times in the restart file", found);
  LammpsSession lmp;
  return lmp.error_of("read_restart " + file + "\nrun 0");    // the bond storage reads its record at the run
}

double LammpsSession::thermo(const std::string &keyword) { return lammps_get_thermo(lmp, keyword.c_str()); }

double LammpsSession::global_compute(const std::string &id)
{
  auto *value = static_cast<double *>(lammps_extract_compute(lmp, id.c_str(), LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR));
  return value ? *value : NAN;
}

double LammpsSession::global_compute(const std::string &id, int index)
{
  auto *values = static_cast<double *>(lammps_extract_compute(lmp, id.c_str(), LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR));
  return values ? values[index] : NAN;
}

double LammpsSession::fix_vector(const std::string &id, int index)
{
  auto *value = static_cast<double *>(lammps_extract_fix(lmp, id.c_str(), LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, index, 0));
  if (!value) return NAN;
  const double v = *value;
  lammps_free(value);
  return v;
}

double LammpsSession::equal_variable(const std::string &name)
{
  auto *value = static_cast<double *>(lammps_extract_variable(lmp, name.c_str(), nullptr));
  if (!value) return NAN;
  const double v = *value;
  lammps_free(value);
  return v;
}

int LammpsSession::natoms() { return static_cast<int>(lammps_get_natoms(lmp)); }

std::vector<double> LammpsSession::gather(const std::string &name, int count)
{
  std::vector<double> data(static_cast<size_t>(natoms()) * count, NAN);
  lammps_gather(lmp, name.c_str(), 1, count, data.data());
  return data;
}

std::string contact_box(const std::string &atom_style, double half_width, int ntypes)
{
  return fmt::format("units si\natom_style {0}\natom_modify map array\nboundary f f f\ncomm_modify vel yes\n"
                     "region box block -{1} {1} -{1} {1} -{1} {1} units box\ncreate_box {2} box\n",
                     atom_style, half_width, ntypes);
}

std::string two_sphere_scene(double R, double gap, double v, const std::string &pair_lines,
                             const std::string &preamble)
{
  return preamble + "\n" + contact_box("sphere", 0.1, 1) + fmt::format(R"(create_atoms 1 single {0} 0 0 units box
create_atoms 1 single {1} 0 0 units box
set group all diameter {2}
set group all density 7833
velocity all set 0 0 0 units box
set atom 1 vx {3}
set atom 2 vx {4}
{5}
fix nve all nve/sphere
)",
                     -(R + 0.5 * gap), R + 0.5 * gap, 2 * R, 0.5 * v, -0.5 * v, pair_lines);
}

std::string ball_over_bed(double R, double z0, double vx, double vz, const std::string &pair_lines,
                          const std::string &extra, const std::string &preamble)
{
  const double Rb = 100.0;
  return fmt::format(R"({7}
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
region box block -101 101 -101 101 -201 1 units box
create_box 2 box
create_atoms 2 single 0 0 {0} units box
create_atoms 1 single 0 0 {1} units box
set type 2 diameter {2}
set type 1 diameter {3}
set group all density 7833
velocity all set 0 0 0 units box
set atom 2 vx {4} vz {5}
group ball type 1
{6}
{8}
fix nve ball nve/sphere
)",
                     -Rb, z0, 2 * Rb, 2 * R, vx, vz, pair_lines, preamble, extra);
}

std::string pd_deck_header(const std::string &atom_style, const std::string &neighbor_mode)
{
  std::string text = "\nunits si\natom_style " + atom_style + "\natom_modify map array\nboundary s s s\n";
  if (!neighbor_mode.empty()) text += "comm_modify vel yes\nneighbor 0.0001 " + neighbor_mode + "\n";
  return text;
}

std::string log_of(const std::string &commands, const std::string &name)
{
  const std::string log = scratch_path(name);
  {
    LammpsSession lmp;
    lmp.run("log " + log + "\n" + commands + "\nlog none");
  }
  return LammpsSession::world_rank() == 0 ? read_file(log) : std::string();
}

size_t occurrences(const std::string &text, const std::string &what)
{
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) n++;
  return n;
}

std::string read_file(const std::string &path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string scratch_path(const std::string &file)
{
  const auto *info = ::testing::UnitTest::GetInstance()->current_test_info();
  int np = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &np);
  std::filesystem::path dir = std::filesystem::temp_directory_path() / "pdem-tests" /
      (std::string(info->test_suite_name()) + "." + info->name() + ".np" + std::to_string(np));
  std::filesystem::create_directories(dir);
  return (dir / file).string();
}

SiteSnapshot site_snapshot(LammpsSession &lmp, const std::vector<double> &x0, const std::string &positions,
                           const std::string &damage_name)
{
  const auto x = lmp.gather(positions, 3), damage = lmp.gather(damage_name, 1);
  std::vector<size_t> order(damage.size());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](size_t i) {
    return std::make_tuple(std::lround(x0[3 * i + 2] / 1e-5), std::lround(x0[3 * i + 1] / 1e-5),
                           std::lround(x0[3 * i] / 1e-5));
  };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key(a) < key(b); });
  SiteSnapshot s;
  for (size_t i : order) {
    for (int d = 0; d < 3; d++) s.x.push_back(x[3 * i + d]);
    s.damage.push_back(damage[i]);
  }
  return s;
}

SiteSnapshot run_and_snapshot(LammpsSession &lmp, const std::string &scene, const std::string &commands,
                              const std::string &positions)
{
  lmp.run(scene);
  const auto x0 = lmp.gather("x", 3);
  lmp.run(commands);
  return site_snapshot(lmp, x0, positions);
}

void expect_same_sites(const SiteSnapshot &a, const SiteSnapshot &b, double xtol, const std::string &what,
                       bool must_break)
{
  ASSERT_EQ(a.x.size(), b.x.size());
  double worst = 0.0;
  size_t at = 0;
  for (size_t k = 0; k < a.x.size(); k++)
    if (std::fabs(a.x[k] - b.x[k]) > worst) worst = std::fabs(a.x[k] - b.x[k]), at = k;
  if (worst > xtol) std::printf("worst at %zu: %g vs %g\n", at, a.x[at], b.x[at]);
  EXPECT_LE(worst, xtol) << what << ": largest position difference";
  int differ = 0;
  for (size_t k = 0; k < a.damage.size(); k++) differ += std::fabs(a.damage[k] - b.damage[k]) > 1e-12;
  EXPECT_EQ(differ, 0) << what << ": points whose damage differs";
  if (must_break)
    EXPECT_GT(*std::max_element(a.damage.begin(), a.damage.end()), 0.0) << what << ": the scene must break bonds";
}

double central_difference_force(LammpsSession &lmp, int atom, int axis, double x0, double h)
{
  const char *coord = axis == 0 ? "x" : axis == 1 ? "y" : "z";
  lmp.run(fmt::format("set atom {} {} {:.17g}\nrun 0", atom, coord, x0 + h));
  const double ep = lmp.thermo("pe");
  lmp.run(fmt::format("set atom {} {} {:.17g}\nrun 0", atom, coord, x0 - h));
  const double em = lmp.thermo("pe");
  lmp.run(fmt::format("set atom {} {} {:.17g}\nrun 0", atom, coord, x0));
  return -(ep - em) / (2.0 * h);
}

}    // namespace PDEM::test
