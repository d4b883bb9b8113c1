// pair pdem/pmb: the glue of the lattice-row loop (pd/pmb_rows.h): compiling the rows from the
// bond list, one sweep over them per step, and the mixed-precision recentring.
#include "pd/pair_pdem_pmb.h"

#include "common/profile.h"
#include "common/virial.h"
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

// Rows of bonds that lattice points share (pd/pmb_rows.h). Points are numbered by atom ID; a bond
// between two local points belongs to its lower-numbered end. Consecutive points whose bonds have
// the same offsets and constants (to round-off), up to a few holes, form a row; rows shorter than
// min_row stay in the list.
void PairPMB::compile_rows(const std::vector<std::pair<int, ListedBond>> &broken_local)
{
  constexpr int min_row = 4;
  const int nlocal = atom->nlocal;
  rows_over_limit.clear();
  auto no_rows = [this]() {
    rows_active = false;
    row_bonds = RowBonds();
    row_point.clear(), row_number.clear(), row_of_point.clear(), rest_first.clear(), rest_bonds.clear();
    rest_copies.clear();
    row_anchor.clear();
  };
  no_rows();
  if (!rows_allowed()) return;
  const tagint *tag = atom->tag;
  const int *type = atom->type;
  row_bonds.any_alpha = any_alpha;
  row_point.resize(nlocal);
  std::iota(row_point.begin(), row_point.end(), 0);
  std::sort(row_point.begin(), row_point.end(), [tag](int a, int b) { return tag[a] < tag[b]; });
  row_number.assign(nlocal, 0);
  for (int k = 0; k < nlocal; k++) row_number[row_point[k]] = k;

  // Mixed precision works on displacements from reference positions: x0, shifted into the frame
  // of each point's current image (x0 is never wrapped). A bond joins a row only if its
  // reference bond A_j - A_i is as long as the bond's reference length (x0 is the configuration
  // the families were built from) and, below, the same vector for every point of the row.
  const bool mixed = mixed_precision;
  auto anchor_step = [this](int ki, int kj, int d) { return row_anchor[3 * kj + d] - row_anchor[3 * ki + d]; };
  if (mixed) {
    row_anchor.resize(3 * static_cast<size_t>(nlocal));
    double **x = atom->x, **x0 = atom->x0;
    for (int k = 0; k < nlocal; k++) {
      const int i = row_point[k];
      double unwrapped[3];
      domain->unmap(x[i], atom->image[i], unwrapped);
      for (int d = 0; d < 3; d++) row_anchor[3 * k + d] = x0[i][d] + (x[i][d] - unwrapped[d]);
    }
  }
  constexpr double same_reference = 1e-9;    // relative: round-off of lattice coordinates, no more
  // Each point's intact local-local bonds to later points, (offset, listed bond), by offset.
  auto row_candidate = [&](int i, const ListedBond &bond) {
    if (bond.slot_j == ghost_slot || bond.stiffness_length == 0.0) return false;
    if (!mixed) return true;
    const int ki = std::min(row_number[i], row_number[bond.j]), kj = std::max(row_number[i], row_number[bond.j]);
    const double length = std::sqrt(std::pow(anchor_step(ki, kj, 0), 2) + std::pow(anchor_step(ki, kj, 1), 2) +
                                    std::pow(anchor_step(ki, kj, 2), 2));
    return std::fabs(length * bond.inv_ref_length - 1.0) <= same_reference;
  };
  // Candidate b < nlisted is listed bond b; a larger one is broken_local[b - nlisted], a slot that
  // stays empty (it fills a row's table, and is no hole, but holds no bond).
  const int nlisted = static_cast<int>(bond_list.size());
  auto candidate = [&](int b) -> const ListedBond & {
    return b < nlisted ? bond_list[b] : broken_local[b - nlisted].second;
  };
  std::vector<int> later_first(nlocal + 1, 0);
  long local_bonds = 0;    // intact local-local bonds, candidates or not: what rows must carry half of
  auto for_each_candidate = [&](auto &&visit) {
    for (int i = 0; i < nlocal; i++)
      for (int b = first_bond[i]; b < first_bond[i + 1]; b++) visit(i, b);
    for (int e = 0; e < static_cast<int>(broken_local.size()); e++) visit(broken_local[e].first, nlisted + e);
  };
  for_each_candidate([&](int i, int b) {
    const ListedBond &bond = candidate(b);
    if (b < nlisted) local_bonds += bond.slot_j != ghost_slot && bond.stiffness_length != 0.0;
    // (a broken one carries its constants and a local slot_j, so it passes as a listed one would)
    if (row_candidate(i, bond)) later_first[std::min(row_number[i], row_number[bond.j]) + 1]++;
  });
  for (int k = 0; k < nlocal; k++) later_first[k + 1] += later_first[k];
  std::vector<std::pair<int, int>> later(later_first[nlocal]);
  std::vector<int> fill(later_first.begin(), later_first.end() - 1);
  for_each_candidate([&](int i, int b) {
    const ListedBond &bond = candidate(b);
    if (!row_candidate(i, bond)) return;
    const int ki = row_number[i], kj = row_number[bond.j];
    later[fill[std::min(ki, kj)]++] = {std::abs(kj - ki), b};
  });

  // Mostly in order already (a point's family is sorted by partner ID, and IDs give row numbers).
  for (int k = 0; k < nlocal; k++)
    if (!std::is_sorted(later.begin() + later_first[k], later.begin() + later_first[k + 1]))
      std::sort(later.begin() + later_first[k], later.begin() + later_first[k + 1]);

  // Reference lengths come from lattice coordinates, whose differences round differently at
  // different positions, by some eps |x| (a block moved 1 m by displace_atoms: 7e-12 of its 1.7 mm
  // bonds, ~50 eps |x| / xi): bonds alike to 256 eps |x| / xi, or to 1e-12, are the same bond (a
  // row takes its first point's; the list's own stretches carry that rounding too).
  double coord_scale = 0.0;    // the largest coordinate of this rank's points (not the box's: grains may widen it)
  for (int i = 0; i < nlocal; i++)
    for (int d = 0; d < 3; d++) coord_scale = std::max(coord_scale, std::fabs(atom->x[i][d]));
  auto alike = [coord_scale](double u, double v, double inv_length) {
    if (u == v) return true;
    const double rounding = 256.0 * std::numeric_limits<double>::epsilon() * coord_scale * inv_length;
    return std::fabs(u - v) <= std::max(1e-12, rounding) * std::fabs(u);
  };
  // alpha of the bond from point k (row numbering) to point k + offset.
  auto bond_alpha = [&](int k, int offset) {
    return any_alpha ? alpha[type[row_point[k]]][type[row_point[k + offset]]] : 0.0;
  };
  // A row is a run of consecutive points with one table of offsets. A point need not have a bond
  // at every offset of its row (a partner beyond the surface, on another rank, or broken before
  // the list was compiled): that slot is a hole, a zero intact flag, and a bond to a ghost partner
  // stays in the list. Holes cost as much as bonds in the row loop, so a point joins a row
  // only while at most max_holes of the row's slots are holes, and only with the same constants
  // at every offset the row already has (5%, the cheapest of the limits tried: doc/performance.md
  // section 11). Along a
  // lattice row of a convex body the offsets are the same for every point, so the points near the
  // surface join the interior's rows.
  constexpr double max_holes = 0.05;
  struct Slot {
    int offset;
    const ListedBond *bond;    // the row's constants for this offset (its first point's bond)
    double alpha;
    int first_point;           // mixed precision: that point, whose reference bond the row uses
  };
  // Point k's reference bond at the slot's offset is the row's (its first point's).
  auto same_step = [&](int k, const Slot &slot) {
    const int k0 = slot.first_point, offset = slot.offset;
    const double tolerance = same_reference / slot.bond->inv_ref_length;
    for (int d = 0; d < 3; d++)
      if (std::fabs(anchor_step(k, k + offset, d) - anchor_step(k0, k0 + offset, d)) > tolerance) return false;
    return true;
  };
  std::vector<Slot> table, merged;
  // Point k's bond q at the slot's offset has the row's constants.
  auto same_constants = [&](int k, const Slot &slot, const ListedBond &q) {
    const ListedBond &p = *slot.bond;
    return p.crit_stretch == q.crit_stretch && alike(p.stiffness_length, q.stiffness_length, p.inv_ref_length) &&
        alike(p.inv_ref_length, q.inv_ref_length, p.inv_ref_length) && slot.alpha == bond_alpha(k, slot.offset) &&
        (!mixed || same_step(k, slot));
  };
  // Point k against `table`: 0 if a shared offset's constants differ; 1 if all of k's offsets are
  // in the table already (most points: the table stays); 2 if `merged` holds the grown table.
  auto merge_point = [&](int k) {
    size_t a = 0;
    int e = later_first[k];
    for (; e < later_first[k + 1]; e++) {
      const int offset = later[e].first;
      while (a < table.size() && table[a].offset < offset) a++;
      if (a == table.size() || table[a].offset != offset) break;
      if (!same_constants(k, table[a], candidate(later[e].second))) return 0;
      a++;
    }
    if (e == later_first[k + 1]) return 1;
    merged.clear();
    a = 0;
    for (e = later_first[k]; e < later_first[k + 1]; e++) {
      const auto &[offset, b] = later[e];
      while (a < table.size() && table[a].offset < offset) merged.push_back(table[a++]);
      const ListedBond &q = candidate(b);
      if (a < table.size() && table[a].offset == offset) {
        if (!same_constants(k, table[a], q)) return 0;
        merged.push_back(table[a++]);
      } else {
        merged.push_back({offset, &q, bond_alpha(k, offset), k});
      }
    }
    while (a < table.size()) merged.push_back(table[a++]);
    return 2;
  };
  std::vector<char> in_row(bond_list.size(), 0);
  row_of_point.assign(nlocal, -1);
  long row_bond_count = 0;
  // Intact bonds (listed candidates) among point k's candidates.
  auto intact_of = [&](int k) {
    long n = 0;
    for (int e = later_first[k]; e < later_first[k + 1]; e++) n += later[e].second < nlisted;
    return n;
  };
  for (int k = 0; k < nlocal;) {
    table.clear();
    if (merge_point(k) == 2) table.swap(merged);
    int length = 1;
    long filled = later_first[k + 1] - later_first[k];
    while (k + length < nlocal) {
      const int c = k + length;
      const int merge = merge_point(c);
      if (merge == 0) break;
      const std::vector<Slot> &next = merge == 2 ? merged : table;
      const long slots = static_cast<long>(length + 1) * static_cast<long>(next.size());
      const long now_filled = filled + later_first[c + 1] - later_first[c];
      // Every slot's partner index must be a local point (holes read its coordinates).
      if (next.empty() || c + next.back().offset >= nlocal ||
          static_cast<double>(slots - now_filled) > max_holes * static_cast<double>(slots))
        break;
      if (merge == 2) table.swap(merged);
      filled = now_filled;
      length++;
    }
    // A row whose slots are mostly empty (broken bonds, holes) costs more than its bonds would in
    // the list: an empty slot costs the row loop what a bond does, and a listed bond about three
    // times that (doc/performance.md, section 6).
    long intact_here = 0;
    for (int t = 0; t < length; t++) intact_here += intact_of(k + t);
    const long slots_here = static_cast<long>(length) * static_cast<long>(table.size());
    if (length >= min_row && !table.empty() && 3 * intact_here >= slots_here) {
      Row row;
      row.start = k, row.length = length;
      row.first_offset = static_cast<int>(row_bonds.offsets.size());
      row.noffsets = static_cast<int>(table.size());
      row.first_bond = row_bonds.size();
      for (const Slot &slot : table) {
        row_bonds.offsets.push_back({slot.offset, slot.bond->stiffness_length, slot.bond->inv_ref_length,
                                     slot.bond->crit_stretch, slot.alpha});
        if (mixed) {
          double bond[3];
          for (int d = 0; d < 3; d++) bond[d] = anchor_step(slot.first_point, slot.first_point + slot.offset, d);
          row_bonds.offsets.back().set_reference(bond);
        }
      }
      row_bonds.intact.resize(row_bonds.intact.size() + static_cast<size_t>(row.noffsets) * length, 0);
      for (int t = 0; t < length; t++) {
        row_of_point[k + t] = static_cast<int>(row_bonds.rows.size());
        int q = 0;
        for (int e = later_first[k + t]; e < later_first[k + t + 1]; e++) {
          while (table[q].offset < later[e].first) q++;
          if (later[e].second >= nlisted) continue;    // broken: the slot stays empty
          row_bonds.intact[row.first_bond + static_cast<long>(q) * length + t] = 1;
          in_row[later[e].second] = 1;
        }
      }
      row_bond_count += intact_here;
      row_bonds.rows.push_back(row);
    }
    k += length;
  }
  // Rows pay off when they carry most bonds: otherwise (a body broken into pieces, atoms not in
  // lattice order) the list alone is faster than rows plus a list reached through an index.
  if (2 * row_bond_count < local_bonds) return no_rows();
  row_bonds.nbonds = row_bond_count;
  rows_active = true;
  row_slot_settled.resize(row_bonds.intact.size());
  for (size_t k = 0; k < row_slot_settled.size(); k++) row_slot_settled[k] = row_bonds.intact[k] == 0;
  rest_first.assign(nlocal + 1, 0);
  rest_bonds.clear();
  for (int i = 0; i < nlocal; i++) {
    rest_first[i] = static_cast<int>(rest_bonds.size());
    for (int b = first_bond[i]; b < first_bond[i + 1]; b++)
      if (!in_row[b]) rest_bonds.push_back(b);
  }
  rest_first[nlocal] = static_cast<int>(rest_bonds.size());
  copy_rest_bonds();
}

