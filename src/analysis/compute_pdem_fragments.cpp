#include "analysis/compute_pdem_fragments.h"

#include "common/parse.h"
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

#include <algorithm>
#include <numeric>
#include <string>
#include <unordered_map>
#include <utility>

using namespace LAMMPS_NS;

namespace PDEM {

namespace {
constexpr const char *usage = "expected 'compute ID group pdem/fragments [damage_threshold phi] [min_points N]'";
}

/* compute ID group pdem/fragments [damage_threshold phi] [min_points N] */
ComputeFragments::ComputeFragments(LAMMPS *lmp, int narg, char **arg) : Compute(lmp, narg, arg)
{
  const ArgReader args{error, lmp, "compute pdem/fragments"};
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (key == "damage_threshold") {
      damage_threshold = args.number(narg, arg, iarg, Range::NonNegative, "damage of a point, in [0,1)");
      if (damage_threshold >= 1.0)
        error->all(FLERR, "compute pdem/fragments: keyword damage_threshold expects a number in [0,1) (damage "
                          "never exceeds 1), got {}", arg[iarg + 1]);
    } else if (key == "min_points") {
      if (iarg + 1 >= narg)
        error->all(FLERR, "compute pdem/fragments: keyword min_points needs a value (a whole number >= 1)");
      const std::string text = arg[iarg + 1];
      min_points = positive_int(text);
      if (min_points < 1 || min_points > 1000000000)
        error->all(FLERR, "compute pdem/fragments: keyword min_points expects a whole number >= 1 (smallest "
                          "body counted as a fragment), got '{}'", text);
    } else {
      error->all(FLERR, "compute pdem/fragments: unknown keyword '{}' (known: damage_threshold min_points); {}",
                 key, usage);
    }
  }

  vector_flag = 1;
  size_vector = NUM_ENTRIES;
  extvector = 0;    // counts and masses of the whole group: never divided by the atom count
  vector = values;
  peratom_flag = 1;
  size_peratom_cols = 0;
  local_flag = 1;
  size_local_cols = 3;
  size_local_rows = 0;
  comm_forward = 1;
}

ComputeFragments::~ComputeFragments()
{
  memory->destroy(label_out);
  memory->destroy(local_out);
}

void ComputeFragments::init()
{
  if (!BondedModel::of(lmp))
    error->all(FLERR, "compute pdem/fragments needs pair style pdem/pmb or another bonded PD style (alone or in "
                      "pair hybrid): its intact bonds define the bodies");
  if (!atom->rmass_flag) error->all(FLERR, "compute pdem/fragments needs per-atom masses (atom style peri)");
  computed_step = -1;    // a new run may follow changes made at the same step (set, displace_atoms)
}

void ComputeFragments::setup() { computed_step = -1; }

void ComputeFragments::compute_vector()
{
  invoked_vector = update->ntimestep;
  analyse();
}

void ComputeFragments::compute_peratom()
{
  invoked_peratom = update->ntimestep;
  analyse();
  if (atom->nmax > nmax_atom) {
    memory->destroy(label_out);
    nmax_atom = atom->nmax;
    memory->create(label_out, nmax_atom, "pdem/fragments:label");
    vector_atom = label_out;
  }
  for (int i = 0; i < atom->nlocal; i++) label_out[i] = static_cast<double>(label[i]);
}

void ComputeFragments::compute_local()
{
  invoked_local = update->ntimestep;
  analyse();
  const int n = static_cast<int>(bodies.size());
  if (n > nmax_local) {
    memory->destroy(local_out);
    nmax_local = n;
    memory->create(local_out, nmax_local, 3, "pdem/fragments:bodies");
  }
  array_local = local_out;
  size_local_rows = n;
  for (int k = 0; k < n; k++) {
    local_out[k][0] = static_cast<double>(bodies[k].label);
    local_out[k][1] = bodies[k].points;
    local_out[k][2] = bodies[k].mass;
  }
}

