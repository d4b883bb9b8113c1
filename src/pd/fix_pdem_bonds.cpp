#include "pd/fix_pdem_bonds.h"
#include "common/profile.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "memory.h"
#include "modify.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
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
  for (auto &c : point_columns) c.values[i] = c.initial;
}

FixBonds::~FixBonds()
{
  memory->destroy(npartner);
  memory->destroy(owner);
  memory->destroy(partner);
  memory->destroy(ref_length);
  memory->destroy(broken);
  memory->destroy(family_volume);
  memory->destroy(broken_volume);
  for (auto &c : point_columns) memory->destroy(c.values);
  for (auto &c : bond_columns) memory->destroy(c.values);
}

void FixBonds::grow_bond_arrays(int nrows)
{
  if (max_partners == 0) return;
  memory->grow(partner, nrows, max_partners, "pdem/bonds:partner");
  memory->grow(ref_length, nrows, max_partners, "pdem/bonds:ref_length");
  memory->grow(broken, nrows, max_partners, "pdem/bonds:broken");
  for (auto &c : bond_columns) memory->grow(c.values, nrows, max_partners, ("pdem/bonds:" + c.name).c_str());
}

void FixBonds::grow_arrays(int nmax)
{
  memory->grow(npartner, nmax, "pdem/bonds:npartner");
  memory->grow(owner, nmax, "pdem/bonds:owner");
  memory->grow(family_volume, nmax, "pdem/bonds:family_volume");
  memory->grow(broken_volume, nmax, "pdem/bonds:broken_volume");
  for (auto &c : point_columns) memory->grow(c.values, nmax, ("pdem/bonds:" + c.name).c_str());
  nmax_local = nmax;
  grow_bond_arrays(nmax);
}

void FixBonds::set_width(int width)
{
  if (width <= max_partners) return;
  // Row-major 2D arrays: copy through temporaries so existing families survive a widening.
  const int nrows = nmax_local, old_width = max_partners;
  tagint **old_partner = partner;
  double **old_ref = ref_length;
  unsigned char **old_broken = broken;
  std::vector<double **> old_columns;
  for (auto &c : bond_columns) old_columns.push_back(c.values), c.values = nullptr;
  partner = nullptr, ref_length = nullptr, broken = nullptr;

  max_partners = width;
  grow_bond_arrays(nrows);
  for (int i = 0; i < (old_width > 0 ? atom->nlocal : 0); i++) {    // no arrays before the first width
    std::copy_n(old_partner[i], npartner[i], partner[i]);
    std::copy_n(old_ref[i], npartner[i], ref_length[i]);
    std::copy_n(old_broken[i], npartner[i], broken[i]);
    for (size_t c = 0; c < bond_columns.size(); c++) std::copy_n(old_columns[c][i], npartner[i], bond_columns[c].values[i]);
  }
  memory->destroy(old_partner);
  memory->destroy(old_ref);
  memory->destroy(old_broken);
  for (double **old : old_columns) memory->destroy(old);
  maxexchange = values_per_atom(max_partners);
}

int FixBonds::point_column(const std::string &name, double initial)
{
  for (size_t c = 0; c < point_columns.size(); c++)
    if (point_columns[c].name == name) return static_cast<int>(c);
  point_columns.push_back({name, initial, nullptr});
  auto &column = point_columns.back();
  memory->grow(column.values, nmax_local, ("pdem/bonds:" + name).c_str());
  std::fill_n(column.values, nmax_local, initial);
  maxexchange = values_per_atom(max_partners);
  return static_cast<int>(point_columns.size()) - 1;
}

int FixBonds::bond_column(const std::string &name, double initial)
{
  for (size_t c = 0; c < bond_columns.size(); c++)
    if (bond_columns[c].name == name) return static_cast<int>(c);
  bond_columns.push_back({name, initial, nullptr});
  auto &column = bond_columns.back();
  if (max_partners > 0) {
    memory->grow(column.values, nmax_local, max_partners, ("pdem/bonds:" + name).c_str());
    for (int i = 0; i < nmax_local; i++) std::fill_n(column.values[i], max_partners, initial);
  }
  maxexchange = values_per_atom(max_partners);
  return static_cast<int>(bond_columns.size()) - 1;
}

void FixBonds::reset_bond_state(int i, int p)
{
  for (auto &c : bond_columns) c.values[i][p] = c.initial;
}

