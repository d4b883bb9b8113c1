// The law-independent glue of a bonded PD pair style: set-up checks, the bond storage, masses,
// the ghost cutoff, the list's upkeep at re-neighbourings and the stable step. Families and the
// list compile are in bonded_pair_families.cpp and bonded_pair_list.cpp.
#include "pd/bonded_pair.h"

#include "common/adaptive_step.h"
#include "common/parse.h"
#include "common/profile.h"
#include "laws/pmb.h"
#include "pd/fix_pdem_bonds.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

namespace PDEM {

namespace {
// Masses and volumes come from decks with a handful of digits; tolerate that, not a factor.
constexpr double mass_tolerance = 1.0e-6;
}    // namespace

BondedPair::BondedPair(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 0;
  restartinfo = 1;
  one_coeff = 0;
  manybody_flag = 1;              // a bond's force is not a function of the pair distance alone
  no_virial_fdotr_compute = 1;    // ghost forces are not used, so f.r over ghosts is wrong
  centroidstressflag = CENTROID_SAME;
  register_model(lmp);    // a second bonded style is refused in init_style()
}

BondedPair::~BondedPair()
{
  // The bond storage outlives this style (it keeps the families for a later pair style).
  if (auto *storage = FixBonds::find(modify)) storage->listed_state_saver = nullptr;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(density);
  }
  // The storage fix may already be gone (plugin unload, `unfix`); never touch a stale pointer.
  if (modify && modify->get_fix_by_id(FixBonds::fix_id)) modify->delete_fix(FixBonds::fix_id);
}

void BondedPair::allocate_types()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  memory->create(density, n, "pair:density");
  for (int i = 0; i < n; i++) {
    density[i] = not_given;
    for (int j = 0; j < n; j++) setflag[i][j] = 0;
  }
}

void BondedPair::read_horizon(int narg, char **arg, const char *usage)
{
  if (narg < 1) error->all(FLERR, "Illegal pair_style {} command: expected '{}'", style_name(), usage);
  horizon = utils::is_double(arg[0]) ? text_to_double(arg[0]) : 0.0;
  if (!(std::isfinite(horizon) && horizon > 0.0))
    error->all(FLERR, "pair_style {}: the horizon (first argument) must be a positive length, got '{}'", style_name(),
               arg[0]);
  partial_volume = true;
  surface_correction = false;
}

bool BondedPair::bonded_keyword(const ArgReader &args, int narg, char **arg, int iarg)
{
  if (strcmp(arg[iarg], "partial_volume") == 0) partial_volume = args.yes_no(narg, arg, iarg);
  else if (strcmp(arg[iarg], "surface_correction") == 0) surface_correction = args.yes_no(narg, arg, iarg);
  else return false;
  return true;
}

void BondedPair::check_bonded_setup()
{
  const char *style = style_name();
  if (!atom->rmass_flag || !atom->vfrac_flag)
    error->all(FLERR, "Pair style {} needs per-atom mass and volume: use 'atom_style peri' or "
                      "'atom_style hybrid sphere peri'", style);
  if (atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "Pair style {} needs an atom map: add 'atom_modify map array' before the box is created",
               style);
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Pair style {} does not support run_style respa: use run_style verlet", style);
  if (domain->dimension != 3)
    error->all(FLERR, "Pair style {} is three-dimensional (micromoduli and families in a sphere): 'dimension 2' "
                      "is not supported", style);
  // A second bonded style (two sub-styles of one hybrid) would share the one bond storage fix.
  if (BondedModel *model = register_model(lmp); model != this)
    error->all(FLERR, "Pair style {} may be used once per simulation, and not beside another bonded PD style "
                      "({}): give all PD types to one sub-style (an interface between types I J is a pair_coeff "
                      "I J line)", style, model->style_name());
}

void BondedPair::find_bond_storage()
{
  const char *style = style_name();
  bonds = FixBonds::find(modify);
  if (!bonds && families_built)
    error->all(FLERR, "Pair {}: its bond storage fix {} was deleted (unfix or plugin unload); the bond families "
                      "and their broken bonds are lost and cannot be rebuilt. Define the pair style anew to start "
                      "from the current configuration", style, FixBonds::fix_id);
  if (!bonds) bonds = dynamic_cast<FixBonds *>(modify->add_fix(std::string(FixBonds::fix_id) + " all PDEM/BONDS"));
  if (!bonds) error->all(FLERR, "Pair style {} could not create its bond storage fix {}", style, FixBonds::fix_id);
}

