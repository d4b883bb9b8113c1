#include "pd/pair_pdem_pmb.h"

#include "common/adaptive_step.h"
#include "common/dispatch.h"
#include "common/global_restart.h"
#include "common/parse.h"
#include "common/profile.h"
#include "common/virial.h"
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
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <numeric>
#include <type_traits>
#include <unordered_map>

using namespace LAMMPS_NS;

namespace PDEM {

namespace {
constexpr double unbounded = std::numeric_limits<double>::infinity();
}    // namespace

PairPMB::PairPMB(LAMMPS *lmp) : BondedPair(lmp)
{
  // compute pair pdem/pmb: c_ID[1] = bonds evaluated in lattice rows (summed over ranks).
  nextra = 2;    // compute pair: bonds in lattice rows, and of those the ones in single precision
  pvector = new double[nextra];
  pvector[0] = pvector[1] = 0.0;
}

PairPMB::~PairPMB()
{
  delete[] pvector;
  if (allocated) {
    memory->destroy(youngs_in);
    memory->destroy(crit_stretch_in);
    memory->destroy(fracture_energy_in);
    memory->destroy(yield_in);
    memory->destroy(alpha_in);
    memory->destroy(alpha);
    memory->destroy(micromodulus);
    memory->destroy(crit_stretch);
    memory->destroy(yield_stretch);
  }
}

void PairPMB::allocate()
{
  allocate_types();
  const int n = atom->ntypes + 1;
  memory->create(youngs_in, n, n, "pair:youngs_in");
  memory->create(crit_stretch_in, n, n, "pair:crit_stretch_in");
  memory->create(fracture_energy_in, n, n, "pair:fracture_energy_in");
  memory->create(yield_in, n, n, "pair:yield_in");
  memory->create(alpha_in, n, n, "pair:alpha_in");
  memory->create(alpha, n, n, "pair:alpha");
  memory->create(micromodulus, n, n, "pair:micromodulus");
  memory->create(crit_stretch, n, n, "pair:crit_stretch");
  memory->create(yield_stretch, n, n, "pair:yield_stretch");
  for (int i = 0; i < n; i++) {
    for (int j = 0; j < n; j++) {
      youngs_in[i][j] = crit_stretch_in[i][j] = fracture_energy_in[i][j] = yield_in[i][j] = not_given;
      alpha_in[i][j] = not_given;
      micromodulus[i][j] = crit_stretch[i][j] = alpha[i][j] = 0.0;
      yield_stretch[i][j] = unbounded;
    }
  }
}

/* pair_style pdem/pmb horizon [partial_volume yes|no] [surface_correction yes|no] [lattice_rows yes|no]
   [precision double|mixed] */
void PairPMB::settings(int narg, char **arg)
{
  const ArgReader args{error, lmp, "pair_style pdem/pmb"};
  read_horizon(narg, arg,
               "pair_style pdem/pmb <horizon> [partial_volume yes|no] [surface_correction yes|no] [lattice_rows yes|no] "
               "[precision double|mixed]");
  lattice_rows = true;
  mixed_precision = false;
  for (int iarg = 1; iarg < narg; iarg += 2) {
    if (bonded_keyword(args, narg, arg, iarg)) continue;
    if (strcmp(arg[iarg], "lattice_rows") == 0)
      lattice_rows = args.yes_no(narg, arg, iarg);
    else if (strcmp(arg[iarg], "precision") == 0) {
      if (iarg + 1 >= narg) error->all(FLERR, "pair_style pdem/pmb: keyword precision needs a value (double or mixed)");
      if (strcmp(arg[iarg + 1], "double") == 0) mixed_precision = false;
      else if (strcmp(arg[iarg + 1], "mixed") == 0) mixed_precision = true;
      else
        error->all(FLERR, "pair_style pdem/pmb: keyword precision expects double or mixed, got '{}'", arg[iarg + 1]);
    } else
      error->all(FLERR, "pair_style pdem/pmb: unknown keyword '{}' (known: partial_volume surface_correction "
                        "lattice_rows precision)",
                 arg[iarg]);
  }
  if (mixed_precision && !lattice_rows)
    error->all(FLERR, "pair_style pdem/pmb: precision mixed applies to the bonds in lattice rows; it needs "
                      "lattice_rows yes");
}

/* pair_coeff I J [E value] [rho value] [s0 value | G0 value] [yield value] */
void PairPMB::coeff(int narg, char **arg)
{
  if (narg < 2) error->all(FLERR, "Incorrect args for pair coefficients: pair_coeff I J keyword value ...");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);