void PairPMB::copy_rest_bonds()
{
  rest_copies.resize(rest_bonds.size());
  for (size_t q = 0; q < rest_bonds.size(); q++) rest_copies[q] = bond_list[rest_bonds[q]];
  rest_copies_stale = false;
}

// v in Real, beyond Real's range as +-infinity (atom style peri starts s0 at DBL_MAX, which a
// plain conversion to float leaves undefined).
namespace {
template <class Real> Real saturated(double v)
{
  constexpr double top = std::numeric_limits<Real>::max();
  return v > top ? std::numeric_limits<Real>::infinity() : v < -top ? -std::numeric_limits<Real>::infinity()
                                                                    : static_cast<Real>(v);
}
}    // namespace

// The row sweep on copies in row numbering: positions (double) or displacements from the anchors
// (mixed), forces added back to atom->f, alpha's raises into raise_next.
template <class Real>
double PairPMB::sweep_rows(std::vector<Real> &coords, std::vector<Real> &forces, bool with_energy, double *virial)
{
  constexpr bool mixed = std::is_same_v<Real, float>;
  const int n = static_cast<int>(row_point.size());
  const double *x = atom->x[0];
  double *f = atom->f[0];
  coords.resize((row_bonds.any_alpha ? 5 : 3) * static_cast<size_t>(n) + row_padding);
  forces.assign(3 * static_cast<size_t>(n) + row_padding, Real(0));
  Real *X = coords.data(), *Y = X + n, *Z = Y + n;
  Real *FX = forces.data(), *FY = FX + n, *FZ = FY + n;
  for (int k = 0; k < n; k++) {
    const int i = row_point[k];
    if constexpr (mixed) {
      const double *anchor = &row_anchor[3 * static_cast<size_t>(k)];
      X[k] = static_cast<float>(x[3 * i] - anchor[0] - row_shift[0]);
      Y[k] = static_cast<float>(x[3 * i + 1] - anchor[1] - row_shift[1]);
      Z[k] = static_cast<float>(x[3 * i + 2] - anchor[2] - row_shift[2]);
    } else {
      X[k] = x[3 * i], Y[k] = x[3 * i + 1], Z[k] = x[3 * i + 2];
    }
  }
  std::conditional_t<mixed, RowPointsMixed, RowPoints> points{X, Y, Z, FX, FY, FZ};
  if (row_bonds.any_alpha) {
    Real *raise = Z + n, *row_raise_next = raise + n;
    for (int k = 0; k < n; k++)
      raise[k] = saturated<Real>(atom->s0[row_point[k]]), row_raise_next[k] = -std::numeric_limits<Real>::infinity();
    points.raise = raise, points.raise_next = row_raise_next;
  }
  const double energy = row_bond_forces(row_bonds, points, rows_over_limit, with_energy);
  for (int k = 0; k < n; k++) {
    const int i = row_point[k];
    f[3 * i] += FX[k], f[3 * i + 1] += FY[k], f[3 * i + 2] += FZ[k];
  }
  // Row bonds join local points only: their virial is sum x_i (x) f_i over the row points.
  if (virial) {
    double v[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    for (int k = 0; k < n; k++) {
      const double *xi = &x[3 * row_point[k]];
      const double fk[3] = {FX[k], FY[k], FZ[k]};
      add_outer_product(v, xi, fk);
    }
    for (int c = 0; c < 6; c++) virial[c] += v[c];
  }
  if (row_bonds.any_alpha)
    for (int k = 0; k < n; k++)
      raise_next[row_point[k]] = std::max(raise_next[row_point[k]], static_cast<double>(points.raise_next[k]));
  return energy;
}

// Mixed precision keeps ~7 digits of each displacement (pd/pmb_rows.h): the stretch error is
// about 1.2e-7 |u| / |xi| (both ends rounded), so a body that moved far as a whole would lose its
// stretches. At each re-neighbouring the common shift moves to the mean displacement of this
// rank's row points with intact bonds, in steps of 1/64 horizon (a body at rest keeps the shift 0;
// LAMMPS re-neighbours on the steps that write restart files, so a run continued from one starts
// from the straight run's shift, on the same ranks). Points with intact bonds that stay far from
// it (bodies that moved apart, or one that turned) make the error exceed 1% of the smallest
// critical stretch: a warning, once per run. Collective.
void PairPMB::recentre_rows()
{
  double far = 0.0, xi_min = HUGE_VAL, s0_min = HUGE_VAL;
  if (rows_active) {
    const double *x = atom->x[0];
    // The points of rows that keep intact bonds: not DEM grains, points outside rows or fragments
    // (a target at rest keeps c = 0 while grains fly past it on the same rank).
    auto bonded = [this](int i) { return bonds->damage(i) < 1.0 - 1e-9; };    // row points all had bonds
    auto displacement = [&](int k, int d) {
      return x[3 * row_point[k] + d] - row_anchor[3 * static_cast<size_t>(k) + d];
    };
    double mean[3] = {0.0, 0.0, 0.0};
    long counted = 0;
    for (const Row &row : row_bonds.rows)
      for (int k = row.start; k < row.start + row.length; k++)
        if (bonded(row_point[k])) {
          counted++;
          for (int d = 0; d < 3; d++) mean[d] += displacement(k, d);
        }
    const double step = horizon / 64.0;
    if (counted > 0)
      for (int d = 0; d < 3; d++) row_shift[d] = step * std::round(mean[d] / static_cast<double>(counted) / step);
    for (const Row &row : row_bonds.rows)
      for (int k = row.start; k < row.start + row.length; k++)
        if (bonded(row_point[k]))
          for (int d = 0; d < 3; d++) far = std::max(far, std::fabs(displacement(k, d) - row_shift[d]));
    for (const RowOffset &o : row_bonds.offsets)
      xi_min = std::min(xi_min, 1.0 / o.inv_ref_length), s0_min = std::min(s0_min, o.crit_stretch);
  }
  if (warned_far_from_shift) return;
  constexpr double rounding = 1.2e-7;    // 2 x 2^-24: both ends' displacements rounded to float
  double share[2] = {xi_min < HUGE_VAL && s0_min < HUGE_VAL ? rounding * far / xi_min / s0_min : 0.0, far},
         worst[2] = {0.0, 0.0};
  MPI_Allreduce(share, worst, 2, MPI_DOUBLE, MPI_MAX, world);
  if (worst[0] <= 0.01) return;
  warned_far_from_shift = true;
  if (comm->me == 0)
    error->warning(FLERR, "pair_style pdem/pmb precision mixed: step {}: points with intact bonds moved up to {:.3g} m "
                          "more than their rank's mean displacement (bodies moving apart or turning); their "
                          "single-precision stretches may be off by {:.2g} of the smallest critical stretch: use "
                          "precision double",
                   update->ntimestep, worst[1], worst[0]);
}

// The row bonds' forces and energy (and alpha's raises, into raise_next); bonds the row loop found
// past their limit are broken through break_bond() as in the list.
double PairPMB::eval_rows(bool with_energy, double *virial)
{
  if (row_bonds.rows.empty()) return 0.0;
  rows_over_limit.clear();
  const double energy = mixed_precision ? sweep_rows<float>(row_coords_mixed, row_forces_mixed, with_energy, virial)
                                        : sweep_rows<double>(row_coords, row_forces, with_energy, virial);
  for (const auto &[r, q] : rows_over_limit) {
    const Row row = row_bonds.rows[r];
    const RowOffset o = row_bonds.offsets[row.first_offset + q];
    for (int t = 0; t < row.length; t++) {
      const long flag = row.first_bond + static_cast<long>(q) * row.length + t;
      // Only slots the sweep has just cleared: holes and bonds broken before are settled, and
      // searching the list for them again at every new break in their row made this loop cost
      // half the sweep once damage spread (doc/performance.md, section 7).
      if (row_bonds.slot_intact(flag) || row_slot_settled[flag]) continue;
      row_slot_settled[flag] = 1;
      // The listed bond: under the lower local index of its two ends; broken now unless it was
      // before. A hole may stand for an intact bond that is not in the row (precision mixed: its
      // x0 step is not its reference bond): the list evaluates that one, so it is left alone.
      const int a = row.start + t, c = a + o.offset;
      const int i = std::min(row_point[a], row_point[c]), j = std::max(row_point[a], row_point[c]);
      for (int b = first_bond[i]; b < first_bond[i + 1]; b++)
        if (bond_list[b].j == j) {
          const bool in_rest = std::binary_search(rest_bonds.begin() + rest_first[i],
                                                  rest_bonds.begin() + rest_first[i + 1], b);
          if (bond_list[b].stiffness_length != 0.0 && !in_rest) break_bond(i, bond_list[b]);
          break;
        }
    }
  }
  return energy;
}

// A listed bond between local points i and j broke: its row flag (if it has one) goes too.
void PairPMB::clear_row_bond(int i, int j)
{
  const int lo = std::min(row_number[i], row_number[j]), offset = std::abs(row_number[j] - row_number[i]);
  const int r = row_of_point[lo];
  if (r < 0) return;
  const Row &row = row_bonds.rows[r];
  for (int q = 0; q < row.noffsets; q++)
    if (row_bonds.offsets[row.first_offset + q].offset == offset) {
      const long flag = row.first_bond + static_cast<long>(q) * row.length + (lo - row.start);
      row_bonds.clear_slot(flag);
      row_slot_settled[flag] = 1;
      return;
    }
}

}    // namespace PDEM
