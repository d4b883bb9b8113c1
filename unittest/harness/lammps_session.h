// A LAMMPS instance for tests: open through the library interface, load the PDEM plugin, run
// commands, read per-atom data back in atom-ID order. Collective: every MPI rank makes the calls.
// Keep one session alive at a time: LAMMPS's plugin list is process-wide, and LAMMPS 4Feb2025
// ignores a second `plugin load` while another instance holds the plugin.
#ifndef PDEM_TEST_LAMMPS_SESSION_H
#define PDEM_TEST_LAMMPS_SESSION_H

#include <mpi.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace PDEM::test {

class LammpsSession {
 public:
  // `plugin` is loaded with `plugin load` unless empty. Set PDEM_TEST_VERBOSE=1 to see LAMMPS output.
  explicit LammpsSession(const std::string &plugin = PDEM_PLUGIN_FILE, MPI_Comm comm = MPI_COMM_WORLD);
  ~LammpsSession();
  LammpsSession(const LammpsSession &) = delete;
  LammpsSession &operator=(const LammpsSession &) = delete;

  // Runs commands (one per line); a LAMMPS error fails the current test with its message.
  void run(const std::string &commands);
  // Runs commands expecting an error; returns its message ("" if none came).
  std::string error_of(const std::string &commands);

  double thermo(const std::string &keyword);          // e.g. "pe", "ke", "step"
  double global_compute(const std::string &id);       // a compute's global scalar
  double global_compute(const std::string &id, int index);    // element of its global vector
  double equal_variable(const std::string &name);     // an equal-style variable
  double fix_vector(const std::string &id, int index);    // element of a fix's global vector
  int natoms();
  // Per-atom data in ID order (IDs 1..N): "x", "v", "f", "c_ID", "f_ID", "d_name" ...; count columns.
  std::vector<double> gather(const std::string &name, int count);
  int rank() const { return me; }
  static int world_rank()
  {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
  }
  static int world_size()
  {
    int np = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &np);
    return np;
  }
  int nprocs() const { return np; }
  void *handle() const { return lmp; }

 private:
  void *lmp = nullptr;
  int me = 0, np = 1;
  bool holds_plugin = false;
  std::string last_error();
  std::string execute(const std::string &commands);
};

// Bad-input checks: each case runs in a fresh session after `scene` and must fail with a message
// that contains `expected`.
struct ExpectedError {
  std::string commands, expected;
};
void expect_errors(const std::string &scene, const std::vector<ExpectedError> &cases);

// The error read_restart gives for a restart file of `scene` whose layout tag (the bytes of
// `tag`: a 4-byte integer in a pair style's record, a double in the bond storage's) was changed
// in its first byte, as a file of another plugin version would have it. The tag must occur
// exactly once in the file.
std::string error_reading_another_layout(const std::string &scene, const std::string &tag);
template <class Tag> std::string error_reading_another_layout(const std::string &scene, Tag tag)
{
  return error_reading_another_layout(scene, std::string(reinterpret_cast<const char *>(&tag), sizeof(tag)));
}

// 1-rank against all-rank runs of one scenario, in one MPI job: `scenario(session, preamble)` runs
// first on rank 0 alone (MPI_COMM_SELF) with preamble "newton on", then on every rank with
// "newton on" and "newton off", each followed by "processors * 1 1" (split along x); rank 0 calls
// `compare(serial, parallel, preamble)`. Other ranks take part in the parallel runs only.
template <class Scenario, class Compare>
void compare_one_and_all_ranks(Scenario scenario, Compare compare)
{
  int me = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &me);
  decltype(scenario(std::declval<LammpsSession &>(), std::string())) serial{};
  if (me == 0) {
    LammpsSession one(PDEM_PLUGIN_FILE, MPI_COMM_SELF);
    serial = scenario(one, "newton on");
  }
  for (const std::string newton : {"newton on", "newton off"}) {
    LammpsSession all;
    const auto parallel = scenario(all, newton + "\nprocessors * 1 1");
    if (me == 0) compare(serial, parallel, newton);
  }
}

// The start of a contact deck: SI units, `atom_style`, an atom map, ghost velocities, a fixed cubic
// box [-half_width, half_width]^3 with `ntypes` atom types.
std::string contact_box(const std::string &atom_style, double half_width, int ntypes);

// Two spheres of density 7833 (steel) and radius R on the x axis, `gap` apart, approaching at
// relative speed v (atom 1 from -x at +v/2, atom 2 from +x at -v/2), in a fixed 0.2 m box, with
// atom style sphere and ghost velocities; then `pair_lines` and fix nve/sphere. `preamble` goes
// first (newton, processors).
std::string two_sphere_scene(double R, double gap, double v, const std::string &pair_lines,
                             const std::string &preamble = "");

// A steel ball (density 7833) of radius R, type 1, over a bed: a steel sphere of radius 100 m,
// type 2, effectively flat and not integrated, its top at z = 0. The ball's centre is at height
// z0, its velocity (vx, 0, vz); then `pair_lines`, `extra` and fix nve/sphere on the ball (group
// ball). `preamble` goes first.
std::string ball_over_bed(double R, double z0, double vx, double vz, const std::string &pair_lines,
                          const std::string &extra = "", const std::string &preamble = "");

// Per-atom positions and damage keyed by lattice site (atom IDs depend on how many ranks created
// the atoms): site_snapshot() orders the gathered `positions` (3 values per atom, e.g. "x" or
// unwrapped coordinates from a compute) and `damage` by the sites x0 gathered at the start.
struct SiteSnapshot {
  std::vector<double> x, damage;
};
SiteSnapshot site_snapshot(LammpsSession &lmp, const std::vector<double> &x0, const std::string &positions = "x",
                           const std::string &damage = "c_dmg");
// Runs `scene`, gathers the sites, runs `commands` and takes the snapshot.
SiteSnapshot run_and_snapshot(LammpsSession &lmp, const std::string &scene, const std::string &commands,
                              const std::string &positions = "x");
// Positions within xtol, the same damage everywhere (1e-12), and (must_break) some damage in a.
void expect_same_sites(const SiteSnapshot &a, const SiteSnapshot &b, double xtol, const std::string &what,
                       bool must_break = true);

// -dE/dx of the session's potential energy (thermo pe) along `axis` (0..2) of atom `atom` (an ID)
// at coordinate x0, by central differences with step h (the atom is put back at x0 afterwards).
double central_difference_force(LammpsSession &lmp, int atom, int axis, double x0, double h);

// Folder for files a test writes (restart files, logs): unique per test, shared by its ranks.
std::string scratch_path(const std::string &file);

// The log LAMMPS writes while a fresh session runs `commands` (for warnings, which the library
// interface does not return): its text on rank 0, empty on the other ranks. `name` is the log's
// file name in the test's scratch folder.
std::string log_of(const std::string &commands, const std::string &name = "session.log");
// How often `what` occurs in `text`.
size_t occurrences(const std::string &text, const std::string &what);

// The whole content of a file (a LAMMPS log, a restart file), empty if it cannot be read.
std::string read_file(const std::string &path);

// The opening lines of a PD deck: SI units, `atom_style` with an atom map, shrink-wrapped
// boundaries; with a neighbor mode ("bin" or "multi", for decks with spheres) also ghost
// velocities (contact damping needs them) and a neighbor skin of 0.1 mm.
std::string pd_deck_header(const std::string &atom_style = "peri", const std::string &neighbor_mode = "");

}    // namespace PDEM::test

#endif