  const ArgReader args{error, lmp, "pair_coeff (pdem/pmb)"};
  double youngs = not_given, rho = not_given, s0 = not_given, g0 = not_given, yield = not_given;
  double alpha_given = not_given;
  for (int iarg = 2; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (key == "E") youngs = args.number(narg, arg, iarg, Range::Positive, "Young's modulus, pressure units");
    else if (key == "rho") rho = args.number(narg, arg, iarg, Range::Positive, "mass density, mass/volume");
    else if (key == "s0") s0 = args.number(narg, arg, iarg, Range::Positive, "critical stretch");
    else if (key == "G0") g0 = args.number(narg, arg, iarg, Range::Positive, "fracture energy, energy/area");
    else if (key == "yield") yield = args.number(narg, arg, iarg, Range::Positive, "yield stretch");
    else if (key == "alpha")
      alpha_given = args.number(narg, arg, iarg, Range::NonNegative, "compression factor of the critical stretch");
    else if (key == "nu")
      error->all(FLERR, "pair_coeff (pdem/pmb): bond-based PD fixes Poisson's ratio at 1/4; "
                        "keyword nu is not accepted (E alone sets the micro-modulus)");
    else
      error->all(FLERR, "pair_coeff (pdem/pmb): unknown keyword '{}' (known: E rho s0 G0 yield alpha)", key);
  }
  if (given(s0) && given(g0))
    error->all(FLERR, "pair_coeff (pdem/pmb): give the critical stretch s0 or the fracture energy G0, not both");
  if (given(yield) && given(s0) && yield >= s0)
    error->all(FLERR, "pair_coeff (pdem/pmb): yield stretch {} must be below the critical stretch s0 {}", yield, s0);

  if (given(rho) && !covers_diagonal(ilo, ihi, jlo, jhi))
    error->all(FLERR, "pair_coeff (pdem/pmb): rho is a property of one type; give it with pair_coeff I I");

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    for (int j = std::max(jlo, i); j <= jhi; j++) {
      if (i == j) {
        if (!given(youngs) || !(given(rho) || given(density[i])) || !(given(s0) || given(g0)))
          error->all(FLERR, "pair_coeff (pdem/pmb) for type {0} {0} needs E, rho and one of s0 or G0, e.g. "
                            "'pair_coeff {0} {0} E 22.35e9 rho 2200 s0 5e-4'", i);
        if (given(rho)) density[i] = rho;
      }
      youngs_in[i][j] = youngs;
      crit_stretch_in[i][j] = s0;
      fracture_energy_in[i][j] = g0;
      yield_in[i][j] = yield;
      alpha_in[i][j] = alpha_given;
      setflag[i][j] = 1;
      count++;
    }
  }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients: no type pair matched");
}