// Labels, body sums and the global vector, once per step: thermo, dumps and fix pdem/damage
// asking at the same step share one analysis.
void ComputeFragments::analyse()
{
  if (computed_step == update->ntimestep) return;
  const BondedModel *model = BondedModel::of(lmp);
  if (!model)
    error->all(FLERR, "compute pdem/fragments needs pair style pdem/pmb or another bonded PD style (alone or in "
                      "pair hybrid)");
  auto *bonds = FixBonds::find(modify);
  if (!bonds || !bonds->built)
    error->all(FLERR, "compute pdem/fragments: the PD bond families do not exist yet (the bonded pair style builds them "
                      "at the start of the first run); invoke it during a run (thermo, dump) or after 'run 0'");

  // Between runs, commands that move atoms to other ranks (displace_atoms, delete_atoms) drop the
  // ghosts, and the forward communication below would use stale send lists.
  if (update->whichflag == 0) {
    int have = atom->nghost > 0 ? 1 : 0, any = 0;
    MPI_Allreduce(&have, &any, 1, MPI_INT, MPI_MAX, world);
    const bool periodic = domain->xperiodic || domain->yperiodic || domain->zperiodic;
    if (!any && (comm->nprocs > 1 || periodic))
      error->all(FLERR, "compute pdem/fragments: there are no ghost atoms (atoms were moved since the last run, "
                        "e.g. by displace_atoms); invoke it during a run (thermo, dump) or after 'run 0'");
  }

  // Counted: PD points (types of the bonded style) in the group; DEM spheres and others are not.
  const int nall = atom->nlocal + atom->nghost;
  const int *mask = atom->mask, *type = atom->type;
  std::vector<char> counted(nall);
  for (int i = 0; i < nall; i++) counted[i] = (mask[i] & groupbit) && model->is_pd_type(type[i]);

  label_components(*bonds, counted);
  sum_bodies(*bonds, counted);
  computed_step = update->ntimestep;
}

// Label of every counted point = smallest atom ID of its body. Step 1: union-find over the bonds
// between this rank's own points (exact local components in one pass). Step 2: rounds of ghost
// communication; a local component takes the smallest label seen across its bonds to ghosts. A
// label moves one rank further per round, so the rounds are bounded by the number of rank
// crossings along a body, not by its size in bonds. Bonds are stored at both ends and break at
// both ends in the same step, so what a rank sees of a bond to a ghost, the ghost's owner sees too.
void ComputeFragments::label_components(const FixBonds &bonds, const std::vector<char> &counted)
{
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  const tagint *tag = atom->tag;

  std::vector<int> parent(nlocal);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];    // path halving
    return i;
  };
  std::vector<std::pair<int, int>> to_ghost;    // (local point, ghost partner) over intact bonds
  // The map array when there is one: Atom::map() is virtual, and this loop visits every bond.
  const int *map_array = atom->map_style == Atom::MAP_ARRAY ? atom->get_map_array() : nullptr;
  const tagint map_max = atom->map_tag_max;    // a deleted partner's ID may lie beyond the array
  for (int i = 0; i < nlocal; i++) {
    if (!counted[i]) continue;
    const int n = bonds.npartner[i];
    const tagint *partner = bonds.partner[i];
    const unsigned char *broken = bonds.broken[i];
    int ri = find(i);    // stays a root: a union below links the larger root under the smaller
    for (int p = 0; p < n; p++) {
      if (broken[p]) continue;
      const tagint t = partner[p];
      const int j = !map_array ? atom->map(t) : t <= map_max ? map_array[t] : -1;    // the local copy if any
      if (j < 0)
        error->one(FLERR, "compute pdem/fragments: intact bond partner {} of atom {} is neither owned nor a ghost "
                          "on this rank", t, tag[i]);
      if (j < i || !counted[j]) continue;    // a bond between two local points: once, from its lower index
      if (j < nlocal) {
        int rj = find(j);
        if (rj != ri) {
          if (rj < ri) std::swap(ri, rj);
          parent[rj] = ri;
        }
      } else {
        to_ghost.emplace_back(i, j);
      }
    }
  }
  // Component labels, indexed by the component's root.
  std::vector<int> root(nlocal, -1);
  std::vector<tagint> component_label(nlocal, MAXTAGINT);
  label.assign(nall, 0);
  for (int i = 0; i < nlocal; i++)
    if (counted[i]) {
      root[i] = find(i);
      component_label[root[i]] = std::min(component_label[root[i]], tag[i]);
    }
  for (int i = 0; i < nlocal; i++)
    if (counted[i]) label[i] = component_label[root[i]];
  // (component, ghost) pairs: many bonds join the same pair. Dropping a repeat of the pair last
  // kept for that ghost removes most of them in one pass (a sort would cost more than the rounds).
  std::vector<int> last_component(nall - nlocal, -1);
  size_t kept = 0;
  for (size_t k = 0; k < to_ghost.size(); k++) {
    const int r = root[to_ghost[k].first], j = to_ghost[k].second;
    if (last_component[j - nlocal] == r) continue;
    last_component[j - nlocal] = r;
    to_ghost[kept++] = {r, j};
  }
  to_ghost.resize(kept);

  for (;;) {
    comm->forward_comm(this);
    int changed = 0;
    for (const auto &[r, j] : to_ghost)
      if (label[j] < component_label[r]) component_label[r] = label[j], changed = 1;
    int any = 0;
    MPI_Allreduce(&changed, &any, 1, MPI_INT, MPI_MAX, world);
    if (!any) break;
    if (changed)
      for (int i = 0; i < nlocal; i++)
        if (counted[i]) label[i] = component_label[root[i]];
  }
}

