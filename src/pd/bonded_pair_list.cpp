// Bonded PD pair styles: the force loop's flat list of intact bonds, compiled from the families when
// atoms migrate or are sorted; ghost partners, partners that vanished, and breaking a bond.
#include "pd/bonded_pair.h"

#include "common/profile.h"
#include "laws/pmb.h"
#include "pd/fix_pdem_bonds.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <type_traits>
#include <unordered_map>

using namespace LAMMPS_NS;

namespace PDEM {

namespace {
constexpr double unbounded = std::numeric_limits<double>::infinity();
}    // namespace


// Flat list of the intact bonds, grouped by local atom i. A bond between two local points is
// listed once (from its lower local index) and acts on both; a bond to a ghost is listed by each
// rank that owns one end, and acts on the local end only, so no reverse communication is needed.
void BondedPair::compile_bond_list()
{
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  const tagint *tag = atom->tag;
  const double *vfrac = atom->vfrac;
  point_spacing.clear();
  if (partial_volume) {
    point_spacing.resize(nall);
    for (int i = 0; i < nall; i++) point_spacing[i] = std::cbrt(vfrac[i]);
  }

  if (surface_correction && surface_factor.size() < static_cast<size_t>(nall))
    error->one(FLERR, "Pair {}: surface correction factors are missing for ghost atoms", style_name());

  before_compile();
  bond_list.clear();
  unresolved_partners.clear();
  ghost_listed.clear();
  first_bond.assign(nlocal + 1, 0);
  // Bonds broken before this compile between two local points, with their constants: the row
  // compile takes them as slots that stay empty, so that damage does not cut the lattice rows
  // into pieces too short to keep (the bonds left intact around them would fall to the list).
  std::vector<std::pair<int, ListedBond>> broken_local;
  const bool keep_broken = wants_broken_local();
  for (int i = 0; i < nlocal; i++) {
    first_bond[i] = static_cast<int>(bond_list.size());
    const int n = bonds->npartner[i];
    if (n > 0 && bonds->owner[i] != tag[i])
      error->one(FLERR, "Pair {}: atom IDs changed after the bond families were built (atom {} was atom "
                        "{}); families name their partners by ID: delete PD points with 'delete_atoms ... "
                        "compress no' and do not use 'reset_atoms id'", style_name(), tag[i], bonds->owner[i]);
    for (int p = 0; p < n; p++) {
      const bool was_broken = bonds->broken[i][p];
      if (was_broken && !keep_broken) continue;
      const int mapped = local_index_of(bonds->partner[i][p]);
      if (mapped < 0) {    // deleted, or beyond the ghost cutoff: resolve_missing_partners() decides
        if (!was_broken) unresolved_partners.emplace_back(i, p);
        continue;
      }
      // The only copy of the partner here needs no search for the closest (closest_image would return it).
      const int j = atom->sametag[mapped] < 0 ? mapped : domain->closest_image(i, mapped);
      if (j < nlocal && j < i) continue;    // listed from j's side
      if (was_broken) {
        if (j < nlocal) {
          ListedBond bond;
          bond.j = j;
          bond.slot_i = static_cast<std::uint16_t>(p);
          bond.slot_j = 0;    // a local partner (not looked up: the bond is not listed)
          set_bond_constants(i, p, j, bond);
          broken_local.emplace_back(i, bond);
        }
        continue;
      }
      ListedBond bond;
      bond.j = j;
      bond.slot_i = static_cast<std::uint16_t>(p);
      bond.slot_j = ghost_slot;    // for a local partner: set below
      if (j >= nlocal) ghost_listed.emplace_back(i, static_cast<int>(bond_list.size()));
      set_bond_constants(i, p, j, bond);
      bond_list.push_back(bond);
      bond_listed(static_cast<int>(bond_list.size()) - 1, i, p, j);
    }
  }
  first_bond[nlocal] = static_cast<int>(bond_list.size());
  // Each local bond's slot in its partner's family. Families are sorted by partner ID and the
  // points that list a bond to j, taken in ID order, come in that order: a cursor per point walks
  // its family once, instead of a binary search per bond.
  std::vector<int> by_tag(nlocal), cursor(nlocal, 0);
  std::iota(by_tag.begin(), by_tag.end(), 0);
  std::sort(by_tag.begin(), by_tag.end(), [tag](int a, int b) { return tag[a] < tag[b]; });
  for (const int i : by_tag)
    for (int b = first_bond[i]; b < first_bond[i + 1]; b++) {
      ListedBond &bond = bond_list[b];
      const int j = bond.j;
      if (j >= nlocal) continue;
      const tagint *family = bonds->partner[j];
      const int n = bonds->npartner[j];
      int c = cursor[j];
      while (c < n && family[c] < tag[i]) c++;
      if (c == n || family[c] != tag[i])
        error->one(FLERR, "Pair {}: bond {}-{} is missing from the family of atom {}", style_name(), tag[i], tag[j],
                   tag[j]);
      bond.slot_j = static_cast<std::uint16_t>(c);
      cursor[j] = c + 1;
    }
  list_generation++;
  listed_tags.assign(tag, tag + nlocal);
  listed_images.assign(atom->image, atom->image + nlocal);
  list_stale = false;
  after_compile(broken_local);
}

// After a reneighbouring that moved no local atom (same IDs in the same slots, no periodic
// wrap), only ghost indices changed: re-resolve those. Returns false if a full compile is needed.
bool BondedPair::refresh_ghost_partners()
{
  const int nlocal = atom->nlocal;
  if (static_cast<int>(listed_tags.size()) != nlocal) return false;
  if (!std::equal(listed_tags.begin(), listed_tags.end(), atom->tag)) return false;
  if (!std::equal(listed_images.begin(), listed_images.end(), atom->image)) return false;
  for (const auto &[i, b] : ghost_listed) {
    ListedBond &bond = bond_list[b];
    const int mapped = local_index_of(bonds->partner[i][bond.slot_i]);
    if (mapped < 0) return false;
    const int j = domain->closest_image(i, mapped);
    if (j < nlocal) return false;
    bond.j = j;
  }
  return true;
}

// atom->map() without reading past the map array: a deleted atom's ID may exceed its length.
int BondedPair::local_index_of(tagint tag) const
{
  if (atom->map_style == Atom::MAP_ARRAY && tag > atom->map_tag_max) return -1;
  return atom->map(tag);
}

// A partner that no rank's list could find after a reneighbouring is either deleted (fix
// evaporate, delete_atoms) or beyond the ghost cutoff. A deleted partner's bonds count as broken
// from now on (the point is gone, so is its share of the family); a partner that still exists is
// an error. Collective: called on every rank whenever the list may have changed. Costs
// one integer reduction unless a partner is missing.
void BondedPair::resolve_missing_partners()
{
  const int nlocal_missing = static_cast<int>(unresolved_partners.size());
  int nmissing = 0;
  MPI_Allreduce(&nlocal_missing, &nmissing, 1, MPI_INT, MPI_SUM, world);
  if (nmissing == 0) return;

  std::vector<tagint> wanted;
  for (const auto &[i, p] : unresolved_partners) wanted.push_back(bonds->partner[i][p]);
  std::sort(wanted.begin(), wanted.end());
  wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
  int nwanted = static_cast<int>(wanted.size());
  std::vector<int> counts(comm->nprocs), offsets(comm->nprocs, 0);
  MPI_Allgather(&nwanted, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
  for (int r = 1; r < comm->nprocs; r++) offsets[r] = offsets[r - 1] + counts[r - 1];
  std::vector<tagint> all(offsets.back() + counts.back());
  MPI_Allgatherv(wanted.data(), nwanted, MPI_LMP_TAGINT, all.data(), counts.data(), offsets.data(),
                 MPI_LMP_TAGINT, world);
  // Owned by some rank = it exists.
  tagint here = 0, exists = 0;
  for (const tagint t : all) {
    const int m = local_index_of(t);
    if (m >= 0 && m < atom->nlocal) here = std::max(here, t);
  }
  MPI_Allreduce(&here, &exists, 1, MPI_LMP_TAGINT, MPI_MAX, world);
  if (exists > 0)
    error->all(FLERR, "Pair {}: atom {} is an intact bond partner of a point on another rank but not "
                      "within its ghost cutoff {}; an intact bond has grown beyond it (bonds are followed to a stretch of "
                      "1 however large s0 is: the body is flying apart)",
               style_name(), exists, comm->cutghostuser);

  // The partner's volume and spacing went with it: take the point's own (exact on one lattice).
  const double *vfrac = atom->vfrac;
  for (const auto &[i, p] : unresolved_partners) {
    if (bonds->broken[i][p]) continue;
    bonds->broken[i][p] = 1;
    const double r0 = bonds->ref_length[i][p];
    const double beta = partial_volume ? laws::partial_volume_factor(r0, horizon, std::cbrt(vfrac[i])) : 1.0;
    bonds->broken_volume[i] += beta * vfrac[i];
  }
  // A point left without intact bonds is fully damaged, whatever the volume estimate gave.
  for (const auto &[i, p] : unresolved_partners) {
    const int n = bonds->npartner[i];
    if (std::all_of(bonds->broken[i], bonds->broken[i] + n, [](unsigned char b) { return b != 0; }))
      bonds->broken_volume[i] = bonds->family_volume[i];
    else bonds->broken_volume[i] = std::min(bonds->broken_volume[i], bonds->family_volume[i]);
  }
  unresolved_partners.clear();
}

void BondedPair::break_bond(int i, ListedBond &bond)
{
  const int j = bond.j;
  const double *vfrac = atom->vfrac;
  const double beta_vv = partial_volume_of(i, j, 1.0 / bond.inv_ref_length) * vfrac[i] * vfrac[j];
  bonds->broken[i][bond.slot_i] = 1;
  bonds->broken_volume[i] += beta_vv / atom->vfrac[i];
  if (bonds->record_breaks) bonds->breaks_since_look.emplace_back(i, j);
  if (bond.slot_j != ghost_slot) {
    bonds->broken[j][bond.slot_j] = 1;
    bonds->broken_volume[j] += beta_vv / atom->vfrac[j];
  }
  // Keep stable_time_step()'s bond sums current (when it has them for this list).
  if (cached_generation == list_generation) {
    const double k_over_xi = bond.stiffness_length * bond.inv_ref_length * bond.inv_ref_length;
    stiffness_sum[i] -= k_over_xi, intact_bonds[i]--;
    if (bond.slot_j != ghost_slot) stiffness_sum[j] -= k_over_xi, intact_bonds[j]--;
  }
  bond_broke(i, j, bond.slot_j != ghost_slot);
  bond.stiffness_length = 0.0;
  bond.crit_stretch = unbounded;
  breaks_here++;
}

}    // namespace PDEM