// Fills the derived constants of pair (i,j). Unset entries of an interface are averaged from the
// two types: E and G0 arithmetically (then c and s0 follow from them), yield at the weaker type.
void PairPMB::derive_pair(int i, int j)
{
  auto type_g0 = [&](int t) {
    return given(fracture_energy_in[t][t])
        ? fracture_energy_in[t][t]
        : laws::fracture_energy_from_critical_stretch(crit_stretch_in[t][t], youngs_in[t][t], horizon);
  };
  double youngs = youngs_in[i][j];
  if (i != j && !given(youngs)) youngs = 0.5 * (youngs_in[i][i] + youngs_in[j][j]);

  double s0 = crit_stretch_in[i][j];
  if (!given(s0)) {
    double g0 = fracture_energy_in[i][j];
    if (!given(g0)) g0 = (i == j) ? type_g0(i) : 0.5 * (type_g0(i) + type_g0(j));
    s0 = laws::critical_stretch_from_fracture_energy(g0, youngs, horizon);
  }
  double yield = yield_in[i][j];
  if (!given(yield) && i != j) {
    const double yi = given(yield_in[i][i]) ? yield_in[i][i] : unbounded;
    const double yj = given(yield_in[j][j]) ? yield_in[j][j] : unbounded;
    yield = std::min(yi, yj);
  }
  if (!given(yield)) yield = unbounded;
  // A yield given for this pair must lie below its s0, also when s0 comes from G0 or from the
  // two types; one inherited by an interface from its weaker type may not, and then the bond
  // breaks before it yields: it is elastic.
  if (given(yield_in[i][j]) && yield >= s0)
    error->all(FLERR, "pair_coeff (pdem/pmb) {} {}: yield stretch {} must be below the critical stretch {} (from "
                      "{})", i, j, yield, s0, given(crit_stretch_in[i][j]) ? "s0" : "G0 or the two types' values");
  if (yield >= s0) yield = unbounded;

  // alpha: given, else the mean of the two types' (0 where a type gives none).
  auto type_alpha = [&](int t) { return given(alpha_in[t][t]) ? alpha_in[t][t] : 0.0; };
  const double a = given(alpha_in[i][j]) ? alpha_in[i][j] : 0.5 * (type_alpha(i) + type_alpha(j));
  alpha[i][j] = alpha[j][i] = a;

  const double c = laws::micromodulus(youngs, horizon);
  // A modulus near the largest double overflows c = 12 E / (pi delta^4) (or the bond forces built
  // from it): every force would be inf or NaN from the first step.
  if (!std::isfinite(c) || !std::isfinite(c * horizon * horizon * horizon * horizon))
    error->all(FLERR, "pair_coeff (pdem/pmb) {} {}: E = {} Pa with horizon {} m gives the micromodulus "
                      "12 E / (pi delta^4) = {}, which is not a finite number: E is out of range", i, j, youngs,
               horizon, c);
  if (std::isnan(s0))
    error->all(FLERR, "pair_coeff (pdem/pmb) {} {}: the critical stretch from G0 and E is not a number (E = {} Pa)",
               i, j, youngs);
  micromodulus[i][j] = micromodulus[j][i] = c;
  crit_stretch[i][j] = crit_stretch[j][i] = s0;
  yield_stretch[i][j] = yield_stretch[j][i] = yield;
}

double PairPMB::init_one(int i, int j)
{
  if (setflag[i][j] == 0 && !(setflag[i][i] && setflag[j][j]))
    error->all(FLERR, "All pair coeffs are not set (pdem/pmb types {} and {})", i, j);
  derive_pair(i, j);
  // No neighbor-list cutoff: bonds are looped from the families, not from a neighbor list.
  return 0.0;
}

void PairPMB::init_style()
{
  check_bonded_setup();
  if (mixed_precision && !atom->x0)
    error->all(FLERR, "pair_style pdem/pmb: keyword precision mixed needs reference positions x0: use "
                      "'atom_style peri' or 'atom_style hybrid sphere peri'");

  RowIsa asked = RowIsa::portable;
  if (const char *name = std::getenv("PDEM_ROWS_ISA"))
    if (!row_isa_named(name, asked) && comm->me == 0)
      error->warning(FLERR, "pair_style pdem/pmb: environment variable PDEM_ROWS_ISA={} is not portable, avx2 or "
                            "avx512; ignored (row loop {})",
                     name, row_isa_name(best_row_isa()));

  any_plastic = false;
  any_alpha = false;
  max_crit_stretch = 0.0;
  warned_far_from_shift = false;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++)
      if (setflag[i][j] || (setflag[i][i] && setflag[j][j])) {
        derive_pair(i, j);
        any_plastic |= std::isfinite(yield_stretch[i][j]);
        any_alpha |= alpha[i][j] > 0.0;
        max_crit_stretch = std::max(max_crit_stretch, crit_stretch[i][j]);
      }

  find_bond_storage();
  // The law's state in the family storage: the permanent set of plastic bonds, and alpha's raise.
  plastic_column = any_plastic ? bonds->bond_column("plastic_set", 0.0) : -1;
  raise_column = any_alpha ? bonds->point_column("raise_used", HUGE_VAL) : -1;
  if (mixed_precision && any_plastic && comm->me == 0)
    error->warning(FLERR, "pair_style pdem/pmb: precision mixed has no effect with plastic bonds (yield): with "
                          "them no bond is evaluated in lattice rows");
  bonds->listed_state_saver = [this](bool run_end) {
    save_plastic_sets();
    // alpha: where the points were at the run's last evaluation (x does not change after it), for
    // raises_for_setup() of the next run.
    if (run_end && any_alpha) {
      last_eval_tags.assign(atom->tag, atom->tag + atom->nlocal);
      last_eval_x.assign(atom->x[0], atom->x[0] + 3 * atom->nlocal);
    }
  };
  set_ghost_cutoff();
}