void FixBonds::copy_arrays(int i, int j, int)
{
  npartner[j] = npartner[i];
  owner[j] = owner[i];
  family_volume[j] = family_volume[i];
  broken_volume[j] = broken_volume[i];
  for (auto &c : point_columns) c.values[j] = c.values[i];
  const int n = npartner[i];
  if (n == 0) return;
  std::memcpy(partner[j], partner[i], n * sizeof(tagint));
  std::memcpy(ref_length[j], ref_length[i], n * sizeof(double));
  std::memcpy(broken[j], broken[i], n * sizeof(unsigned char));
  for (auto &c : bond_columns) std::memcpy(c.values[j], c.values[i], n * sizeof(double));
}

// One atom's family as doubles: n, owner ID, family volume, broken volume, its point columns, then
// per bond (partner ID, reference length, broken flag, its bond columns).
int FixBonds::pack_exchange(int i, double *buf)
{
  save_listed_state();    // the first atom to leave: the list's indices are still those of the atoms
  int m = 0;
  const int n = npartner[i];
  buf[m++] = n;
  buf[m++] = ubuf(owner[i]).d;
  buf[m++] = family_volume[i];
  buf[m++] = broken_volume[i];
  for (const auto &c : point_columns) buf[m++] = c.values[i];
  for (int p = 0; p < n; p++) {
    buf[m++] = ubuf(partner[i][p]).d;
    buf[m++] = ref_length[i][p];
    buf[m++] = broken[i][p];
    for (const auto &c : bond_columns) buf[m++] = c.values[i][p];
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
  for (auto &c : point_columns) c.values[i] = buf[m++];
  for (int p = 0; p < n; p++) {
    partner[i][p] = (tagint) ubuf(buf[m++]).i;
    ref_length[i][p] = buf[m++];
    broken[i][p] = static_cast<unsigned char>(buf[m++]);
    for (auto &c : bond_columns) c.values[i][p] = buf[m++];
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

namespace {
// Global record, version 1: the tag, built, width, the number of point and of bond columns, then
// per column its initial value, the length of its name and the name's characters.
constexpr double restart_layout = restart_layout_tag(3, 1);
}    // namespace

void FixBonds::write_restart(FILE *fp)
{
  save_listed_state();    // called on every rank, before the per-atom records are packed
  std::vector<double> state = {restart_layout, built ? 1.0 : 0.0, static_cast<double>(max_partners),
                               static_cast<double>(point_columns.size()), static_cast<double>(bond_columns.size())};
  auto add = [&](const std::string &name, double initial) {
    state.push_back(initial);
    state.push_back(static_cast<double>(name.size()));
    for (const char ch : name) state.push_back(static_cast<double>(ch));
  };
  for (const auto &c : point_columns) add(c.name, c.initial);
  for (const auto &c : bond_columns) add(c.name, c.initial);
  write_global(fp, state.data(), static_cast<int>(state.size()));
}

void FixBonds::restart(char *buf)
{
  const auto *list = reinterpret_cast<const double *>(buf);
  if (list[0] != restart_layout)
    error->all(FLERR, "fix {}: the restart file holds the bond families in another layout ({:#x}, this plugin "
                      "reads {:#x}): it was written by another version of PDEM; start the run from its deck",
               style, static_cast<std::uint32_t>(list[0]), static_cast<std::uint32_t>(restart_layout));
  built = list[1] != 0.0;
  set_width(static_cast<int>(list[2]));
  const int npoint = static_cast<int>(list[3]), nbond = static_cast<int>(list[4]);
  int m = 5;
  auto next = [&](std::string &name) {
    const double initial = list[m++];
    const int length = static_cast<int>(list[m++]);
    name.clear();
    for (int k = 0; k < length; k++) name.push_back(static_cast<char>(list[m++]));
    return initial;
  };
  std::string name;
  for (int c = 0; c < npoint; c++) {
    const double initial = next(name);
    point_column(name, initial);
  }
  for (int c = 0; c < nbond; c++) {
    const double initial = next(name);
    bond_column(name, initial);
  }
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
      static_cast<double>(bond_columns.size() * sizeof(double));
  const double per_point = sizeof(int) + sizeof(tagint) + (2.0 + static_cast<double>(point_columns.size())) * sizeof(double);
  return (double) npoints * (per_point + max_partners * per_bond);
}

}    // namespace PDEM
