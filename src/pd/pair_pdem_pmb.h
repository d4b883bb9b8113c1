// pair_style pdem/pmb: bond-based PMB peridynamics with real forces and masses, damage and an
// optional elastic-perfectly-plastic bond. The physics of one bond is in laws/pmb.h; this class
// owns the bond list and the LAMMPS glue. Doc: doc/pair_pdem_pmb.md.
#ifndef PDEM_PAIR_PMB_H
#define PDEM_PAIR_PMB_H

#include "pair.h"
#include "pd/bonded_model.h"
#include "pd/pmb_rows.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace PDEM {

class FixBonds;

class PairPMB : public LAMMPS_NS::Pair, public BondedModel {
 public:
  explicit PairPMB(LAMMPS_NS::LAMMPS *);
  ~PairPMB() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void setup() override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  double memory_usage() override;
  void *extract(const char *, int &) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;

  // BondedModel
  const char *style_name() const override { return "pdem/pmb"; }
  FixBonds *bond_storage() const override { return bonds; }
  // Silling-Askari stable step, min over all points of sqrt(2 m_i / sum_j c_ij beta V_i V_j / xi_ij)
  // over the intact bonds (collective). Recomputed only when bonds broke or were re-listed.
  double stable_time_step() override;
  void for_each_intact_bond(const std::function<void(const BondView &)> &visit) const override;
  double horizon_length() const override { return horizon; }
  bool is_pd_type(int type) const override { return setflag && setflag[type][type]; }
  double micromodulus_of(int itype, int jtype) const override { return micromodulus[itype][jtype]; }

 private:
  // One intact bond as the force loop sees it; rebuilt when atoms migrate or are sorted.
  struct ListedBond {
    int j;                    // partner, local or ghost index
    std::uint16_t slot_i;     // position of j in i's family
    std::uint16_t slot_j;     // position of i in j's family, or ghost_slot when j is a ghost
    double inv_ref_length;    // 1/xi
    double stiffness_length;  // c_ij beta V_i V_j xi (0 once broken); force = this / xi * s
    double crit_stretch;      // s0_ij (infinite once broken)
  };
  static constexpr std::uint16_t ghost_slot = 0xFFFF;

  double horizon = 0.0;
  bool partial_volume = true;
  bool surface_correction = false;
  std::vector<double> surface_factor;    // per local and ghost atom, when surface_correction

  // Deck input per type pair; NaN = not given (then mixed from the two types).
  double *density = nullptr;           // per type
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
  std::vector<double> *forward_values = nullptr;    // what pack/unpack_forward_comm carry
  void raises_for_setup();
  double max_crit_stretch = 0.0;

  FixBonds *bonds = nullptr;
  std::vector<ListedBond> bond_list;
  // Permanent set s_p of each listed bond (plastic bonds only), kept here during a run so that the
  // force loop reads and writes it in list order; saved to both ends' family storage by
  // save_plastic_sets() when FixBonds asks (before atoms move, after a run, before a restart).
  std::vector<double> listed_plastic_set;
  bool plastic_sets_unsaved = false;
  void save_plastic_sets();
  std::vector<int> first_bond;                  // CSR offsets into bond_list, per local atom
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
  bool warned_unstable_step = false;     // once per simulation
  void warn_if_step_unstable();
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
  double bond_list_bytes() const;
  void clear_row_bond(int i, int j);
  std::vector<LAMMPS_NS::tagint> listed_tags;   // local atom IDs when the list was compiled
  std::vector<LAMMPS_NS::imageint> listed_images;
  // (point, index into bond_list) of each listed bond to a ghost: what refresh_ghost_partners()
  // re-resolves, without walking the whole list at every re-neighbouring.
  std::vector<std::pair<int, int>> ghost_listed;
  bool list_stale = true;
  LAMMPS_NS::bigint list_generation = 0, breaks_here = 0;    // for stable_time_step()'s cache
  LAMMPS_NS::bigint cached_generation = -1, cached_breaks = -1;
  double cached_local_dt = 0.0;
  std::vector<double> stiffness_sum;    // per local point: sum_j k_ij / xi_ij over intact bonds
  std::vector<int> intact_bonds;        // per local point: its intact listed bonds
  bool families_built = false;    // this pair style has used families (they must not vanish)
  std::vector<double> force_before;    // f of local atoms before this style, for the list's virial

  void allocate();
  void derive_pair(int i, int j);
  void check_masses();
  void build_families();
  void compile_bond_list();
  void exchange_surface_factors();
  bool refresh_ghost_partners();
  // Intact bonds whose partner this rank could not find when compiling the list: (point, slot).
  std::vector<std::pair<int, int>> unresolved_partners;
  void resolve_missing_partners();
  int local_index_of(LAMMPS_NS::tagint tag) const;
  double lattice_spacing_max() const;
  void break_bond(int i, ListedBond &bond);
  double partial_volume_of(int i, int j, double ref_length) const;    // beta of bond i-j
  template <int TALLY, bool PLASTIC, bool ALPHA, bool ROWS> void eval();
};

}    // namespace PDEM

#endif
