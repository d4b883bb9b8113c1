// compute ID group pdem/fragments [damage_threshold phi] [min_points N]: connected components
// ("bodies") of the group's PD points over intact bonds, their masses and the eroded mass.
// Distributed: union-find over each rank's own points, then min-label propagation across ranks
// through ghost atoms. Doc: doc/compute_pdem_fragments.md.
#ifndef PDEM_COMPUTE_FRAGMENTS_H
#define PDEM_COMPUTE_FRAGMENTS_H

#include "compute.h"

#include <vector>

namespace PDEM {

class FixBonds;

class ComputeFragments : public LAMMPS_NS::Compute {
 public:
  ComputeFragments(LAMMPS_NS::LAMMPS *, int, char **);
  ~ComputeFragments() override;
  void init() override;
  void setup() override;
  void compute_vector() override;
  void compute_peratom() override;
  void compute_local() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  double memory_usage() override;

  // Positions in the global vector (0-based; decks use c_ID[k+1]).
  enum Entry {
    BODIES, FRAGMENTS, LOOSE_POINTS, MAIN_MASS, MAIN_POINTS, MAIN_LABEL, TOTAL_MASS, ERODED_MASS,
    FRAGMENT_MASS, DEBRIS_MASS, LARGEST_FRAGMENT_MASS, DAMAGED_ATTACHED_MASS, NUM_ENTRIES
  };

 private:
  double damage_threshold = 0.5;
  int min_points = 2;

  // One body's sums: on the rank that holds it after the rendezvous, complete.
  struct Body {
    LAMMPS_NS::tagint label;
    double points, mass, damaged_mass;
  };

  LAMMPS_NS::bigint computed_step = -1;    // step of the last analysis (-1: none since init)
  std::vector<LAMMPS_NS::tagint> label;    // per local and ghost atom; 0 = not a counted PD point
  std::vector<Body> bodies;                // the bodies this rank holds (rows of the local array)
  double values[NUM_ENTRIES] = {};
  int nmax_atom = 0, nmax_local = 0;
  double *label_out = nullptr;             // per-atom output
  double **local_out = nullptr;            // local array: label, points, mass

  void analyse();
  void label_components(const FixBonds &bonds, const std::vector<char> &counted);
  void sum_bodies(const FixBonds &bonds, const std::vector<char> &counted);
};

}    // namespace PDEM

#endif
