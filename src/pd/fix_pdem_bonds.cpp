#include "pd/fix_pdem_bonds.h"
#include "common/profile.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "memory.h"
#include "modify.h"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

namespace PDEM {

FixBonds::FixBonds(LAMMPS *lmp, int narg, char **arg) : FixPerAtomRecords(lmp, narg, arg)
{
  maxexchange = values_per_atom(0);

  grow_arrays(atom->nmax);
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
}

FixBonds *FixBonds::find(Modify *modify) { return dynamic_cast<FixBonds *>(modify->get_fix_by_id(fix_id)); }

void FixBonds::set_arrays(int i)
{
  npartner[i] = 0;
  owner[i] = 0;
  family_volume[i] = broken_volume[i] = 0.0;
  raise_used[i] = HUGE_VAL;
}

FixBonds::~FixBonds()
{
  memory->destroy(npartner);
  memory->destroy(owner);
  memory->destroy(partner);
  memory->destroy(ref_length);
  memory->destroy(broken);
  memory->destroy(plastic_set);
  memory->destroy(family_volume);
  memory->destroy(broken_volume);
  memory->destroy(raise_used);
}

void FixBonds::grow_bond_arrays(int nrows)
{
  if (max_partners == 0) return;
  memory->grow(partner, nrows, max_partners, "pdem/bonds:partner");
  memory->grow(ref_length, nrows, max_partners, "pdem/bonds:ref_length");
  memory->grow(broken, nrows, max_partners, "pdem/bonds:broken");
  if (has_plastic_set) memory->grow(plastic_set, nrows, max_partners, "pdem/bonds:plastic_set");
}

void FixBonds::grow_arrays(int nmax)
{
  memory->grow(npartner, nmax, "pdem/bonds:npartner");
  memory->grow(owner, nmax, "pdem/bonds:owner");
  memory->grow(family_volume, nmax, "pdem/bonds:family_volume");
  memory->grow(broken_volume, nmax, "pdem/bonds:broken_volume");
  memory->grow(raise_used, nmax, "pdem/bonds:raise_used");
  nmax_local = nmax;
  grow_bond_arrays(nmax);
}

void FixBonds::set_width(int width, bool with_plastic_set)
{
  if (width <= max_partners && with_plastic_set == has_plastic_set) return;
  // Row-major 2D arrays: copy through temporaries so existing families survive a widening.
  const int nrows = nmax_local, old_width = max_partners;
  const bool had_plastic = has_plastic_set;
  tagint **old_partner = partner;
  double **old_ref = ref_length, **old_plastic = plastic_set;
  unsigned char **old_broken = broken;
  partner = nullptr, ref_length = nullptr, plastic_set = nullptr, broken = nullptr;

  max_partners = std::max(width, old_width);
  has_plastic_set = with_plastic_set || had_plastic;
  grow_bond_arrays(nrows);
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    for (int p = 0; p < npartner[i]; p++) {
      partner[i][p] = old_partner[i][p];
      ref_length[i][p] = old_ref[i][p];
      broken[i][p] = old_broken[i][p];
      if (has_plastic_set) plastic_set[i][p] = had_plastic ? old_plastic[i][p] : 0.0;
    }
  }
  if (old_width == 0 && nlocal > 0 && has_plastic_set)
    for (int i = 0; i < nlocal; i++) std::fill_n(plastic_set[i], max_partners, 0.0);
  memory->destroy(old_partner);
  memory->destroy(old_ref);
  memory->destroy(old_broken);
  memory->destroy(old_plastic);
  maxexchange = values_per_atom(max_partners);
}

