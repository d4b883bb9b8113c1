// pair_style pdem/lps: the linear peridynamic solid, an ordinary state-based law for any Poisson
// ratio, with real forces and masses like pdem/pmb and the same bonds, breaking and storage
// (BondedPair). The physics of a family is in laws/lps.h. Doc: doc/pair_pdem_lps.md.
#ifndef PDEM_PAIR_LPS_H
#define PDEM_PAIR_LPS_H

#include "laws/lps.h"
#include "pd/bonded_pair.h"

#include <functional>
#include <vector>

namespace PDEM {

class PairLPS : public BondedPair {
 public:
  explicit PairLPS(LAMMPS_NS::LAMMPS *);
  ~PairLPS() override;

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
  const char *style_name() const override { return "pdem/lps"; }
  void for_each_intact_bond(const std::function<void(const BondView &)> &visit) const override;
  // The stable-step micromodulus (laws::stable_step_micromodulus), PMB's c at nu = 1/4.
  double micromodulus_of(int itype, int jtype) const override { return step_micromodulus[itype][jtype]; }

 private:
  laws::Influence influence = laws::Influence::inverse;
  // Deck input: E and nu per type, s0 per type pair (NaN = not given).
  double *youngs = nullptr, *poisson = nullptr;
  double **crit_stretch_in = nullptr;
  // Derived in init_one().
  double *bulk = nullptr, *shear = nullptr;
  double **crit_stretch = nullptr, **step_micromodulus = nullptr;

  int weighted_volume_column = -1;    // m_i in FixBonds (NaN until this style built the families)
  // Per listed bond, beside BondedPair's list: k xi and k xi^2, with k = omega(xi) beta V_i V_j.
  struct LawBond {
    double k_xi, k_xi_xi;
  };
  std::vector<LawBond> law_bonds;
  // Per local and ghost point: m and the force state's coefficients (laws/lps.h) P of the last
  // evaluation and Q (P travels to ghosts every step, m and Q after every list update).
  std::vector<double> weighted_volume, volumetric, deviatoric;
  std::vector<double> coefficients;      // P_0 Q_0 P_1 Q_1 ... for the force loop
  std::vector<double> dilatation;        // per local point, the last evaluation's theta
  std::vector<double> deviatoric_sum;    // per local point, energy steps only: sum_j k xi^2 s^2
  bool ghost_constants_current = false;  // ghosts' m and Q communicated for this list
  std::vector<double> bond_geometry;     // one point's bonds: d_x | d_y | d_z | r | s

  void allocate();
  void derive_pair(int i, int j);
  void communicate_ghost_constants();
  // Point i's bonds' geometry into bond_geometry (the vector x_j - x_i only WITH_DIRECTION);
  // returns their count.
  template <bool WITH_DIRECTION> int gather_geometry(int i, const double *x);
  // Pass 1 of a step: bonds past their s0 break; then every point's dilatation and P, ghosts' too.
  void break_and_dilate();
  template <int TALLY> void eval();
  std::vector<double> force_before;    // f of local atoms before this style, for the global virial

  // BondedPair's hooks.
  void before_compile() override { law_bonds.clear(); }
  void set_bond_constants(int i, int p, int j, ListedBond &bond) override;
  void bond_listed(int b, int i, int p, int j) override;
  void list_updated(bool) override { ghost_constants_current = false; }
  void families_ready() override;
  double bond_list_bytes() const override;
};

}    // namespace PDEM

#endif
