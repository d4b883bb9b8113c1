#include "contact/fix_pdem_contacts.h"
#include "common/profile.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "memory.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

using namespace LAMMPS_NS;

namespace PDEM {

FixContacts::FixContacts(LAMMPS *lmp, int narg, char **arg) : FixPerAtomRecords(lmp, narg, arg)
{
  maxexchange = 1;
  grow_arrays(atom->nmax);
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
}

FixContacts::~FixContacts()
{
  memory->destroy(ncontact);
  memory->destroy(partner);
  memory->destroy(values);
  memory->destroy(last_force);
}

void FixContacts::reallocate(int new_width, int new_nvalues)
{
  tagint **old_partner = partner;
  double **old_values = values;
  partner = nullptr, values = nullptr;
  if (new_width > 0) {
    memory->create(partner, nmax_local, new_width, "pdem/contacts:partner");
    if (new_nvalues > 0) memory->create(values, nmax_local, new_width * new_nvalues, "pdem/contacts:values");
  }
  const int keep_values = std::min(nvalues, new_nvalues);
  for (int i = 0; i < atom->nlocal; i++) {
    ncontact[i] = std::min(ncontact[i], new_width);
    for (int k = 0; k < ncontact[i]; k++) {
      partner[i][k] = old_partner[i][k];
      for (int v = 0; v < new_nvalues; v++)
        values[i][k * new_nvalues + v] = v < keep_values ? old_values[i][k * nvalues + v] : 0.0;
    }
  }
  memory->destroy(old_partner);
  memory->destroy(old_values);
  width = new_width;
  nvalues = new_nvalues;
  maxexchange = 1 + width * (1 + nvalues) + last_force_values();
}

void FixContacts::keep_last_force(bool keep)
{
  if (keep == keeps_last_force()) return;
  if (keep) {
    memory->create(last_force, nmax_local, 7, "pdem/contacts:last_force");
    for (int i = 0; i < nmax_local; i++) last_force[i][0] = -1.0;
  } else {
    memory->destroy(last_force);
    last_force = nullptr;
  }
  maxexchange = 1 + width * (1 + nvalues) + last_force_values();
}

void FixContacts::set_values_per_contact(int n)
{
  if (n != nvalues) reallocate(std::max(width, 4), n);
}

void FixContacts::ensure_width(int n)
{
  if (n > width) reallocate(std::max(n, 2 * width), nvalues);
}

int FixContacts::setmask() { return LAMMPS_NS::FixConst::POST_RUN; }

void FixContacts::post_run() { profile::report(lmp, world); }

void FixContacts::grow_arrays(int nmax)
{
  memory->grow(ncontact, nmax, "pdem/contacts:ncontact");
  if (last_force) {
    memory->grow(last_force, nmax, 7, "pdem/contacts:last_force");
    for (int i = nmax_local; i < nmax; i++) last_force[i][0] = -1.0;
  }
  nmax_local = nmax;
  if (width > 0) {
    memory->grow(partner, nmax, width, "pdem/contacts:partner");
    if (nvalues > 0) memory->grow(values, nmax, width * nvalues, "pdem/contacts:values");
  }
}

void FixContacts::copy_arrays(int i, int j, int)
{
  if (last_force) std::memcpy(last_force[j], last_force[i], 7 * sizeof(double));
  ncontact[j] = ncontact[i];
  if (ncontact[i] == 0) return;
  std::memcpy(partner[j], partner[i], ncontact[i] * sizeof(tagint));
  // A scene without friction or rolling keeps no values (only the last force, for damping).
  if (nvalues > 0) std::memcpy(values[j], values[i], ncontact[i] * nvalues * sizeof(double));
}

void FixContacts::set_arrays(int i)
{
  ncontact[i] = 0;
  if (last_force) last_force[i][0] = -1.0;
}

int FixContacts::pack_exchange(int i, double *buf)
{
  int m = 0;
  buf[m++] = ncontact[i];
  for (int k = 0; k < ncontact[i]; k++) {
    buf[m++] = ubuf(partner[i][k]).d;
    for (int v = 0; v < nvalues; v++) buf[m++] = values[i][k * nvalues + v];
  }
  if (last_force)
    for (int k = 0; k < 7; k++) buf[m++] = last_force[i][k];
  return m;
}

int FixContacts::unpack_exchange(int i, double *buf)
{
  int m = 0;
  const int n = static_cast<int>(buf[m++]);
  ensure_width(n);
  ncontact[i] = n;
  for (int k = 0; k < n; k++) {
    partner[i][k] = (tagint) ubuf(buf[m++]).i;
    for (int v = 0; v < nvalues; v++) values[i][k * nvalues + v] = buf[m++];
  }
  if (last_force)
    for (int k = 0; k < 7; k++) last_force[i][k] = buf[m++];
  return m;
}

namespace {
// Global record, version 2: the tag, the width (contacts per atom), the values per contact, and
// whether each atom's record ends with the pair's last force (7 values).
constexpr double restart_layout = restart_layout_tag(5, 2);
}    // namespace

void FixContacts::write_restart(FILE *fp)
{
  const double state[4] = {restart_layout, (double) width, (double) nvalues, keeps_last_force() ? 1.0 : 0.0};
  write_global(fp, state, 4);
}

void FixContacts::restart(char *buf)
{
  auto *list = reinterpret_cast<double *>(buf);
  if (list[0] != restart_layout)
    error->all(FLERR, "fix {}: the restart file holds the contact history in another layout ({:#x}, this plugin "
                      "reads {:#x}): it was written by another version of PDEM; start the run from its deck",
               style, static_cast<std::uint32_t>(list[0]), static_cast<std::uint32_t>(restart_layout));
  reallocate(std::max(width, static_cast<int>(list[1])), static_cast<int>(list[2]));
  keep_last_force(list[3] != 0.0);
  read_from_restart = true;
}

int FixContacts::size_restart(int i) { return 2 + ncontact[i] * (1 + nvalues) + last_force_values(); }
int FixContacts::maxsize_restart() { return 2 + width * (1 + nvalues) + last_force_values(); }

double FixContacts::memory_usage()
{
  return (double) nmax_local *
      (sizeof(int) + width * (sizeof(tagint) + nvalues * sizeof(double)) + last_force_values() * sizeof(double));
}

}    // namespace PDEM
