#include "contact/fix_pdem_contacts.h"
#include "common/profile.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "memory.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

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
  memory->destroy(first);
  memory->destroy(last_force);
}

// A new number of values per contact keeps the first values of each record (zeros for new ones).
void FixContacts::set_values_per_contact(int n)
{
  if (n == nvalues) return;
  std::vector<double> restrided;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    const double *r = records_of(i);
    const bigint at = static_cast<bigint>(restrided.size());
    for (int k = 0; k < ncontact[i]; k++, r += stride()) {
      restrided.push_back(r[0]);
      for (int v = 0; v < n; v++) restrided.push_back(v < nvalues ? r[1 + v] : 0.0);
    }
    first[i] = at;
  }
  pool.swap(restrided);
  nvalues = n;
  update_maxexchange(most_contacts_here());
}

void FixContacts::update_maxexchange(int most_contacts)
{
  maxexchange = std::max(maxexchange, 1 + most_contacts * stride() + last_force_values());
}

int FixContacts::most_contacts_here() const
{
  int most = 0;
  for (int i = 0; i < atom->nlocal; i++) most = std::max(most, ncontact[i]);
  return most;
}

// Comm sizes its exchange buffers by maxexchange when an exchange starts; an atom received from
// one neighbour and passed on to the next (the second dimension of a brick) may carry a record
// wider than any of this rank's: the bound is the widest record of any rank. Collective, on
// re-neighbouring steps only.
void FixContacts::pre_exchange()
{
  int most = most_contacts_here(), most_anywhere = 0;
  MPI_Allreduce(&most, &most_anywhere, 1, MPI_INT, MPI_MAX, world);
  update_maxexchange(most_anywhere);
}

void FixContacts::begin_rewrite()
{
  next_pool.clear();
  next_first.assign(atom->nlocal, -1);
  next_ncontact.resize(atom->nlocal);
}

void FixContacts::end_rewrite()
{
  const int nlocal = atom->nlocal;
  int most = 0;
  for (int i = 0; i < nlocal; i++) {
    if (next_first[i] < 0) {    // not rewritten: its old records move over
      const double *r = records_of(i);
      next_first[i] = static_cast<bigint>(next_pool.size());
      next_pool.insert(next_pool.end(), r, r + static_cast<size_t>(ncontact[i]) * stride());
    } else {
      ncontact[i] = next_ncontact[i];
    }
    first[i] = next_first[i];
    most = std::max(most, ncontact[i]);
  }
  pool.swap(next_pool);
  update_maxexchange(most);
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
  update_maxexchange(most_contacts_here());
}

int FixContacts::setmask() { return LAMMPS_NS::FixConst::POST_RUN | LAMMPS_NS::FixConst::PRE_EXCHANGE; }

void FixContacts::post_run() { profile::report(lmp, world); }

void FixContacts::grow_arrays(int nmax)
{
  memory->grow(ncontact, nmax, "pdem/contacts:ncontact");
  memory->grow(first, nmax, "pdem/contacts:first");
  for (int i = nmax_local; i < nmax; i++) ncontact[i] = 0, first[i] = 0;
  if (last_force) {
    memory->grow(last_force, nmax, 7, "pdem/contacts:last_force");
    for (int i = nmax_local; i < nmax; i++) last_force[i][0] = -1.0;
  }
  nmax_local = nmax;
}

// Atom j takes atom i's place (LAMMPS moves atoms this way when they migrate or are sorted): it
// takes over i's records in the pool.
void FixContacts::copy_arrays(int i, int j, int)
{
  if (last_force) std::memcpy(last_force[j], last_force[i], 7 * sizeof(double));
  ncontact[j] = ncontact[i];
  first[j] = first[i];
}

void FixContacts::set_arrays(int i)
{
  ncontact[i] = 0;
  first[i] = 0;
  if (last_force) last_force[i][0] = -1.0;
}

int FixContacts::pack_exchange(int i, double *buf)
{
  const int n = ncontact[i], values = n * stride();
  buf[0] = n;
  if (n > 0) std::memcpy(buf + 1, records_of(i), values * sizeof(double));
  int m = 1 + values;
  if (last_force)
    for (int k = 0; k < 7; k++) buf[m++] = last_force[i][k];
  return m;
}

int FixContacts::append(int i, const double *buf)
{
  const int n = static_cast<int>(buf[0]);
  ncontact[i] = n;
  first[i] = static_cast<bigint>(pool.size());
  pool.insert(pool.end(), buf + 1, buf + 1 + static_cast<size_t>(n) * stride());
  update_maxexchange(n);
  return 1 + n * stride();
}

int FixContacts::unpack_exchange(int i, double *buf)
{
  int m = append(i, buf);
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
  // The second value was the width of per-atom arrays the records once had; readers ignore it.
  const double state[4] = {restart_layout, (double) most_contacts_here(), (double) nvalues, keeps_last_force() ? 1.0 : 0.0};
  write_global(fp, state, 4);
}

void FixContacts::restart(char *buf)
{
  auto *list = reinterpret_cast<double *>(buf);
  if (list[0] != restart_layout)
    error->all(FLERR, "fix {}: the restart file holds the contact history in another layout ({:#x}, this plugin "
                      "reads {:#x}): it was written by another version of PDEM; start the run from its deck",
               style, static_cast<std::uint32_t>(list[0]), static_cast<std::uint32_t>(restart_layout));
  set_values_per_contact(static_cast<int>(list[2]));
  keep_last_force(list[3] != 0.0);
  read_from_restart = true;
}

int FixContacts::size_restart(int i) { return 2 + ncontact[i] * stride() + last_force_values(); }

// The file holds one size for every rank's atoms (read_restart sizes each atom's store by it, rank
// 0 writes it): the largest record of any rank. LAMMPS calls this on every rank.
int FixContacts::maxsize_restart()
{
  int most = most_contacts_here(), most_anywhere = 0;
  MPI_Allreduce(&most, &most_anywhere, 1, MPI_INT, MPI_MAX, world);
  return 2 + most_anywhere * stride() + last_force_values();
}

double FixContacts::memory_usage()
{
  return (double) nmax_local * (sizeof(int) + sizeof(bigint) + last_force_values() * sizeof(double)) +
      (double) (pool.capacity() + next_pool.capacity()) * sizeof(double) +
      (double) next_first.capacity() * sizeof(bigint);
}

}    // namespace PDEM
