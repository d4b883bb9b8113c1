// compute ID group pdem/damage/atom: per-point damage phi = 1 - intact/initial family volume.
#ifndef PDEM_COMPUTE_DAMAGE_ATOM_H
#define PDEM_COMPUTE_DAMAGE_ATOM_H

#include "compute.h"

namespace PDEM {

class ComputeDamageAtom : public LAMMPS_NS::Compute {
 public:
  ComputeDamageAtom(LAMMPS_NS::LAMMPS *, int, char **);
  ~ComputeDamageAtom() override;
  void init() override;
  void compute_peratom() override;
  double memory_usage() override;

 private:
  int nmax = 0;
  double *damage = nullptr;
};

}    // namespace PDEM

#endif
