// A LAMMPS instance for tests: open through the library interface, load the PDEM plugin, run
// commands, read per-atom data back in atom-ID order. Collective: every MPI rank makes the calls.
#ifndef PDEM_TEST_LAMMPS_SESSION_H
#define PDEM_TEST_LAMMPS_SESSION_H

#include <mpi.h>

#include <string>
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
  int natoms();
  // Per-atom data in ID order (IDs 1..N): "x", "v", "f", "c_ID", "f_ID", "d_name" ...; count columns.
  std::vector<double> gather(const std::string &name, int count);
  int rank() const { return me; }
  int nprocs() const { return np; }
  void *handle() const { return lmp; }

 private:
  void *lmp = nullptr;
  int me = 0, np = 1;
  std::string last_error();
  std::string execute(const std::string &commands);
};

// Bad-input checks: each case runs in a fresh session after `scene` and must fail with a message
// that contains `expected`.
struct ExpectedError {
  std::string commands, expected;
};
void expect_errors(const std::string &scene, const std::vector<ExpectedError> &cases);

// Folder for files a test writes (restart files, logs): unique per test, shared by its ranks.
std::string scratch_path(const std::string &file);

}    // namespace PDEM::test

#endif
