#include "analysis/compute_pdem_fields_atom.h"

#include "contact/contact_model.h"
#include "laws/continuum.h"
#include "pd/fix_pdem_bonds.h"
#include "pd/bonded_model.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

namespace PDEM {

namespace {

struct ValueName {
  const char *name;
  ComputeFieldsAtom::Value value;
  int columns;
};

constexpr ValueName value_names[] = {
    {"F", ComputeFieldsAtom::Value::deformation_gradient, 9},
    {"strain", ComputeFieldsAtom::Value::strain, 6},
    {"stress", ComputeFieldsAtom::Value::stress, 6},
    {"vonmises", ComputeFieldsAtom::Value::von_mises, 1},
    {"principal", ComputeFieldsAtom::Value::principal, 3},
    {"contact", ComputeFieldsAtom::Value::contact, 3},
    {"valid", ComputeFieldsAtom::Value::valid, 1},
};

constexpr const char *syntax =
    "expected 'compute ID group pdem/fields/atom value ...' with values among F strain stress vonmises "
    "principal contact valid";

// Reference and current positions of a bond's two ends disagree with the length the bond was built
// with by more than this (relative): x0 is not the configuration the families came from.
constexpr double reference_mismatch = 1e-6;

}    // namespace

ComputeFieldsAtom::ComputeFieldsAtom(LAMMPS *lmp, int narg, char **arg) : Compute(lmp, narg, arg)
{
  if (narg < 4) error->all(FLERR, "compute pdem/fields/atom: no values given; {}", syntax);
  for (int iarg = 3; iarg < narg; iarg++) {
    const ValueName *found = nullptr;
    for (const auto &v : value_names)
      if (std::strcmp(arg[iarg], v.name) == 0) found = &v;
    if (!found) error->all(FLERR, "compute pdem/fields/atom: unknown value '{}'; {}", arg[iarg], syntax);
    for (Value v : values)
      if (v == found->value) error->all(FLERR, "compute pdem/fields/atom: value '{}' is given twice", arg[iarg]);
    values.push_back(found->value);
    offset.push_back(ncols);
    ncols += found->columns;
    switch (found->value) {
      case Value::deformation_gradient:
      case Value::strain:
      case Value::valid: want_moments = true; break;
      case Value::stress:
      case Value::von_mises:
      case Value::principal: want_stress = true; break;
      case Value::contact: want_contact = true; break;
    }
  }
  peratom_flag = 1;
  size_peratom_cols = ncols == 1 ? 0 : ncols;
  scalar_flag = 1;    // PD points of the group whose shape tensor is singular
  extscalar = 1;
}

ComputeFieldsAtom::~ComputeFieldsAtom()
{
  memory->destroy(columns);
  memory->destroy(single);
}

void ComputeFieldsAtom::init()
{
  model = BondedModel::of(lmp);
  if (!model)
    error->all(FLERR, "compute pdem/fields/atom needs pair style pdem/pmb or another bonded PD style (alone or in pair "
                      "hybrid)");
  if (!atom->x0) error->all(FLERR, "compute pdem/fields/atom needs reference positions x0 (atom style peri)");
  if (want_moments && domain->triclinic && (domain->xperiodic || domain->yperiodic || domain->zperiodic))
    error->all(FLERR, "compute pdem/fields/atom: F, strain and valid need an orthogonal box when it is periodic");
  contact_pair = nullptr;
  if (want_contact) {
    contact_pair = ContactModel::of(lmp);
    if (!contact_pair)
      error->all(FLERR, "compute pdem/fields/atom: value 'contact' needs pair style pdem/hertz/mindlin (in pair "
                        "hybrid/overlay with pdem/pmb)");
    contact_pair->request_sphere_contact_force();
  }
}

void ComputeFieldsAtom::compute_peratom()
{
  invoked_peratom = update->ntimestep;
  if (atom->nmax > nmax) {
    nmax = atom->nmax;
    if (ncols == 1) {
      memory->destroy(single);
      memory->create(single, nmax, "pdem/fields/atom:vector");
      vector_atom = single;
    } else {
      memory->destroy(columns);
      memory->create(columns, nmax, ncols, "pdem/fields/atom:array");
      array_atom = columns;
    }
  }
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const double *vfrac = atom->vfrac;
  double **x = atom->x, **x0 = atom->x0;

  // Family sums of every local point, from one pass over the intact bonds.
  std::vector<laws::FamilyMoments> moments(want_moments ? nlocal : 0);
  std::vector<laws::Tensor3> bond_stress(want_stress ? nlocal : 0, laws::Tensor3::Zero());
  const double period[3] = {domain->xperiodic ? domain->xprd : 0.0, domain->yperiodic ? domain->yprd : 0.0,
                            domain->zperiodic ? domain->zprd : 0.0};
  tagint mismatch[2] = {0, 0};
  double mismatch_lengths[2] = {0.0, 0.0};
  if (want_moments || want_stress)
    model->for_each_intact_bond([&](const BondedModel::BondView &b) {
      const laws::Vector3 y(x[b.j][0] - x[b.i][0], x[b.j][1] - x[b.i][1], x[b.j][2] - x[b.i][2]);
      if (want_moments) {
        // x0 of a ghost is its owner's, not shifted by a period: fold the reference bond back.
        laws::Vector3 xi(x0[b.j][0] - x0[b.i][0], x0[b.j][1] - x0[b.i][1], x0[b.j][2] - x0[b.i][2]);
        for (int d = 0; d < 3; d++)
          if (period[d] > 0.0) xi(d) -= period[d] * std::nearbyint(xi(d) / period[d]);
        if (std::fabs(xi.norm() - b.ref_length) > reference_mismatch * b.ref_length && mismatch[0] == 0)
          mismatch[0] = atom->tag[b.i], mismatch[1] = atom->tag[b.j], mismatch_lengths[0] = xi.norm(),
          mismatch_lengths[1] = b.ref_length;
        moments[b.i].add(xi, y, b.weight_for_i);
        if (b.acts_on_j) moments[b.j].add(xi, y, b.weight_for_j);    // (-xi)(-xi)^T, (-y)(-xi)^T
      }
      if (want_stress) {
        // Half the bond's f (x) y on each end, per unit volume: sigma_i = 1/(2 V_i) sum_j f_ij (x) y_ij.
        const laws::Tensor3 yy = b.force_per_length * y * y.transpose();
        bond_stress[b.i].noalias() += (0.5 / vfrac[b.i]) * yy;
        if (b.acts_on_j) bond_stress[b.j].noalias() += (0.5 / vfrac[b.j]) * yy;
      }
    });
  if (mismatch[0] != 0)
    error->one(FLERR, "compute pdem/fields/atom: atoms {} and {} are {:.6g} apart in their reference positions x0, "
               "but their bond was {:.6g} long when the families were built; x0 must be the configuration of the "
               "first run (do not move PD points between creating them and the first run)",
               mismatch[0], mismatch[1], mismatch_lengths[0], mismatch_lengths[1]);

  const std::vector<double> *sphere_force = nullptr;
  if (want_contact && contact_pair->sphere_contact_force_step() == update->ntimestep &&
      contact_pair->sphere_contact_force().size() >= 3 * static_cast<size_t>(nlocal))
    sphere_force = &contact_pair->sphere_contact_force();

  auto *bonds = model->bond_storage();
  singular_here = 0;
  for (int i = 0; i < nlocal; i++) {
    double *out = row(i);
    for (int c = 0; c < ncols; c++) out[c] = 0.0;
    if (!(mask[i] & groupbit)) continue;
    const bool pd_point = bonds && bonds->built && model->is_pd_type(atom->type[i]);
    laws::Tensor3 F = laws::Tensor3::Identity();
    bool valid = false;
    if (want_moments && pd_point) {
      valid = laws::deformation_gradient(moments[i], F);
      if (!valid) singular_here++;
    }
    laws::Tensor3 sigma = want_stress && pd_point ? bond_stress[i] : laws::Tensor3::Zero();
    sigma = 0.5 * (sigma + sigma.transpose());    // symmetric by construction; remove round-off
    for (size_t k = 0; k < values.size(); k++) {
      double *o = out + offset[k];
      switch (values[k]) {
        case Value::deformation_gradient:
          for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) o[3 * a + b] = F(a, b);
          break;
        case Value::strain: laws::to_voigt(laws::green_lagrange_strain(F), o); break;
        case Value::stress: laws::to_voigt(sigma, o); break;
        case Value::von_mises: o[0] = laws::von_mises(sigma); break;
        case Value::principal: {
          const laws::Vector3 p = laws::principal_values(sigma);
          o[0] = p(0), o[1] = p(1), o[2] = p(2);
          break;
        }
        case Value::contact:
          if (sphere_force)
            for (int d = 0; d < 3; d++) o[d] = (*sphere_force)[3 * i + d];
          break;
        case Value::valid: o[0] = valid ? 1.0 : 0.0; break;
      }
    }
  }
}

double ComputeFieldsAtom::compute_scalar()
{
  invoked_scalar = update->ntimestep;
  if (!want_moments)
    error->all(FLERR, "compute pdem/fields/atom: its scalar (points with a singular shape tensor) needs one of the "
                      "values F, strain or valid");
  if (invoked_peratom != update->ntimestep) compute_peratom();
  bigint total = 0;
  MPI_Allreduce(&singular_here, &total, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  scalar = static_cast<double>(total);
  return scalar;
}

double ComputeFieldsAtom::memory_usage() { return (double) nmax * ncols * sizeof(double); }

}    // namespace PDEM
