// The part of a bonded PD pair style that does not depend on its law: the families (built once
// from the reference configuration into FixBonds), the flat list of intact bonds the force loop
// walks (compiled when atoms migrate or are sorted, ghost partners refreshed at re-neighbourings,
// vanished partners resolved), breaking a bond, masses, the ghost cutoff and the stable step.
// pair pdem/pmb and pair pdem/lps derive from it and add their law: coefficients, the force loop,
// restart records. Doc: doc/architecture.md.
#ifndef PDEM_PD_BONDED_PAIR_H
#define PDEM_PD_BONDED_PAIR_H

#include "pair.h"
#include "pd/bonded_model.h"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace PDEM {

class FixBonds;
struct ArgReader;

class BondedPair : public LAMMPS_NS::Pair, public BondedModel {
 public:
  explicit BondedPair(LAMMPS_NS::LAMMPS *);
  ~BondedPair() override;

  void setup() override;
  void *extract(const char *, int &) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;

  // BondedModel
  FixBonds *bond_storage() const override { return bonds; }
  // Silling-Askari stable step, min over all points of sqrt(2 m_i / sum_j k_ij / xi_ij) over the
  // intact bonds, k_ij xi_ij being each listed bond's stiffness_length (collective). Recomputed only
  // when bonds broke or were re-listed.
  double stable_time_step() override;
  double horizon_length() const override { return horizon; }
  bool is_pd_type(int type) const override { return setflag && setflag[type][type]; }

 protected:
  // One intact bond as the force loop sees it; rebuilt when atoms migrate or are sorted.
  struct ListedBond {
    int j;                    // partner, local or ghost index
    std::uint16_t slot_i;     // position of j in i's family
    std::uint16_t slot_j;     // position of i in j's family, or ghost_slot when j is a ghost
    double inv_ref_length;    // 1/xi
    // k_ij xi_ij, k_ij = c beta V_i V_j the bond's stiffness (force per unit stretch) in the law's
    // own or its stable-step equivalent micromodulus c; 0 once broken.
    double stiffness_length;
    double crit_stretch;      // s0_ij (infinite once broken)
  };
  static constexpr std::uint16_t ghost_slot = 0xFFFF;

  double horizon = 0.0;
  bool partial_volume = true;
  bool surface_correction = false;
  std::vector<double> surface_factor;    // per local and ghost atom, when surface_correction
  double *density = nullptr;             // per type; NaN = not given
  double max_crit_stretch = 0.0;         // of any type pair: how far a bond reaches (ghost cutoff)

  FixBonds *bonds = nullptr;
  std::vector<ListedBond> bond_list;
  std::vector<int> first_bond;                    // CSR offsets into bond_list, per local atom
  std::vector<LAMMPS_NS::tagint> listed_tags;     // local atom IDs when the list was compiled
  std::vector<LAMMPS_NS::imageint> listed_images;
  bool list_stale = true;
  LAMMPS_NS::bigint breaks_here = 0;    // bonds broken on this rank (stable_time_step()'s cache)
  std::vector<double> *forward_values = nullptr;    // what pack/unpack_forward_comm carry

  // allocate(): setflag, cutsq and density for every type (the law allocates the rest).
  void allocate_types();
  // pair_style's first argument, the horizon (a usage line for the message when it is missing),
  // and the shared keywords' defaults.
  void read_horizon(int narg, char **arg, const char *usage);
  // Keywords of every bonded style (partial_volume, surface_correction); true if arg[iarg] was one.
  bool bonded_keyword(const ArgReader &args, int narg, char **arg, int iarg);
  // init_style() in three parts, in this order: the atom style, integrator, dimension and the one
  // bonded style per simulation; the bond storage (created on the first run); masses and the ghost
  // cutoff from the horizon and max_crit_stretch.
  void check_bonded_setup();
  void find_bond_storage();
  void set_ghost_cutoff();
  // At a step whose atoms may have moved between ranks or been sorted: refresh the ghost partners
  // or compile the list again, then resolve partners that vanished. Collective.
  void update_bond_list();
  void warn_if_step_unstable();    // at the set-up of a run; collective
  void break_bond(int i, ListedBond &bond);
  double partial_volume_of(int i, int j, double ref_length) const;    // beta of bond i-j
  // The same during a compile, from the spacings V^(1/3) it keeps per local and ghost point.
  double listed_partial_volume(int i, int j, double ref_length) const;
  std::vector<double> point_spacing;
  int local_index_of(LAMMPS_NS::tagint tag) const;
  virtual double bond_list_bytes() const;

  // The law's part of the list (called by the compile, in this order).
  virtual void before_compile() {}
  // The law's constants of listed bond i-j (slot p of i's family): stiffness_length, crit_stretch.
  virtual void set_bond_constants(int i, int p, int j, ListedBond &bond) = 0;
  // Bond b of the list (slot p of i's family, partner j) was just appended.
  virtual void bond_listed(int /*b*/, int /*i*/, int /*p*/, int /*j*/) {}
  // Bonds broken before this compile between two local points are handed to after_compile() when
  // this says so (the lattice rows keep them as empty slots).
  virtual bool wants_broken_local() const { return false; }
  virtual void after_compile(const std::vector<std::pair<int, ListedBond>> & /*broken_local*/) {}
  // After update_bond_list(): recompiled (else only ghost partners changed).
  virtual void list_updated(bool /*recompiled*/) {}
  virtual void families_ready() {}     // families just built, the list not yet compiled
  virtual std::string build_note() const { return ""; }    // appended to the "built N bonds" line
  virtual void bond_broke(int /*i*/, int /*j*/, bool /*local_pair*/) {}

 private:
  // (point, index into bond_list) of each listed bond to a ghost: what refresh_ghost_partners()
  // re-resolves, without walking the whole list at every re-neighbouring.
  std::vector<std::pair<int, int>> ghost_listed;
  // Intact bonds whose partner this rank could not find when compiling the list: (point, slot).
  std::vector<std::pair<int, int>> unresolved_partners;
  LAMMPS_NS::bigint list_generation = 0;
  LAMMPS_NS::bigint cached_generation = -1, cached_breaks = -1;
  double cached_local_dt = 0.0;
  std::vector<double> stiffness_sum;    // per local point: sum_j k_ij / xi_ij over intact bonds
  std::vector<int> intact_bonds;        // per local point: its intact listed bonds
  bool families_built = false;          // this pair style has used families (they must not vanish)
  bool warned_unstable_step = false;    // once per simulation

  void check_masses();
  void build_families();
  void compile_bond_list();
  void exchange_surface_factors();
  bool refresh_ghost_partners();
  void resolve_missing_partners();
  double lattice_spacing_max() const;
};

}    // namespace PDEM

#endif
