// pair_style pdem/pmb: bond-based PMB peridynamics with real forces and masses, damage and an
// optional elastic-perfectly-plastic bond. The physics of one bond is in laws/pmb.h; the families
// and the bond list are BondedPair's (pd/bonded_pair.h); this class adds the law's coefficients,
// its force loops (the list and the lattice rows) and its restart record. Doc: doc/pair_pdem_pmb.md.
#ifndef PDEM_PAIR_PMB_H
#define PDEM_PAIR_PMB_H

#include "pd/bonded_pair.h"
#include "pd/pmb_rows.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace PDEM {

class PairPMB : public BondedPair {
 public:
  explicit PairPMB(LAMMPS_NS::LAMMPS *);
  ~PairPMB() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  double memory_usage() override;

  // BondedModel
  const char *style_name() const override { return "pdem/pmb"; }
  void for_each_intact_bond(const std::function<void(const BondView &)> &visit) const override;
  double micromodulus_of(int itype, int jtype) const override { return micromodulus[itype][jtype]; }

 private:
  // Deck input per type pair; NaN = not given (then mixed from the two types).
  double **youngs_in = nullptr;
  double **crit_stretch_in = nullptr;
  double **fracture_energy_in = nullptr;
  double **yield_in = nullptr;
  double **alpha_in = nullptr;
  // Derived per type pair in init_one().
  double **micromodulus = nullptr, **crit_stretch = nullptr, **yield_stretch = nullptr, **alpha = nullptr;
  bool any_plastic = false, any_alpha = false;
  int plastic_column = -1, raise_column = -1;    // their state in FixBonds (bond and point columns)
  std::vector<double> raise_next;    // per local point: next step's compression raise (alpha only)
  // alpha: positions of the local points at the last evaluation, to tell a setup evaluation that
  // repeats it (nothing moved) from one at a new state; see raises_for_setup().
  std::vector<LAMMPS_NS::tagint> last_eval_tags;
  std::vector<double> last_eval_x;
  std::vector<double> setup_raise;             // per local and ghost point
  void raises_for_setup();

  // Permanent set s_p of each listed bond (plastic bonds only), kept here during a run so that the
  // force loop reads and writes it in list order; saved to both ends' family storage by
  // save_plastic_sets() when FixBonds asks (before atoms move, after a run, before a restart).
  std::vector<double> listed_plastic_set;
  bool plastic_sets_unsaved = false;
  void save_plastic_sets();
  // Lattice rows (pd/pmb_rows.h), for the force-only and global-energy steps of elastic bonds
  // (with or without alpha): the listed bonds between two local points that fit a row are
  // evaluated there, the others (rest_bonds) by the general loop. bond_list stays complete:
  // per-atom tallies, plasticity and computes use it, and a bond that breaks in either place
  // breaks in both.
  bool lattice_rows = true;       // pair_style keyword
  // The row loop evaluates elastic-brittle bonds (with or without alpha) only: a law that is not
  // says so here, and its bonds stay in the list.
  bool rows_allowed() const { return lattice_rows && !any_plastic; }
  bool mixed_precision = false;   // pair_style keyword precision: rows in single precision (pmb_rows.h)
  bool rows_active = false;
  RowBonds row_bonds;
  std::vector<int> row_point;       // row numbering (atom-ID order) -> local atom
  std::vector<int> row_number;      // local atom -> row numbering
  std::vector<int> row_of_point;    // row numbering -> the row whose bonds start there, or -1
  std::vector<int> rest_first, rest_bonds;    // per local atom: its listed bonds outside rows
  // Copies of those bonds, contiguous: through rest_bonds they are a sparse walk over the whole
  // list (a cache miss per bond; doc/performance.md section 11). The list stays the
  // authority: a bond broken by the rest loop is broken there and copied back; any other change
  // (a step on the list kernels, re-resolved ghost partners) marks the copies stale.
  std::vector<ListedBond> rest_copies;
  std::vector<double> bond_geometry;    // eval(): one point's bonds, d_x | d_y | d_z | r | s
  bool rest_copies_stale = false;
  void copy_rest_bonds();
  std::vector<double> row_coords, row_forces;  // x | y | z blocks in row numbering
  // Mixed precision: each row point's reference position (x0, in the frame of its current image)
  // and the single-precision displacements, forces and raises of a step.
  std::vector<double> row_anchor;    // 3 per point, interleaved
  std::vector<float> row_coords_mixed, row_forces_mixed;
  // Subtracted from every displacement, u = x - anchor - row_shift: the mean displacement of this
  // rank's row points with intact bonds, in steps of 1/64 horizon (recentre_rows()), so that a
  // body that moved far as a whole keeps its digits.
  double row_shift[3] = {0.0, 0.0, 0.0};
  bool warned_far_from_shift = false;    // once per run
  void recentre_rows();
  std::vector<std::pair<int, int>> rows_over_limit;
  // Per row slot: 1 once its listed bond is known broken (or it is a hole), so that the bonds a
  // sweep reports broken are looked up in the list once each.
  std::vector<std::uint8_t> row_slot_settled;
  // broken_local: bonds broken before the compile between local points (point, bond with its
  // constants), which rows take as empty slots.
  void compile_rows(const std::vector<std::pair<int, ListedBond>> &broken_local);
  // Energy only when the step tallies it; the rows' virial (sum x_i (x) f_i) added to `virial`
  // when it is not null.
  double eval_rows(bool with_energy, double *virial);
  template <class Real>
  double sweep_rows(std::vector<Real> &coords, std::vector<Real> &forces, bool with_energy, double *virial);
  double bond_list_bytes() const override;
  void clear_row_bond(int i, int j);
  std::vector<double> force_before;    // f of local atoms before this style, for the list's virial

  void allocate();
  void derive_pair(int i, int j);

  // BondedPair's hooks: the PMB constants of a bond, plastic sets kept in list order, the rows.
  void before_compile() override;
  void set_bond_constants(int i, int p, int j, ListedBond &bond) override;
  void bond_listed(int b, int i, int p, int j) override;
  bool wants_broken_local() const override { return rows_allowed(); }
  void after_compile(const std::vector<std::pair<int, ListedBond>> &broken_local) override { compile_rows(broken_local); }
  void list_updated(bool recompiled) override;
  std::string build_note() const override;
  void bond_broke(int i, int j, bool local_pair) override;
  template <int TALLY, bool PLASTIC, bool ALPHA, bool ROWS> void eval();
};

}    // namespace PDEM

#endif
