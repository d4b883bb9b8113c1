#include "analysis/compute_pdem_damage_atom.h"
#include "common/profile.h"

#include "pd/fix_pdem_bonds.h"
#include "pd/bonded_model.h"

#include "atom.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

using namespace LAMMPS_NS;

namespace PDEM {

ComputeDamageAtom::ComputeDamageAtom(LAMMPS *lmp, int narg, char **arg) : Compute(lmp, narg, arg)
{
  if (narg != 3) error->all(FLERR, "Illegal compute pdem/damage/atom command: it takes no arguments");
  peratom_flag = 1;
  size_peratom_cols = 0;
}

ComputeDamageAtom::~ComputeDamageAtom() { memory->destroy(damage); }

void ComputeDamageAtom::init()
{
  if (!BondedModel::of(lmp))
    error->all(FLERR, "Compute pdem/damage/atom needs pair style pdem/pmb or another bonded PD style (alone or "
                      "in pair hybrid)");
}

void ComputeDamageAtom::compute_peratom()
{
  profile::Scope timer(profile::damage);
  invoked_peratom = update->ntimestep;
  if (atom->nmax > nmax) {
    memory->destroy(damage);
    nmax = atom->nmax;
    memory->create(damage, nmax, "pdem/damage/atom:damage");
    vector_atom = damage;
  }
  // Before the first run there are no families yet: report zero damage.
  auto *bonds = FixBonds::find(modify);
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    damage[i] = (bonds && bonds->built && (mask[i] & groupbit)) ? bonds->damage(i) : 0.0;
}

double ComputeDamageAtom::memory_usage() { return (double) nmax * sizeof(double); }

}    // namespace PDEM