void BondedPair::set_ghost_cutoff()
{
  // Ghosts must reach every partner of a local point until the next reneighbouring: the longest
  // intact bond plus the skin (each of two atoms may move skin/2 before a rebuild is forced). The
  // longest intact bond is followed to a stretch of at most reach_stretch_limit: an "unbreakable"
  // s0 (1e10) would ask for ghosts from the whole universe, and a bond stretched to twice its
  // length has long left the elastic solid; one that grows beyond the ghosts stops the run with
  // an error naming it (resolve_missing_partners()).
  constexpr double reach_stretch_limit = 1.0;
  // The reach takes the largest PD spacing V^(1/3): a DEM sphere given PD coefficients by a
  // wildcard (pair_coeff * *) would bring its own volume in and stretch the ghosts over the box;
  // its mass against rho V names the atom first.
  check_masses();
  const double family_reach = horizon + (partial_volume ? 0.5 * lattice_spacing_max() : 0.0);
  const double ghost_cut = family_reach * (1.0 + std::min(max_crit_stretch, reach_stretch_limit)) + neighbor->skin;
  const double box = std::max({domain->xprd, domain->yprd, domain->zprd});
  // A few points closer than the horizon (the tests' bonds) are fine; a cutoff of a hundred boxes
  // is a horizon given in the wrong units, and LAMMPS's ghost exchange over it would not end.
  if (!(ghost_cut <= 100.0 * box))
    error->all(FLERR, "Pair {}: the horizon {} gives a ghost cutoff of {:.6g}, more than 100 times the box "
                      "({:.6g}): the ghost exchange would not end; the horizon is a few lattice spacings (e.g. "
                      "3 dx)",
               style_name(), horizon, ghost_cut, box);
  if (comm->cutghostuser < ghost_cut) {
    comm->cutghostuser = ghost_cut;
    if (comm->me == 0)
      utils::logmesg(lmp, "pair {}: ghost cutoff set to {:.6g} (horizon {:.6g} + bond reach + skin)\n", style_name(),
                     ghost_cut, horizon);
  }
}

void BondedPair::setup()
{
  // (masses were checked in init_style(), which every run calls just before)
  if (!bonds->built) build_families();
  families_built = true;
  list_stale = true;
}

void BondedPair::check_masses()
{
  const int *type = atom->type;
  const double *rmass = atom->rmass, *vfrac = atom->vfrac;
  for (int i = 0; i < atom->nlocal; i++) {
    const int t = type[i];
    if (!setflag[t][t]) continue;
    if (!(vfrac[i] > 0.0))
      error->one(FLERR, "Pair {}: atom {} of type {} has volume {}; set PD point volumes with "
                        "'set type {} volume <V>'", style_name(), atom->tag[i], t, vfrac[i], t);
    const double expected = density[t] * vfrac[i];
    if (std::fabs(rmass[i] - expected) > mass_tolerance * expected)
      error->one(FLERR, "Pair {}: atom {} of type {} has mass {} but rho*volume = {}*{} = {}; PD points "
                        "carry real masses: use 'set type {} mass {}' (set density would give a sphere's mass)",
                 style_name(), atom->tag[i], t, rmass[i], density[t], vfrac[i], expected, t, expected);
  }
}

void BondedPair::update_bond_list()
{
  if (surface_correction && (list_stale || neighbor->ago == 0)) exchange_surface_factors();
  if (!(list_stale || neighbor->ago == 0)) return;    // the same on every rank
  bool refreshed = false;
  if (!list_stale) {
    profile::Scope timer(profile::pmb_ghosts);
    refreshed = refresh_ghost_partners();
  }
  profile::Scope timer(profile::pmb_relist);
  if (!refreshed) compile_bond_list();
  resolve_missing_partners();
  list_updated(!refreshed);
  bonds->breaks_since_look.clear();    // local indices may have changed; contacts rebuild their list
}

