// Bonded PD pair styles: the bond families, built once from the reference configuration, with their
// partial volumes and surface-correction factors.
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

double BondedPair::lattice_spacing_max() const
{
  double local = 0.0;
  const int *type = atom->type;
  for (int i = 0; i < atom->nlocal; i++)
    if (setflag[type[i]][type[i]] && atom->vfrac[i] > 0.0) local = std::max(local, std::cbrt(atom->vfrac[i]));
  double global = 0.0;
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_MAX, world);
  return global;
}

// Families from the reference (current) configuration, once: every PD point j within the
// horizon (plus half a cell with partial volumes) of a local PD point i, via a cell list over
// local and ghost atoms. Partners are sorted by atom ID so a bond's mirror is found by bisection.
void BondedPair::build_families()
{
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  double **x = atom->x;
  const int *type = atom->type;
  const tagint *tag = atom->tag;
  const double *vfrac = atom->vfrac;
  const double dx_max = lattice_spacing_max();
  const double reach = horizon + (partial_volume ? 0.5 * dx_max : 0.0);

  std::vector<int> pd;
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (int i = 0; i < nall; i++) {
    if (!setflag[type[i]][type[i]]) continue;
    pd.push_back(i);
    for (int d = 0; d < 3; d++) lo[d] = std::min(lo[d], x[i][d]), hi[d] = std::max(hi[d], x[i][d]);
  }
  // Cells no smaller than the reach; coarser if a sparse box would need too many cells.
  double cell = reach;
  int ncell[3];
  for (;;) {
    double total = 1.0;
    for (int d = 0; d < 3; d++) {
      ncell[d] = pd.empty() ? 1 : static_cast<int>((hi[d] - lo[d]) / cell) + 1;
      total *= ncell[d];
    }
    if (total <= 8.0 * pd.size() + 64.0) break;
    cell *= 2.0;
  }
  auto cell_of = [&](const double *p, int d) {
    return std::min(ncell[d] - 1, std::max(0, static_cast<int>((p[d] - lo[d]) / cell)));
  };
  const int ncells = ncell[0] * ncell[1] * ncell[2];
  std::vector<int> head(ncells, -1), next(nall, -1);
  // Each point's spacing V^(1/3), once: the pair loop below meets every point ~1000 times.
  std::vector<double> spacing_of(nall, 0.0);
  for (int i : pd) spacing_of[i] = std::cbrt(vfrac[i]);
  const double reach_sq = reach * reach;
  for (int i : pd) {
    const int c = (cell_of(x[i], 2) * ncell[1] + cell_of(x[i], 1)) * ncell[0] + cell_of(x[i], 0);
    next[i] = head[c];
    head[c] = i;
  }

  std::vector<std::vector<std::pair<tagint, double>>> family(nlocal);
  std::vector<double> family_volume_here(nlocal, 0.0);
  int widest = 0;
  for (int i = 0; i < nlocal; i++) {
    if (!setflag[type[i]][type[i]]) continue;
    const int c[3] = {cell_of(x[i], 0), cell_of(x[i], 1), cell_of(x[i], 2)};
    const double dx_i = spacing_of[i];
    auto &fam = family[i];
    for (int cz = std::max(0, c[2] - 1); cz <= std::min(ncell[2] - 1, c[2] + 1); cz++)
      for (int cy = std::max(0, c[1] - 1); cy <= std::min(ncell[1] - 1, c[1] + 1); cy++)
        for (int cx = std::max(0, c[0] - 1); cx <= std::min(ncell[0] - 1, c[0] + 1); cx++)
          for (int j = head[(cz * ncell[1] + cy) * ncell[0] + cx]; j >= 0; j = next[j]) {
            if (j == i) continue;
            const double d[3] = {x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]};
            const double r_sq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if (r_sq > reach_sq) continue;    // beyond any family (beta is 0 there)
            const double r = std::sqrt(r_sq);
            if (r == 0.0)
              error->one(FLERR, "Pair {}: PD points {} and {} coincide", style_name(), tag[i], tag[j]);
            const double spacing = 0.5 * (dx_i + spacing_of[j]);
            const double beta = partial_volume ? laws::partial_volume_factor(r, horizon, spacing)
                                               : (r <= horizon ? 1.0 : 0.0);
            if (beta <= 0.0) continue;
            if (tag[j] == tag[i])
              error->one(FLERR, "Pair {}: atom {} is in its own horizon through a periodic image; "
                                "the periodic box must be longer than twice the horizon", style_name(), tag[i]);
            fam.emplace_back(tag[j], r);
            family_volume_here[i] += beta * vfrac[j];
          }
    std::sort(fam.begin(), fam.end());
    for (size_t p = 1; p < fam.size(); p++)
      if (fam[p].first == fam[p - 1].first)
        error->one(FLERR, "Pair {}: atom {} meets atom {} twice through periodic images; the periodic "
                          "box must be longer than twice the horizon", style_name(), tag[i], fam[p].first);
    widest = std::max(widest, static_cast<int>(fam.size()));
  }
  int width = 0;
  MPI_Allreduce(&widest, &width, 1, MPI_INT, MPI_MAX, world);
  // A horizon below the spacing leaves points without bonds: the body would fall apart as a gas.
  bigint lonely_here = 0, pd_here = 0, lonely = 0, pd_points = 0;
  for (int i = 0; i < nlocal; i++)
    if (setflag[type[i]][type[i]]) pd_here++, lonely_here += family[i].empty() ? 1 : 0;
  MPI_Allreduce(&lonely_here, &lonely, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  MPI_Allreduce(&pd_here, &pd_points, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (lonely > 0 && comm->me == 0)
    error->warning(FLERR, "pair {}: {} of {} PD points have no bond within the horizon {:.6g} (largest "
                          "spacing V^(1/3) = {:.6g}): they move as free particles. Is the horizon below the "
                          "spacing, or are they isolated?", style_name(), lonely, pd_points, horizon, dx_max);
  if (width >= ghost_slot)
    error->all(FLERR, "Pair {}: a family of {} bonds is too large (horizon / spacing too big)", style_name(), width);
  bonds->set_width(std::max(width, 1));

  for (int i = 0; i < nlocal; i++) {
    const auto &fam = family[i];
    bonds->npartner[i] = static_cast<int>(fam.size());
    bonds->owner[i] = atom->tag[i];
    bonds->broken_volume[i] = 0.0;
    bonds->family_volume[i] = 0.0;
    for (size_t p = 0; p < fam.size(); p++) {
      bonds->partner[i][p] = fam[p].first;
      bonds->ref_length[i][p] = fam[p].second;
      bonds->broken[i][p] = 0;
      bonds->reset_bond_state(i, p);
    }
  }
  for (int i = 0; i < nlocal; i++) bonds->family_volume[i] = family_volume_here[i];
  bonds->built = true;
  if (surface_correction) exchange_surface_factors();
  families_ready();
  compile_bond_list();

  bigint nb_local = 0, nb = 0;
  for (int i = 0; i < nlocal; i++) nb_local += bonds->npartner[i];
  MPI_Allreduce(&nb_local, &nb, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  // Memory the bonds take: family storage of the local points (both ends) plus the force loop's list.
  double bytes_local = bonds->bytes_for_points(nlocal) + bond_list_bytes(), bytes = 0.0;
  MPI_Allreduce(&bytes_local, &bytes, 1, MPI_DOUBLE, MPI_SUM, world);
  if (comm->me == 0)
    utils::logmesg(lmp, "pair {}: built {} bonds ({} per point at most), horizon {:.6g}; bond memory "
                        "{:.1f} MiB = {:.1f} bytes per bond{}\n",
                   style_name(), nb / 2, width, horizon, bytes / 1048576.0, nb > 0 ? bytes / (0.5 * nb) : 0.0,
                   build_note());
}

double BondedPair::partial_volume_of(int i, int j, double ref_length) const
{
  if (!partial_volume) return 1.0;
  const double *vfrac = atom->vfrac;
  return laws::partial_volume_factor(ref_length, horizon, 0.5 * (std::cbrt(vfrac[i]) + std::cbrt(vfrac[j])));
}

double BondedPair::listed_partial_volume(int i, int j, double ref_length) const
{
  if (!partial_volume) return 1.0;
  return laws::partial_volume_factor(ref_length, horizon, 0.5 * (point_spacing[i] + point_spacing[j]));
}

// Surface-correction factor of each local point from its initial family volume; ghosts receive
// their owners' by forward communication. Collective: called on every rank at the same steps.
void BondedPair::exchange_surface_factors()
{
  surface_factor.assign(atom->nmax, 1.0);
  const int *type = atom->type;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!setflag[type[i]][type[i]]) continue;
    const double bulk = laws::lattice_family_volume(horizon, std::cbrt(atom->vfrac[i]), partial_volume);
    surface_factor[i] = laws::surface_correction_factor(bulk, bonds->family_volume[i]);
  }
  comm_forward = 1;
  forward_values = &surface_factor;
  comm->forward_comm(this);
}

}    // namespace PDEM
