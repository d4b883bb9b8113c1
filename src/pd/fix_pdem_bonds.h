// Bond families of the PD points, stored per atom so they migrate with atoms and go into restarts.
//
// Internal: created by pair pdem/pmb (style PDEM/BONDS); decks never name it. Each PD point keeps
// its family as partners sorted by atom ID, with the reference length and the state of every bond.
// The per-step force loop does not read this storage: the pair style compiles it into a flat
// local-index bond list whenever atoms migrate or are re-sorted.
#ifndef PDEM_FIX_BONDS_H
#define PDEM_FIX_BONDS_H

#include "common/fix_peratom_records.h"

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace PDEM {

class FixBonds : public FixPerAtomRecords {
 public:
  FixBonds(LAMMPS_NS::LAMMPS *, int, char **);
  ~FixBonds() override;

  // The one storage of a simulation: its fix ID, and the fix itself if it exists (computes, the
  // output fix and the contact style read damage from it without knowing the bonded style).
  static constexpr const char *fix_id = "PDEM_BONDS";
  static FixBonds *find(LAMMPS_NS::Modify *modify);

  // Sizes the per-bond arrays once families are known; keeps any existing content.
  void set_width(int max_partners);

  // State of a bond law declared by name: one double per point, or per bond, grown, copied,
  // migrated and restarted with the families, so that a law adds state without touching this
  // class. Declaring a column again returns the same column; one read from a restart file exists
  // before its style declares it (its values are the file's). `initial` fills new points and bonds.
  int point_column(const std::string &name, double initial);
  int bond_column(const std::string &name, double initial);
  double *point_values(int column) const { return point_columns[column].values; }
  double **bond_values(int column) const { return bond_columns[column].values; }
  // A new family's bond p of point i: every bond column back to its initial value.
  void reset_bond_state(int i, int p);

  // Hooks for state pair pdem/pmb keeps in its own bond list during a run (plastic sets): saved
  // here before atoms move between ranks or are re-sorted (pre-exchange, and the first atom packed
  // for migration, as fix balance migrates atoms in its own pre-exchange), at the end of each run
  // and before a restart file is written. Nothing is called when no pair style registered a saver.
  int setmask() override;
  void setup_pre_exchange() override { save_listed_state(); }
  void pre_exchange() override { save_listed_state(); }
  void min_pre_exchange() override { save_listed_state(); }
  void post_run() override;
  std::function<void(bool run_end)> listed_state_saver;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;
  // Bytes the families of `npoints` points take (memory_usage() counts every allocated slot:
  // LAMMPS grows per-atom arrays in large chunks, so for a small body most of them are unused).
  double bytes_for_points(int npoints) const;

  // Index of `partner_tag` in the family of local atom i, or -1 (families are sorted by tag).
  int find_partner(int i, LAMMPS_NS::tagint partner_tag) const;
  double damage(int i) const
  {
    return family_volume[i] > 0.0 ? broken_volume[i] / family_volume[i] : 0.0;
  }

  bool built = false;        // families exist (built at the first run, or read from a restart)
  int max_partners = 0;      // width of the per-bond arrays, the same on every rank

  int *npartner = nullptr;                   // family size of each atom
  LAMMPS_NS::tagint *owner = nullptr;        // the atom's ID when its family was built (IDs must not change)
  LAMMPS_NS::tagint **partner = nullptr;     // partner atom IDs, ascending
  double **ref_length = nullptr;             // |X_j - X_i| in the reference configuration
  unsigned char **broken = nullptr;          // 1 once the bond has broken (never heals)
  double *family_volume = nullptr;           // sum of beta V_j over the initial family
  double *broken_volume = nullptr;           // the part of it whose bonds have broken
  bool restored = false;                     // read from a restart file, not evaluated since

  // Bonds broken since a contact style last looked, as (local point, local or ghost partner):
  // pair pdem/hertz/mindlin asks for them (a PD pair that loses its bond may touch from then on)
  // and empties the log each step. Nothing is recorded unless asked for. Indices are valid until
  // the next re-neighbouring, when pair pdem/pmb empties the log.
  bool record_breaks = false;
  std::vector<std::pair<int, int>> breaks_since_look;

 private:
  int nmax_local = 0;
  void save_listed_state(bool run_end = false)
  {
    if (listed_state_saver) listed_state_saver(run_end);
  }
  template <class Values> struct Column {
    std::string name;
    double initial;
    Values values;
  };
  std::vector<Column<double *>> point_columns;
  std::vector<Column<double **>> bond_columns;
  void grow_bond_arrays(int nrows);
  int values_per_atom(int n) const
  {
    return 4 + static_cast<int>(point_columns.size()) + n * (3 + static_cast<int>(bond_columns.size()));
  }
};

}    // namespace PDEM

#endif