// TALLY: what the step asks for besides forces.
//   none       forces only
//   global     total energy (per bond: 1/2 k xi s^2) and global virial; the virial of bonds with two
//              local ends is taken from sum_i x_i (x) f_i over local atoms afterwards, so the bond
//              loop pays only for the bonds to ghosts
//   per_atom   exact per-bond tallies into eatom/vatom (and the globals)
enum class Tally { none, global, per_atom };

// ALPHA: the critical stretch of a bond rises with the compression of its ends' families
// (Silling & Askari 2005, s0 = s00 - alpha s_min; stock peri/pmb's alpha): each point keeps its
// raise r_i = max over its intact bonds of (-alpha_ij s_ij) = -alpha s_min in atom style peri's s0
// (communicated to ghosts every step, written to restarts), and a bond breaks when
// s > s0_ij + min(r_i, r_j) of the previous step. With one material this is stock's rule; keeping
// each bond's own s0_ij preserves weak interfaces.
template <int TALLY, bool PLASTIC, bool ALPHA, bool ROWS> void PairPMB::eval()
{
  constexpr bool ENERGY = TALLY != int(Tally::none);
  constexpr bool PER_ATOM = TALLY == int(Tally::per_atom);
  // x and f are contiguous nmax x 3 blocks: index them flat to save a pointer load per access.
  const double *const x = atom->x[0];
  double *const f = atom->f[0];
  const int nlocal = atom->nlocal;
  const int *type = atom->type;
  double *const listed_set = listed_plastic_set.data();
  ListedBond *list = bond_list.data();
  const bool want_virial = vflag_either;
  const bool per_atom_energy = eflag_atom, per_atom_virial = vflag_atom;

  // Tallies live in locals: members would be reloaded after every store through f.
  double energy_sum = 0.0, vghost[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  // The list alone tallies its virial from the force change of each atom (cheaper than per bond for
  // millions of bonds); rows tally theirs, and the few bonds left to the list with them, per bond.
  constexpr bool VIRIAL_PER_BOND = ROWS;
  if (TALLY == int(Tally::global) && want_virial && !VIRIAL_PER_BOND) force_before.assign(f, f + 3 * nlocal);
  double *const point_raise = atom->s0;    // alpha: each point's critical-stretch raise, kept in atom style peri's s0
  if (ALPHA) {
    raise_next.assign(nlocal, -HUGE_VAL);
    double *raise_used = bonds->point_values(raise_column);
    for (int i = 0; i < nlocal; i++) raise_used[i] = point_raise[i];
  }
  if (PLASTIC) plastic_sets_unsaved = true;

  if (ROWS) {
    profile::Scope timer(profile::pmb_rows);
    energy_sum += eval_rows(TALLY != int(Tally::none) && eflag_global, want_virial ? vghost : nullptr);
  }
  profile::Scope list_timer(profile::pmb_list);    // to the end: the bonds outside rows
  const int *const first = ROWS ? rest_first.data() : first_bond.data();
  const int *const rest = rest_bonds.data();
  if (ROWS && rest_copies_stale) copy_rest_bonds();
  ListedBond *const walk = ROWS ? rest_copies.data() : list;
  // A point's bonds in two passes: their geometry first (partner loads and square roots, no
  // branches, so that the CPU overlaps them across bonds), then the bond law. In one pass the
  // loop waited on each bond's load and square root in turn (doc/performance.md section 11).
  const int widest = bonds->max_partners;    // a point lists at most its family
  bond_geometry.resize(5 * static_cast<size_t>(widest));
  double *const gdx = bond_geometry.data(), *const gdy = gdx + widest, *const gdz = gdy + widest,
                *const gr = gdz + widest, *const gs = gr + widest;

  for (int i = 0; i < nlocal; i++) {
    const int end = first[i + 1];
    if (first[i] == end) continue;
    const double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2];
    const ListedBond *const own = walk + first[i];
    const int nown = end - first[i];
    for (int g = 0; g < nown; g++) {
      const int j = own[g].j;
      const double dx = x[3 * j] - xi, dy = x[3 * j + 1] - yi, dz = x[3 * j + 2] - zi;
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      gdx[g] = dx, gdy[g] = dy, gdz[g] = dz, gr[g] = r;
      gs[g] = laws::stretch_from_inverse(r, own[g].inv_ref_length);
    }
    double fxi = 0.0, fyi = 0.0, fzi = 0.0;
    // i's next raise in a register: the stores to raise_next[j] (j != i) would otherwise reload it.
    double raise_next_i = ALPHA ? raise_next[i] : 0.0;
    for (int q = first[i]; q < end; q++) {
      const int b = ROWS ? rest[q] : q;
      ListedBond &bond = walk[q];
      const int j = bond.j, g = q - first[i];
      const double dx = gdx[g], dy = gdy[g], dz = gdz[g], r = gr[g], s = gs[g];
      if (ALPHA) {
        if (bond.stiffness_length == 0.0) continue;    // broken
        const double raise = laws::compression_raise(alpha[type[i]][type[j]], s);
        raise_next_i = std::max(raise_next_i, raise);
        if (bond.slot_j != ghost_slot) raise_next[j] = std::max(raise_next[j], raise);
        if (laws::bond_breaks(s, laws::raised_limit(bond.crit_stretch, point_raise[i], point_raise[j]))) {
          break_bond(i, list[b]);
          if (ROWS) bond = list[b];
          continue;
        }
      } else if (laws::bond_breaks(s, bond.crit_stretch)) {
        if (bond.stiffness_length != 0.0) {
          break_bond(i, list[b]);
          if (ROWS) bond = list[b];
        }
        continue;
      }
      double s_el = s;
      if (PLASTIC) {
        const double yield = yield_stretch[type[i]][type[j]];
        s_el = laws::elastic_stretch_with_yield(s, yield, listed_set[b]);
      }
      // Force on i per unit of (x_j - x_i).
      const double fr = laws::bond_force_per_length(bond.stiffness_length * bond.inv_ref_length, s_el, r);
      fxi += fr * dx;
      fyi += fr * dy;
      fzi += fr * dz;
      const bool local_pair = bond.slot_j != ghost_slot;
      if (local_pair) {
        f[3 * j] -= fr * dx;
        f[3 * j + 1] -= fr * dy;
        f[3 * j + 2] -= fr * dz;
      }
      if (ENERGY) {
        // A ghost-listed bond is also evaluated by the partner's rank: each tallies half.
        const double share = local_pair ? 1.0 : 0.5;
        const double w = laws::bond_energy(bond.stiffness_length, s_el);
        energy_sum += share * w;
        if (PER_ATOM && per_atom_energy) {
          eatom[i] += 0.5 * w;
          if (local_pair) eatom[j] += 0.5 * w;
        }
        if ((PER_ATOM || VIRIAL_PER_BOND) && want_virial) {
          // -(x_j - x_i) (x) f_b, halved for a bond whose partner's rank tallies the other half.
          const double v[6] = {-fr * dx * dx, -fr * dy * dy, -fr * dz * dz,
                               -fr * dx * dy, -fr * dx * dz, -fr * dy * dz};
          for (int k = 0; k < 6; k++) vghost[k] += share * v[k];
          if (PER_ATOM && per_atom_virial) {
            for (int k = 0; k < 6; k++) vatom[i][k] += 0.5 * v[k];
            if (local_pair)
              for (int k = 0; k < 6; k++) vatom[j][k] += 0.5 * v[k];
          }
        } else if (!local_pair && want_virial) {
          // Correction of the f.r sum for a bond whose force acts on i only: -1/2 (x_i + x_j) (x) f_b.
          const double fb[3] = {fr * dx, fr * dy, fr * dz};
          const double xs[3] = {xi + x[3 * j], yi + x[3 * j + 1], zi + x[3 * j + 2]};
          add_outer_product(vghost, xs, fb, -0.5);
        }
      }
    }
    f[3 * i] += fxi;
    f[3 * i + 1] += fyi;
    f[3 * i + 2] += fzi;
    if (ALPHA) raise_next[i] = raise_next_i;
  }
  // A point without intact bonds keeps no limit (nothing is left to break).
  if (ALPHA) {
    for (int i = 0; i < nlocal; i++) point_raise[i] = raise_next[i] > -HUGE_VAL ? raise_next[i] : HUGE_VAL;
  }
  if (!ENERGY) return;
  if (eflag_global) eng_vdwl += energy_sum;
  if (vflag_global) {
    for (int k = 0; k < 6; k++) virial[k] += vghost[k];
    if (!PER_ATOM && !VIRIAL_PER_BOND) {
      // Bond forces on local atoms: f now minus f before this style.
      for (int i = 0; i < nlocal; i++) {
        const double *xi = &x[3 * i];
        const double df[3] = {f[3 * i] - force_before[3 * i], f[3 * i + 1] - force_before[3 * i + 1],
                              f[3 * i + 2] - force_before[3 * i + 2]};
        add_outer_product(virial, xi, df);
      }
    }
  }
}

