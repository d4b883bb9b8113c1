// fix ID group pdem/damage N file.h5 [threshold phi] [fields name ...] [globals name ...]: every N
// steps, one HDF5 snapshot of the group (ids, types, reference and current positions, displacement,
// velocity, damage, named per-atom quantities; named global values as attributes) plus an XDMF
// sidecar for ParaView. Doc: doc/fix_pdem_damage.md.
#ifndef PDEM_FIX_DAMAGE_H
#define PDEM_FIX_DAMAGE_H

#include "fix.h"

#include <string>
#include <vector>

namespace PDEM {

class FixDamageOutput : public LAMMPS_NS::Fix {
 public:
  FixDamageOutput(LAMMPS_NS::LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  void post_run() override;

 private:
  struct Field {
    std::string label;    // as named in the deck, e.g. c_stress[1]
    char kind;            // 'c', 'f' or 'v'
    std::string id;
    int column;           // 0 = a vector, k = column k of an array
  };
  std::string file, xdmf_file;
  double threshold = -1.0;    // write only points with damage > threshold (< 0: all)
  bool last_snapshot = false; // also write the last step of every run
  // Deflate level of the datasets (0: none). Level 1 packs these doubles as well as 4 within 1%, in
  // three quarters of the time, which rank 0 spends while the other ranks wait (doc/performance.md 7.4).
  int deflate_level = 1;
  std::vector<Field> fields;
  std::vector<Field> globals;    // global values, written as attributes of each snapshot
  int x0_index = -1;          // per-atom custom array "pdem_x0" (reference positions)
  std::vector<std::pair<LAMMPS_NS::bigint, int>> snapshots;    // (step, points) written so far
  LAMMPS_NS::bigint last_written = -1;

  void write_snapshot();
  void write_xdmf() const;
  std::vector<double> field_values(const Field &) const;
  void check_global(const Field &) const;
  double global_value(const Field &) const;
};

}    // namespace PDEM

#endif