// Per-body sums: partial sums per label on each rank, sent to the rank label % nprocs, which
// completes them. Only one record per (rank, body) travels, never a record per point.
void ComputeFragments::sum_bodies(const FixBonds &bonds, const std::vector<char> &counted)
{
  const int nlocal = atom->nlocal, nprocs = comm->nprocs;
  const double *rmass = atom->rmass;

  std::unordered_map<tagint, int> slot;
  std::vector<Body> partial;
  for (int i = 0; i < nlocal; i++) {
    if (!counted[i]) continue;
    auto it = slot.find(label[i]);
    if (it == slot.end()) {
      it = slot.emplace(label[i], static_cast<int>(partial.size())).first;
      partial.push_back({label[i], 0.0, 0.0, 0.0});
    }
    Body &b = partial[it->second];
    b.points += 1.0;
    b.mass += rmass[i];
    if (bonds.damage(i) > damage_threshold) b.damaged_mass += rmass[i];
  }

  constexpr int per_body = 4;
  std::sort(partial.begin(), partial.end(), [&](const Body &a, const Body &b) {
    return std::make_pair(a.label % nprocs, a.label) < std::make_pair(b.label % nprocs, b.label);
  });
  std::vector<int> send_count(nprocs, 0), send_offset(nprocs, 0), recv_count(nprocs), recv_offset(nprocs, 0);
  std::vector<double> send;
  for (const Body &b : partial) {
    send_count[b.label % nprocs] += per_body;
    send.insert(send.end(), {ubuf(b.label).d, b.points, b.mass, b.damaged_mass});
  }
  MPI_Alltoall(send_count.data(), 1, MPI_INT, recv_count.data(), 1, MPI_INT, world);
  for (int p = 1; p < nprocs; p++) {
    send_offset[p] = send_offset[p - 1] + send_count[p - 1];
    recv_offset[p] = recv_offset[p - 1] + recv_count[p - 1];
  }
  std::vector<double> recv(recv_offset[nprocs - 1] + recv_count[nprocs - 1]);
  MPI_Alltoallv(send.data(), send_count.data(), send_offset.data(), MPI_DOUBLE, recv.data(), recv_count.data(),
                recv_offset.data(), MPI_DOUBLE, world);

  std::vector<Body> received;
  for (size_t k = 0; k < recv.size(); k += per_body)
    received.push_back({static_cast<tagint>(ubuf(recv[k]).i), recv[k + 1], recv[k + 2], recv[k + 3]});
  std::stable_sort(received.begin(), received.end(),
                   [](const Body &a, const Body &b) { return a.label < b.label; });
  bodies.clear();
  for (const Body &b : received) {
    if (!bodies.empty() && bodies.back().label == b.label) {
      bodies.back().points += b.points;
      bodies.back().mass += b.mass;
      bodies.back().damaged_mass += b.damaged_mass;
    } else {
      bodies.push_back(b);
    }
  }

  // The main body: the heaviest; of equal masses, the smallest label. Every body's total sits on
  // one rank only, so the comparison with the global maximum is exact.
  double heaviest_here = -1.0, heaviest = -1.0;
  for (const Body &b : bodies) heaviest_here = std::max(heaviest_here, b.mass);
  MPI_Allreduce(&heaviest_here, &heaviest, 1, MPI_DOUBLE, MPI_MAX, world);
  tagint main_here = MAXTAGINT, main_label = MAXTAGINT;
  for (const Body &b : bodies)
    if (b.mass == heaviest) main_here = std::min(main_here, b.label);
  MPI_Allreduce(&main_here, &main_label, 1, MPI_LMP_TAGINT, MPI_MIN, world);

  enum { NBODIES, NFRAGMENTS, NLOOSE, MAIN_MASS_S, MAIN_POINTS_S, TOTAL, ERODED, FRAGMENT, DEBRIS, DAMAGED, NSUMS };
  double sums_here[NSUMS] = {}, sums[NSUMS] = {}, largest_here = 0.0, largest = 0.0;
  for (const Body &b : bodies) {
    sums_here[NBODIES] += 1.0;
    sums_here[TOTAL] += b.mass;
    if (b.label == main_label) {
      sums_here[MAIN_MASS_S] += b.mass;
      sums_here[MAIN_POINTS_S] += b.points;
      sums_here[DAMAGED] += b.damaged_mass;
      continue;
    }
    sums_here[ERODED] += b.mass;
    largest_here = std::max(largest_here, b.mass);
    if (b.points == 1.0) sums_here[NLOOSE] += 1.0;
    if (b.points >= min_points) {
      sums_here[NFRAGMENTS] += 1.0;
      sums_here[FRAGMENT] += b.mass;
    } else {
      sums_here[DEBRIS] += b.mass;
    }
  }
  MPI_Allreduce(sums_here, sums, NSUMS, MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(&largest_here, &largest, 1, MPI_DOUBLE, MPI_MAX, world);

  values[BODIES] = sums[NBODIES];
  values[FRAGMENTS] = sums[NFRAGMENTS];
  values[LOOSE_POINTS] = sums[NLOOSE];
  values[MAIN_MASS] = sums[MAIN_MASS_S];
  values[MAIN_POINTS] = sums[MAIN_POINTS_S];
  values[MAIN_LABEL] = sums[NBODIES] > 0.0 ? static_cast<double>(main_label) : 0.0;
  values[TOTAL_MASS] = sums[TOTAL];
  values[ERODED_MASS] = sums[ERODED];
  values[FRAGMENT_MASS] = sums[FRAGMENT];
  values[DEBRIS_MASS] = sums[DEBRIS];
  values[LARGEST_FRAGMENT_MASS] = largest;
  values[DAMAGED_ATTACHED_MASS] = sums[DAMAGED];
}

int ComputeFragments::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  for (int k = 0; k < n; k++) buf[k] = ubuf(label[list[k]]).d;
  return n;
}

void ComputeFragments::unpack_forward_comm(int n, int first, double *buf)
{
  for (int k = 0; k < n; k++) label[first + k] = static_cast<tagint>(ubuf(buf[k]).i);
}

double ComputeFragments::memory_usage()
{
  return label.capacity() * sizeof(tagint) + bodies.capacity() * sizeof(Body) + nmax_atom * sizeof(double) +
      nmax_local * 3.0 * sizeof(double);
}

}    // namespace PDEM