// The evaluation that sets up a run repeats the last one when nothing moved since (a run that
// follows another, or one read from a restart file written mid-run): its breaking test then takes,
// per point, the larger of the raise that evaluation used and the one it computed, so that it
// breaks nothing the last evaluation kept (a lower raise could) and the run continues as if
// unbroken. Points moved since (displace_atoms, set) take the computed raise, as a step does.
// Collective (forward communication to ghosts).
void PairPMB::raises_for_setup()
{
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  const tagint *tag = atom->tag;
  const double *x = atom->x[0];
  double *point_raise = atom->s0;    // as in eval()
  std::vector<int> by_tag(last_eval_tags.size());
  std::iota(by_tag.begin(), by_tag.end(), 0);
  std::sort(by_tag.begin(), by_tag.end(), [&](int a, int b) { return last_eval_tags[a] < last_eval_tags[b]; });
  auto unmoved = [&](int i) {
    if (bonds->restored) return true;
    const auto it = std::lower_bound(by_tag.begin(), by_tag.end(), tag[i],
                                     [&](int k, tagint t) { return last_eval_tags[k] < t; });
    if (it == by_tag.end() || last_eval_tags[*it] != tag[i]) return false;
    return std::equal(x + 3 * i, x + 3 * i + 3, last_eval_x.begin() + 3 * *it);
  };
  setup_raise.assign(point_raise, point_raise + nall);
  for (int i = 0; i < nlocal; i++)
    if (unmoved(i)) setup_raise[i] = std::max(point_raise[i], bonds->point_values(raise_column)[i]);
  comm_forward = 1;
  forward_values = &setup_raise;
  comm->forward_comm(this);
  std::copy(setup_raise.begin(), setup_raise.begin() + nall, point_raise);
  bonds->restored = false;
}

