// pair_style pdem/short/range: the short-range repulsive force between PD points (laws/short_range.h),
// the paper's PD-SRRFM baseline and stock LAMMPS peri's contact force, as a contact law for PD-PD
// pairs beside pair pdem/pmb (hybrid/overlay). Doc: doc/pair_pdem_short_range.md.
#ifndef PDEM_PAIR_SHORT_RANGE_H
#define PDEM_PAIR_SHORT_RANGE_H

#include "pair.h"

#include "laws/short_range.h"

namespace PDEM {

class PairShortRange : public LAMMPS_NS::Pair {
 public:
  explicit PairShortRange(LAMMPS_NS::LAMMPS *);
  ~PairShortRange() override;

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

 private:
  laws::ShortRangeRule rule;
  double factor = 15.0;        // EMU's factor in k = factor c / delta
  double spacing = 0.0;        // l; 0: the lattice's x spacing
  double spacing_used = 0.0;   // the one in force this run
  double **stiffness_in = nullptr;    // per type pair as given (NaN: from pdem/pmb)
  double **stiffness = nullptr;       // k per type pair, N/m^7
  bool stiffness_ready = false;
  void derive_stiffness();
  void allocate();
};

}    // namespace PDEM

#endif
