// compute ID group pdem/fields/atom value ...: continuum fields of PD points from their intact
// families (deformation gradient, Green-Lagrange strain, bond-force stress and its invariants)
// and the force each point receives from DEM spheres. Tensor algebra: laws/continuum.h.
// Doc: doc/compute_pdem_fields_atom.md.
#ifndef PDEM_COMPUTE_FIELDS_ATOM_H
#define PDEM_COMPUTE_FIELDS_ATOM_H

#include "compute.h"

#include <vector>

namespace PDEM {

class BondedModel;
class ContactModel;

class ComputeFieldsAtom : public LAMMPS_NS::Compute {
 public:
  ComputeFieldsAtom(LAMMPS_NS::LAMMPS *, int, char **);
  ~ComputeFieldsAtom() override;
  void init() override;
  void compute_peratom() override;
  double compute_scalar() override;
  double memory_usage() override;

  // Output blocks, in the order a deck names them; each adds its columns.
  enum class Value { deformation_gradient, strain, stress, von_mises, principal, contact, valid };

 private:
  std::vector<Value> values;
  std::vector<int> offset;    // first column of each value
  int ncols = 0;
  bool want_moments = false, want_stress = false, want_contact = false;
  BondedModel *model = nullptr;
  ContactModel *contact_pair = nullptr;
  int nmax = 0;
  double **columns = nullptr;    // nmax x ncols (vector_atom aliases column 0 when ncols == 1)
  double *single = nullptr;
  LAMMPS_NS::bigint singular_here = 0;    // PD points of the group with a singular shape tensor

  double *row(int i) { return ncols == 1 ? &single[i] : columns[i]; }
};

}    // namespace PDEM

#endif