void PairPMB::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  if (!bonds || !bonds->built)
    error->all(FLERR, "Pair pdem/pmb: bond families are missing (the storage fix {} was removed)", FixBonds::fix_id);
  update_bond_list();

  if (update->setupflag && update->whichflag == 1) warn_if_step_unstable();    // a run, not minimize
  if (any_alpha && update->setupflag) raises_for_setup();
  pvector[0] = rows_active ? static_cast<double>(row_bonds.nbonds) : 0.0;
  pvector[1] = mixed_precision ? pvector[0] : 0.0;

  const bool per_atom = eflag_atom || vflag_atom, energy = per_atom || eflag_either || vflag_either;
  // Rows hold elastic bonds only (rows_active); per-atom tallies use the list.
  const bool rows = rows_active && !per_atom;
  with_flags([this](auto with_energy, auto with_per_atom, auto plastic, auto alpha_raise, auto in_rows) {
    constexpr int tally = with_per_atom() ? int(Tally::per_atom) : with_energy() ? int(Tally::global) : int(Tally::none);
    // Combinations never selected (per-atom tallies imply energy; rows imply neither plastic bonds
    // nor per-atom tallies) are not compiled.
    if constexpr ((with_per_atom() && !with_energy()) || (in_rows() && (plastic() || with_per_atom()))) return;
    else eval<tally, plastic(), alpha_raise(), in_rows()>();
  }, energy, per_atom, any_plastic, any_alpha, rows);
  if (!rows) rest_copies_stale = true;    // bonds may have broken in the list only
}