void FixBonds::copy_arrays(int i, int j, int)
{
  npartner[j] = npartner[i];
  owner[j] = owner[i];
  family_volume[j] = family_volume[i];
  broken_volume[j] = broken_volume[i];
  raise_used[j] = raise_used[i];
  const int n = npartner[i];
  if (n == 0) return;
  std::memcpy(partner[j], partner[i], n * sizeof(tagint));
  std::memcpy(ref_length[j], ref_length[i], n * sizeof(double));
  std::memcpy(broken[j], broken[i], n * sizeof(unsigned char));
  if (has_plastic_set) std::memcpy(plastic_set[j], plastic_set[i], n * sizeof(double));
}

// One atom's family as doubles: n, owner ID, family volume, broken volume, raise used, then per bond
// (partner ID, reference length, broken flag[, plastic set]).
int FixBonds::pack_exchange(int i, double *buf)
{
  save_listed_state();    // the first atom to leave: the list's indices are still those of the atoms
  int m = 0;
  const int n = npartner[i];
  buf[m++] = n;
  buf[m++] = ubuf(owner[i]).d;
  buf[m++] = family_volume[i];
  buf[m++] = broken_volume[i];
  buf[m++] = raise_used[i];
  for (int p = 0; p < n; p++) {
    buf[m++] = ubuf(partner[i][p]).d;
    buf[m++] = ref_length[i][p];
    buf[m++] = broken[i][p];
    if (has_plastic_set) buf[m++] = plastic_set[i][p];
  }
  return m;
}

int FixBonds::unpack_exchange(int i, double *buf)
{
  int m = 0;
  const int n = static_cast<int>(buf[m++]);
  if (n > max_partners) error->one(FLERR, "PDEM/BONDS: received a family of {} bonds, wider than {}", n, max_partners);
  npartner[i] = n;
  owner[i] = (tagint) ubuf(buf[m++]).i;
  family_volume[i] = buf[m++];
  broken_volume[i] = buf[m++];
  raise_used[i] = buf[m++];
  for (int p = 0; p < n; p++) {
    partner[i][p] = (tagint) ubuf(buf[m++]).i;
    ref_length[i][p] = buf[m++];
    broken[i][p] = static_cast<unsigned char>(buf[m++]);
    if (has_plastic_set) plastic_set[i][p] = buf[m++];
  }
  return m;
}

void FixBonds::post_run()
{
  save_listed_state(true);
  profile::report(lmp, world);
}

int FixBonds::setmask()
{
  return LAMMPS_NS::FixConst::PRE_EXCHANGE | LAMMPS_NS::FixConst::MIN_PRE_EXCHANGE |
      LAMMPS_NS::FixConst::POST_RUN;
}

void FixBonds::write_restart(FILE *fp)
{
  save_listed_state();    // called on every rank, before the per-atom records are packed
  const double state[3] = {built ? 1.0 : 0.0, (double) max_partners, has_plastic_set ? 1.0 : 0.0};
  write_global(fp, state, 3);
}

void FixBonds::restart(char *buf)
{
  auto *list = reinterpret_cast<double *>(buf);
  set_width(static_cast<int>(list[1]), list[2] != 0.0);
  built = list[0] != 0.0;
  restored = true;
}

int FixBonds::size_restart(int i) { return 1 + values_per_atom(npartner[i]); }
int FixBonds::maxsize_restart() { return 1 + values_per_atom(max_partners); }

int FixBonds::find_partner(int i, tagint partner_tag) const
{
  const tagint *begin = partner[i], *end = partner[i] + npartner[i];
  const tagint *it = std::lower_bound(begin, end, partner_tag);
  return (it != end && *it == partner_tag) ? static_cast<int>(it - begin) : -1;
}

double FixBonds::memory_usage() { return bytes_for_points(nmax_local); }

double FixBonds::bytes_for_points(int npoints) const
{
  const double per_bond = sizeof(tagint) + sizeof(double) + sizeof(unsigned char) +
      (has_plastic_set ? sizeof(double) : 0.0);
  return (double) npoints * (sizeof(int) + sizeof(tagint) + 3.0 * sizeof(double) + max_partners * per_bond);
}

}    // namespace PDEM