// A fixed time step above the PD stability limit makes a body shatter by itself before anything
// touches it: warned once per simulation, at the set-up of a run in which no fix pdem/adapt with
// its pd criterion keeps the step below the limit. Collective.
void BondedPair::warn_if_step_unstable()
{
  if (adaptive_step_limits(modify, "pd")) return;
  const double limit = stable_time_step();
  if (update->dt > absurd_step_factor * limit)
    error->all(FLERR, "pair {}: timestep {:.6g} is more than {:.0f} times the PD stability limit {:.6g}: the "
                      "first steps would end in non-numeric coordinates. Use a timestep of at most {:.3g} (0.8 of the "
                      "limit) or fix pdem/adapt",
               style_name(), update->dt, absurd_step_factor, limit, 0.8 * limit);
  if (warned_unstable_step || !(update->dt > limit)) return;
  warned_unstable_step = true;
  if (comm->me == 0)
    error->warning(FLERR, "pair {}: timestep {:.6g} is above the PD stability limit {:.6g} (Silling-Askari, "
                          "the stiffest point's bonds): the bodies will break up by themselves. Use a timestep of "
                          "at most {:.3g} (0.8 of the limit) or fix pdem/adapt",
                   style_name(), update->dt, limit, 0.8 * limit);
}

double BondedPair::stable_time_step()
{
  const int nlocal = atom->nlocal;
  if (list_generation != cached_generation) {
    // A new list: the bond sums of every point, once. Breaking bonds then updates them in
    // break_bond(), so a step in which bonds broke costs O(points) here, not O(bonds).
    stiffness_sum.assign(nlocal, 0.0);    // sum_j k_ij / xi_ij over intact bonds, k = c beta V_i V_j
    intact_bonds.assign(nlocal, 0);
    for (int i = 0; i < nlocal; i++)
      for (int b = first_bond[i]; b < first_bond[i + 1]; b++) {
        const ListedBond &bond = bond_list[b];
        if (bond.stiffness_length == 0.0) continue;
        const double k_over_xi = bond.stiffness_length * bond.inv_ref_length * bond.inv_ref_length;
        stiffness_sum[i] += k_over_xi, intact_bonds[i]++;
        if (bond.slot_j != ghost_slot) stiffness_sum[bond.j] += k_over_xi, intact_bonds[bond.j]++;
      }
    cached_generation = list_generation;
    cached_breaks = -1;
  }
  if (breaks_here != cached_breaks) {
    cached_local_dt = HUGE_VAL;
    // laws::stable_time_step(rho, sum c V_j / xi) = sqrt(2 rho / ...); with m = rho V it is
    // sqrt(2 m / sum k / xi), so pass the mass and the bond sum directly. A point without intact
    // bonds sets no limit (its running sum is round-off, not zero).
    for (int i = 0; i < nlocal; i++)
      if (intact_bonds[i] > 0 && stiffness_sum[i] > 0.0)
        cached_local_dt = std::min(cached_local_dt, laws::stable_time_step(atom->rmass[i], stiffness_sum[i]));
    cached_breaks = breaks_here;
  }
  double dt = HUGE_VAL;
  MPI_Allreduce(&cached_local_dt, &dt, 1, MPI_DOUBLE, MPI_MIN, world);
  return dt;
}

// The list with its per-point bookkeeping (the families are FixBonds').
double BondedPair::bond_list_bytes() const
{
  const auto bytes = [](const auto &v) { return static_cast<double>(v.capacity() * sizeof(v[0])); };
  return bytes(bond_list) + bytes(first_bond) + bytes(listed_tags) + bytes(listed_images) + bytes(ghost_listed);
}

int BondedPair::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  for (int k = 0; k < n; k++) buf[k] = (*forward_values)[list[k]];
  return n;
}

void BondedPair::unpack_forward_comm(int n, int first, double *buf)
{
  for (int k = 0; k < n; k++) (*forward_values)[first + k] = buf[k];
}

void *BondedPair::extract(const char *name, int &dim)
{
  dim = 0;
  if (strcmp(name, "horizon") == 0) return &horizon;
  return nullptr;
}

}    // namespace PDEM