// The bond loop of eval() without its side effects: forces as the next evaluation at these positions
// would give them (plastic sets are read, not advanced; bonds past s0 still count until broken).
void PairPMB::for_each_intact_bond(const std::function<void(const BondView &)> &visit) const
{
  if (!bonds || !bonds->built || list_stale) return;
  double **x = atom->x;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const double *vfrac = atom->vfrac;
  for (int i = 0; i < nlocal; i++)
    for (int b = first_bond[i]; b < first_bond[i + 1]; b++) {
      const ListedBond &bond = bond_list[b];
      if (bond.stiffness_length == 0.0) continue;
      const int j = bond.j;
      const double d[3] = {x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]};
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      double s = laws::stretch_from_inverse(r, bond.inv_ref_length);
      if (any_plastic) {
        double set = listed_plastic_set[b];
        s = laws::elastic_stretch_with_yield(s, yield_stretch[type[i]][type[j]], set);
      }
      BondView view;
      view.i = i;
      view.j = j;
      view.acts_on_j = bond.slot_j != ghost_slot;
      view.slot_i = bond.slot_i;
      view.ref_length = 1.0 / bond.inv_ref_length;
      const double beta = partial_volume_of(i, j, view.ref_length);
      view.weight_for_i = beta * vfrac[j];
      view.weight_for_j = beta * vfrac[i];
      view.force_per_length = laws::bond_force_per_length(bond.stiffness_length * bond.inv_ref_length, s, r);
      visit(view);
    }
}

namespace {
// Version 1: the horizon, three flags, then per type its density and per type pair (I <= J) its
// setflag and, if set, E s0 G0 yield alpha as given (NaN = not given).
constexpr std::int32_t restart_layout = restart_layout_tag(1, 1);
}    // namespace

void PairPMB::write_restart_settings(FILE *fp)
{
  write_restart_layout(fp, restart_layout);
  fwrite(&horizon, sizeof(double), 1, fp);
  // precision shares lattice_rows' word (bit 1).
  int flags[3] = {partial_volume ? 1 : 0, surface_correction ? 1 : 0, (lattice_rows ? 1 : 0) | (mixed_precision ? 2 : 0)};
  fwrite(flags, sizeof(int), 3, fp);
}

void PairPMB::read_restart_settings(FILE *fp)
{
  read_restart_layout(lmp, fp, restart_layout, "pdem/pmb");
  int flags[3] = {1, 0, 1};
  read_on_rank0_and_share(lmp, fp, &horizon, 1);
  read_on_rank0_and_share(lmp, fp, flags, 3);
  partial_volume = flags[0] != 0;
  surface_correction = flags[1] != 0;
  lattice_rows = (flags[2] & 1) != 0;
  mixed_precision = (flags[2] & 2) != 0;
}

void PairPMB::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++) fwrite(&density[i], sizeof(double), 1, fp);
  write_type_pairs<5>(fp, atom->ntypes, setflag, [this](int i, int j) {
    return std::array<double, 5>{youngs_in[i][j], crit_stretch_in[i][j], fracture_energy_in[i][j], yield_in[i][j],
                                 alpha_in[i][j]};
  });
}

void PairPMB::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  for (int i = 1; i <= atom->ntypes; i++) read_on_rank0_and_share(lmp, fp, &density[i], 1);
  read_type_pairs<5>(lmp, fp, atom->ntypes, setflag, [this](int i, int j, const double *values) {
    youngs_in[i][j] = values[0];
    crit_stretch_in[i][j] = values[1];
    fracture_energy_in[i][j] = values[2];
    yield_in[i][j] = values[3];
    alpha_in[i][j] = values[4];
  });
}

double PairPMB::memory_usage() { return Pair::memory_usage() + bond_list_bytes(); }

// The list (BondedPair's) with the lattice rows, plastic sets and the rest loop's copies.
double PairPMB::bond_list_bytes() const
{
  const auto bytes = [](const auto &v) { return static_cast<double>(v.capacity() * sizeof(v[0])); };
  return BondedPair::bond_list_bytes() + bytes(listed_plastic_set) + bytes(row_bonds.rows) +
      bytes(row_bonds.offsets) + bytes(row_bonds.intact) + bytes(row_slot_settled) + bytes(row_point) +
      bytes(row_number) + bytes(row_of_point) + bytes(rest_first) + bytes(rest_bonds) + bytes(rest_copies) +
      bytes(row_coords) + bytes(row_forces) + bytes(row_anchor) + bytes(row_coords_mixed) + bytes(row_forces_mixed);
}

// BondedPair's hooks.

void PairPMB::before_compile()
{
  // Plastic sets not yet saved must belong to these very atoms (FixBonds saves them before atoms move).
  save_plastic_sets();
  listed_plastic_set.clear();
}

// A bond's constants from its two ends (the force loop's, and the row compile's for broken ones).
void PairPMB::set_bond_constants(int i, int p, int j, ListedBond &bond)
{
  const double *vfrac = atom->vfrac;
  const int *type = atom->type;
  const double r0 = bonds->ref_length[i][p];
  bond.inv_ref_length = 1.0 / r0;
  bond.stiffness_length = micromodulus[type[i]][type[j]] * listed_partial_volume(i, j, r0) * vfrac[i] * vfrac[j] * r0;
  if (surface_correction) bond.stiffness_length *= 0.5 * (surface_factor[i] + surface_factor[j]);
  bond.crit_stretch = crit_stretch[type[i]][type[j]];
}

void PairPMB::bond_listed(int, int i, int p, int)
{
  if (any_plastic) listed_plastic_set.push_back(bonds->bond_values(plastic_column)[i][p]);
}

void PairPMB::list_updated(bool recompiled)
{
  if (!recompiled) rest_copies_stale = true;    // ghost partners re-resolved in the list
  if (mixed_precision) recentre_rows();    // after: points that lost their last partners count as broken
}

std::string PairPMB::build_note() const
{
  return lattice_rows ? fmt::format("; lattice-row loop {}", row_isa_name(best_row_isa())) : "";
}

void PairPMB::bond_broke(int i, int j, bool local_pair)
{
  if (rows_active && local_pair) clear_row_bond(i, j);
}

// Writes the listed plastic sets back to the family storage of both ends. Points are found by ID:
// fixes acting before this save in the same pre-exchange (fix deposit, fix evaporate) may have
// inserted, deleted or moved local atoms. A point no longer here took its storage with it.
void PairPMB::save_plastic_sets()
{
  if (!plastic_sets_unsaved) return;
  plastic_sets_unsaved = false;
  const int nlocal = atom->nlocal, nlisted = static_cast<int>(listed_tags.size());
  const tagint *tag = atom->tag;
  std::vector<int> now(nlisted);
  bool moved = false;
  for (int k = 0; k < nlisted; k++) {
    now[k] = (k < nlocal && tag[k] == listed_tags[k]) ? k : -1;
    moved |= now[k] < 0;
  }
  if (moved) {
    std::unordered_map<tagint, int> where;
    for (int m = 0; m < nlocal; m++) where[tag[m]] = m;
    for (int k = 0; k < nlisted; k++)
      if (now[k] < 0) {
        const auto it = where.find(listed_tags[k]);
        if (it != where.end()) now[k] = it->second;
      }
  }
  double **plastic_set = bonds->bond_values(plastic_column);
  for (int i = 0; i < nlisted; i++)
    for (int b = first_bond[i]; b < first_bond[i + 1]; b++) {
      const ListedBond &bond = bond_list[b];
      if (now[i] >= 0) plastic_set[now[i]][bond.slot_i] = listed_plastic_set[b];
      if (bond.slot_j != ghost_slot && now[bond.j] >= 0) plastic_set[now[bond.j]][bond.slot_j] = listed_plastic_set[b];
    }
}

}    // namespace PDEM
