#include "pd/pair_pdem_pmb.h"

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
constexpr double not_given = std::numeric_limits<double>::quiet_NaN();
constexpr double unbounded = std::numeric_limits<double>::infinity();
bool given(double v) { return !std::isnan(v); }
// Masses and volumes come from decks with a handful of digits; tolerate that, not a factor.
constexpr double mass_tolerance = 1.0e-6;
}    // namespace

PairPMB::PairPMB(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 0;
  restartinfo = 1;
  one_coeff = 0;
  manybody_flag = 1;              // a bond's force is not a function of the pair distance alone
  no_virial_fdotr_compute = 1;    // ghost forces are not used, so f.r over ghosts is wrong
  centroidstressflag = CENTROID_SAME;
  // compute pair pdem/pmb: c_ID[1] = bonds evaluated in lattice rows (summed over ranks).
  nextra = 2;    // compute pair: bonds in lattice rows, and of those the ones in single precision
  pvector = new double[nextra];
  pvector[0] = pvector[1] = 0.0;
  register_model(lmp);    // a second bonded style is refused in init_style()
}

PairPMB::~PairPMB()
{
  delete[] pvector;
  // The bond storage outlives this style (it keeps the families for a later pair style).
  if (auto *storage = FixBonds::find(modify))
    storage->listed_state_saver = nullptr;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(density);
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
  // The storage fix may already be gone (plugin unload, `unfix`); never touch a stale pointer.
  if (modify && modify->get_fix_by_id(FixBonds::fix_id)) modify->delete_fix(FixBonds::fix_id);
}

void PairPMB::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  memory->create(density, n, "pair:density");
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
    density[i] = not_given;
    for (int j = 0; j < n; j++) {
      setflag[i][j] = 0;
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
  if (narg < 1)
    error->all(FLERR, "Illegal pair_style pdem/pmb command: expected 'pair_style pdem/pmb <horizon> "
                      "[partial_volume yes|no] [surface_correction yes|no] [lattice_rows yes|no] [precision double|mixed]'");
  horizon = utils::is_double(arg[0]) ? text_to_double(arg[0]) : 0.0;
  if (!(std::isfinite(horizon) && horizon > 0.0))
    error->all(FLERR, "pair_style pdem/pmb: the horizon (first argument) must be a positive length, got '{}'",
               arg[0]);
  partial_volume = true;
  surface_correction = false;
  lattice_rows = true;
  mixed_precision = false;
  for (int iarg = 1; iarg < narg; iarg += 2) {
    if (strcmp(arg[iarg], "partial_volume") == 0)
      partial_volume = args.yes_no(narg, arg, iarg);
    else if (strcmp(arg[iarg], "surface_correction") == 0)
      surface_correction = args.yes_no(narg, arg, iarg);
    else if (strcmp(arg[iarg], "lattice_rows") == 0)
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

  bool covers_diagonal = false;
  for (int i = ilo; i <= ihi; i++)
    for (int j = std::max(jlo, i); j <= jhi; j++) covers_diagonal |= (i == j);
  if (given(rho) && !covers_diagonal)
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

double PairPMB::lattice_spacing_max() const
{
  double local = 0.0;
  const int *type = atom->type;
  for (int i = 0; i < atom->nlocal; i++)
    if (setflag[type[i]][type[i]] && atom->vfrac[i] > 0.0) local = std::max(local, std::cbrt(atom->vfrac[i]));
  double global = 0.0;
  MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_MAX, world);
  return global;
}

void PairPMB::init_style()
{
  if (!atom->rmass_flag || !atom->vfrac_flag)
    error->all(FLERR, "Pair style pdem/pmb needs per-atom mass and volume: use 'atom_style peri' or "
                      "'atom_style hybrid sphere peri'");
  if (atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "Pair style pdem/pmb needs an atom map: add 'atom_modify map array' before the box is "
                      "created");

  if (mixed_precision && !atom->x0)
    error->all(FLERR, "pair_style pdem/pmb: keyword precision mixed needs reference positions x0: use "
                      "'atom_style peri' or 'atom_style hybrid sphere peri'");

  RowIsa asked = RowIsa::portable;
  if (const char *name = std::getenv("PDEM_ROWS_ISA"))
    if (!row_isa_named(name, asked) && comm->me == 0)
      error->warning(FLERR, "pair_style pdem/pmb: environment variable PDEM_ROWS_ISA={} is not portable, avx2 or "
                            "avx512; ignored (row loop {})",
                     name, row_isa_name(best_row_isa()));

  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Pair style pdem/pmb does not support run_style respa: use run_style verlet");
  if (domain->dimension != 3)
    error->all(FLERR, "Pair style pdem/pmb is three-dimensional (micromodulus 12 E / (pi delta^4), families "
                      "in a sphere): 'dimension 2' is not supported");
  // A second bonded style (two sub-styles of one hybrid) would share the one bond storage fix.
  if (BondedModel *model = register_model(lmp); model != this)
    error->all(FLERR, "Pair style pdem/pmb may be used once per simulation, and not beside another bonded PD "
                      "style ({}): give all PD types to one sub-style (an interface between types I J is a "
                      "pair_coeff I J line)", model->style_name());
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

  bonds = FixBonds::find(modify);
  if (!bonds && families_built)
    error->all(FLERR, "Pair pdem/pmb: its bond storage fix {} was deleted (unfix or plugin unload); the bond "
                      "families and their broken bonds are lost and cannot be rebuilt. Define the pair style "
                      "anew to start from the current configuration", FixBonds::fix_id);
  if (!bonds) bonds = dynamic_cast<FixBonds *>(modify->add_fix(std::string(FixBonds::fix_id) + " all PDEM/BONDS"));
  if (!bonds) error->all(FLERR, "Pair style pdem/pmb could not create its bond storage fix {}", FixBonds::fix_id);
  if (any_plastic && !bonds->has_plastic_set) bonds->set_width(bonds->max_partners, true);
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

  // Ghosts must reach every partner of a local point until the next reneighbouring: the longest
  // intact bond plus the skin (each of two atoms may move skin/2 before a rebuild is forced).
  const double family_reach = horizon + (partial_volume ? 0.5 * lattice_spacing_max() : 0.0);
  const double ghost_cut = family_reach * (1.0 + max_crit_stretch) + neighbor->skin;
  if (comm->cutghostuser < ghost_cut) {
    comm->cutghostuser = ghost_cut;
    if (comm->me == 0)
      utils::logmesg(lmp, "pair pdem/pmb: ghost cutoff set to {:.6g} (horizon {:.6g} + bond reach + skin)\n",
                     ghost_cut, horizon);
  }
}

void PairPMB::setup()
{
  check_masses();
  if (!bonds->built) build_families();
  families_built = true;
  list_stale = true;
  nbroken = 0;
}

void PairPMB::check_masses()
{
  const int *type = atom->type;
  const double *rmass = atom->rmass, *vfrac = atom->vfrac;
  for (int i = 0; i < atom->nlocal; i++) {
    const int t = type[i];
    if (!setflag[t][t]) continue;
    if (!(vfrac[i] > 0.0))
      error->one(FLERR, "Pair pdem/pmb: atom {} of type {} has volume {}; set PD point volumes with "
                        "'set type {} volume <V>'", atom->tag[i], t, vfrac[i], t);
    const double expected = density[t] * vfrac[i];
    if (std::fabs(rmass[i] - expected) > mass_tolerance * expected)
      error->one(FLERR, "Pair pdem/pmb: atom {} of type {} has mass {} but rho*volume = {}*{} = {}; PD points "
                        "carry real masses: use 'set type {} mass {}' (set density would give a sphere's mass)",
                 atom->tag[i], t, rmass[i], density[t], vfrac[i], expected, t, expected);
  }
}

// Families from the reference (current) configuration, once: every PD point j within the
// horizon (plus half a cell with partial volumes) of a local PD point i, via a cell list over
// local and ghost atoms. Partners are sorted by atom ID so a bond's mirror is found by bisection.
void PairPMB::build_families()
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
              error->one(FLERR, "Pair pdem/pmb: PD points {} and {} coincide", tag[i], tag[j]);
            const double spacing = 0.5 * (dx_i + spacing_of[j]);
            const double beta = partial_volume ? laws::partial_volume_factor(r, horizon, spacing)
                                               : (r <= horizon ? 1.0 : 0.0);
            if (beta <= 0.0) continue;
            if (tag[j] == tag[i])
              error->one(FLERR, "Pair pdem/pmb: atom {} is in its own horizon through a periodic image; "
                                "the periodic box must be longer than twice the horizon", tag[i]);
            fam.emplace_back(tag[j], r);
            family_volume_here[i] += beta * vfrac[j];
          }
    std::sort(fam.begin(), fam.end());
    for (size_t p = 1; p < fam.size(); p++)
      if (fam[p].first == fam[p - 1].first)
        error->one(FLERR, "Pair pdem/pmb: atom {} meets atom {} twice through periodic images; the periodic "
                          "box must be longer than twice the horizon", tag[i], fam[p].first);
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
    error->warning(FLERR, "pair pdem/pmb: {} of {} PD points have no bond within the horizon {:.6g} (largest "
                          "spacing V^(1/3) = {:.6g}): they move as free particles. Is the horizon below the "
                          "spacing, or are they isolated?", lonely, pd_points, horizon, dx_max);
  if (width >= ghost_slot)
    error->all(FLERR, "Pair pdem/pmb: a family of {} bonds is too large (horizon / spacing too big)", width);
  bonds->set_width(std::max(width, 1), any_plastic);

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
      if (bonds->has_plastic_set) bonds->plastic_set[i][p] = 0.0;
    }
  }
  for (int i = 0; i < nlocal; i++) bonds->family_volume[i] = family_volume_here[i];
  bonds->built = true;
  if (surface_correction) exchange_surface_factors();
  compile_bond_list();

  bigint nb_local = 0, nb = 0;
  for (int i = 0; i < nlocal; i++) nb_local += bonds->npartner[i];
  MPI_Allreduce(&nb_local, &nb, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  // Memory the bonds take: family storage of the local points (both ends) plus the force loop's list.
  double bytes_local = bonds->bytes_for_points(nlocal) + bond_list_bytes(), bytes = 0.0;
  MPI_Allreduce(&bytes_local, &bytes, 1, MPI_DOUBLE, MPI_SUM, world);
  if (comm->me == 0)
    utils::logmesg(lmp, "pair pdem/pmb: built {} bonds ({} per point at most), horizon {:.6g}; bond memory "
                        "{:.1f} MiB = {:.1f} bytes per bond{}\n",
                   nb / 2, width, horizon, bytes / 1048576.0, nb > 0 ? bytes / (0.5 * nb) : 0.0,
                   lattice_rows ? fmt::format("; lattice-row loop {}", row_isa_name(best_row_isa())) : "");
}

// Flat list of the intact bonds, grouped by local atom i. A bond between two local points is
// listed once (from its lower local index) and acts on both; a bond to a ghost is listed by each
// rank that owns one end, and acts on the local end only, so no reverse communication is needed.
void PairPMB::compile_bond_list()
{
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  const int *type = atom->type;
  const tagint *tag = atom->tag;
  const double *vfrac = atom->vfrac;
  std::vector<double> spacing;
  if (partial_volume) {
    spacing.resize(nall);
    for (int i = 0; i < nall; i++) spacing[i] = std::cbrt(vfrac[i]);
  }

  if (surface_correction && surface_factor.size() < static_cast<size_t>(nall))
    error->one(FLERR, "Pair pdem/pmb: surface correction factors are missing for ghost atoms");

  // Plastic sets not yet saved must belong to these very atoms (FixBonds saves them before atoms move).
  save_plastic_sets();
  bond_list.clear();
  listed_plastic_set.clear();
  unresolved_partners.clear();
  ghost_listed.clear();
  first_bond.assign(nlocal + 1, 0);
  // A bond's constants from its two ends (the force loop's, and the row compile's for broken ones).
  auto set_constants = [&](int i, int p, int j, ListedBond &bond) {
    const double r0 = bonds->ref_length[i][p];
    const double beta = partial_volume ? laws::partial_volume_factor(r0, horizon, 0.5 * (spacing[i] + spacing[j]))
                                       : 1.0;
    bond.inv_ref_length = 1.0 / r0;
    bond.stiffness_length = micromodulus[type[i]][type[j]] * beta * vfrac[i] * vfrac[j] * r0;
    if (surface_correction) bond.stiffness_length *= 0.5 * (surface_factor[i] + surface_factor[j]);
    bond.crit_stretch = crit_stretch[type[i]][type[j]];
  };
  // Bonds broken before this compile between two local points, with their constants: the row
  // compile takes them as slots that stay empty, so that damage does not cut the lattice rows
  // into pieces too short to keep (the bonds left intact around them would fall to the list).
  std::vector<std::pair<int, ListedBond>> broken_local;
  const bool rows_wanted = lattice_rows && !any_plastic;
  for (int i = 0; i < nlocal; i++) {
    first_bond[i] = static_cast<int>(bond_list.size());
    const int n = bonds->npartner[i];
    if (n > 0 && bonds->owner[i] != tag[i])
      error->one(FLERR, "Pair pdem/pmb: atom IDs changed after the bond families were built (atom {} was atom "
                        "{}); families name their partners by ID: delete PD points with 'delete_atoms ... "
                        "compress no' and do not use 'reset_atoms id'", tag[i], bonds->owner[i]);
    for (int p = 0; p < n; p++) {
      const bool was_broken = bonds->broken[i][p];
      if (was_broken && !rows_wanted) continue;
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
          set_constants(i, p, j, bond);
          broken_local.emplace_back(i, bond);
        }
        continue;
      }
      ListedBond bond;
      bond.j = j;
      bond.slot_i = static_cast<std::uint16_t>(p);
      bond.slot_j = ghost_slot;    // for a local partner: set below
      if (j >= nlocal) ghost_listed.emplace_back(i, static_cast<int>(bond_list.size()));
      set_constants(i, p, j, bond);
      bond_list.push_back(bond);
      if (any_plastic) listed_plastic_set.push_back(bonds->plastic_set[i][p]);
    }
  }
  first_bond[nlocal] = static_cast<int>(bond_list.size());
  // Each local bond's slot in its partner's family. Families are sorted by partner ID and the
  // points that list a bond to j, taken in ID order, come in that order: a cursor per point walks
  // its family once (a binary search per bond was a third of this compile).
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
        error->one(FLERR, "Pair pdem/pmb: bond {}-{} is missing from the family of atom {}", tag[i], tag[j], tag[j]);
      bond.slot_j = static_cast<std::uint16_t>(c);
      cursor[j] = c + 1;
    }
  list_generation++;
  listed_tags.assign(tag, tag + nlocal);
  listed_images.assign(atom->image, atom->image + nlocal);
  list_stale = false;
  compile_rows(broken_local);
}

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
  if (!lattice_rows || any_plastic) return;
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
  // at every offset the row already has (5%: on the benchmark cylinder of tools/bench_pmb.py rows
  // then hold 96.9% of the bonds, with 2.5% holes; 10% and 20% cost more CPU per step). Along a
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
// (mixed), forces added back to atom->f, alpha's raises into s0_next.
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
    Real *raise = Z + n, *raise_next = raise + n;
    for (int k = 0; k < n; k++)
      raise[k] = saturated<Real>(atom->s0[row_point[k]]), raise_next[k] = -std::numeric_limits<Real>::infinity();
    points.raise = raise, points.raise_next = raise_next;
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
      v[0] += xi[0] * fk[0], v[1] += xi[1] * fk[1], v[2] += xi[2] * fk[2];
      v[3] += xi[0] * fk[1], v[4] += xi[0] * fk[2], v[5] += xi[1] * fk[2];
    }
    for (int c = 0; c < 6; c++) virial[c] += v[c];
  }
  if (row_bonds.any_alpha)
    for (int k = 0; k < n; k++)
      s0_next[row_point[k]] = std::max(s0_next[row_point[k]], static_cast<double>(points.raise_next[k]));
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

// The row bonds' forces and energy (and alpha's raises, into s0_next); bonds the row loop found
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

// After a reneighbouring that moved no local atom (same IDs in the same slots, no periodic
// wrap), only ghost indices changed: re-resolve those. Returns false if a full compile is needed.
bool PairPMB::refresh_ghost_partners()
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
  double **plastic_set = bonds->plastic_set;
  for (int i = 0; i < nlisted; i++)
    for (int b = first_bond[i]; b < first_bond[i + 1]; b++) {
      const ListedBond &bond = bond_list[b];
      if (now[i] >= 0) plastic_set[now[i]][bond.slot_i] = listed_plastic_set[b];
      if (bond.slot_j != ghost_slot && now[bond.j] >= 0) plastic_set[now[bond.j]][bond.slot_j] = listed_plastic_set[b];
    }
}

// atom->map() without reading past the map array: a deleted atom's ID may exceed its length.
int PairPMB::local_index_of(tagint tag) const
{
  if (atom->map_style == Atom::MAP_ARRAY && tag > atom->map_tag_max) return -1;
  return atom->map(tag);
}

// A partner that no rank's list could find after a reneighbouring is either deleted (fix
// evaporate, delete_atoms) or beyond the ghost cutoff. A deleted partner's bonds count as broken
// from now on (the point is gone, so is its share of the family); a partner that still exists is
// an error, as before. Collective: called on every rank whenever the list may have changed. Costs
// one integer reduction unless a partner is missing.
void PairPMB::resolve_missing_partners()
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
    error->all(FLERR, "Pair pdem/pmb: atom {} is an intact bond partner of a point on another rank but not "
                      "within its ghost cutoff {}; an intact bond has grown beyond it",
               exists, comm->cutghostuser);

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

double PairPMB::partial_volume_of(int i, int j, double ref_length) const
{
  if (!partial_volume) return 1.0;
  const double *vfrac = atom->vfrac;
  return laws::partial_volume_factor(ref_length, horizon, 0.5 * (std::cbrt(vfrac[i]) + std::cbrt(vfrac[j])));
}

void PairPMB::break_bond(int i, ListedBond &bond)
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
  // Count each bond once globally: by its local-local listing, or by the lower-ID end.
  if (bond.slot_j != ghost_slot || atom->tag[i] < atom->tag[j]) nbroken++;
  // Keep stable_time_step()'s bond sums current (when it has them for this list).
  if (cached_generation == list_generation) {
    const double k_over_xi = bond.stiffness_length * bond.inv_ref_length * bond.inv_ref_length;
    stiffness_sum[i] -= k_over_xi, intact_bonds[i]--;
    if (bond.slot_j != ghost_slot) stiffness_sum[j] -= k_over_xi, intact_bonds[j]--;
  }
  if (rows_active && bond.slot_j != ghost_slot) clear_row_bond(i, j);
  bond.stiffness_length = 0.0;
  bond.crit_stretch = unbounded;
  breaks_here++;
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
  double *const point_s0 = atom->s0;
  if (ALPHA) {
    s0_next.assign(nlocal, -HUGE_VAL);
    for (int i = 0; i < nlocal; i++) bonds->raise_used[i] = point_s0[i];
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
  // loop waited on each bond's load and square root in turn: 15 ns per bond against 2.8 in rows.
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
    // i's next raise in a register: the stores to s0_next[j] (j != i) would otherwise reload it.
    double raise_next_i = ALPHA ? s0_next[i] : 0.0;
    for (int q = first[i]; q < end; q++) {
      const int b = ROWS ? rest[q] : q;
      ListedBond &bond = walk[q];
      const int j = bond.j, g = q - first[i];
      const double dx = gdx[g], dy = gdy[g], dz = gdz[g], r = gr[g], s = gs[g];
      if (ALPHA) {
        if (bond.stiffness_length == 0.0) continue;    // broken
        const double raise = -alpha[type[i]][type[j]] * s;
        raise_next_i = std::max(raise_next_i, raise);
        if (bond.slot_j != ghost_slot) s0_next[j] = std::max(s0_next[j], raise);
        if (laws::bond_breaks(s, bond.crit_stretch + std::min(point_s0[i], point_s0[j]))) {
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
      const double fr = laws::bond_force(bond.stiffness_length * bond.inv_ref_length, s_el) / r;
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
        // 1/2 k s^2 xi, with k xi kept per bond so that no division is needed here.
        const double w = laws::bond_energy(bond.stiffness_length, s_el, 1.0);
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
          vghost[0] -= 0.5 * xs[0] * fb[0], vghost[1] -= 0.5 * xs[1] * fb[1], vghost[2] -= 0.5 * xs[2] * fb[2];
          vghost[3] -= 0.5 * xs[0] * fb[1], vghost[4] -= 0.5 * xs[0] * fb[2], vghost[5] -= 0.5 * xs[1] * fb[2];
        }
      }
    }
    f[3 * i] += fxi;
    f[3 * i + 1] += fyi;
    f[3 * i + 2] += fzi;
    if (ALPHA) s0_next[i] = raise_next_i;
  }
  // A point without intact bonds keeps no limit (nothing is left to break).
  if (ALPHA) {
    for (int i = 0; i < nlocal; i++) point_s0[i] = s0_next[i] > -HUGE_VAL ? s0_next[i] : HUGE_VAL;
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
        virial[0] += xi[0] * df[0], virial[1] += xi[1] * df[1], virial[2] += xi[2] * df[2];
        virial[3] += xi[0] * df[1], virial[4] += xi[0] * df[2], virial[5] += xi[1] * df[2];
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
  double *point_s0 = atom->s0;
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
  setup_raise.assign(point_s0, point_s0 + nall);
  for (int i = 0; i < nlocal; i++)
    if (unmoved(i)) setup_raise[i] = std::max(point_s0[i], bonds->raise_used[i]);
  comm_forward = 1;
  forward_values = &setup_raise;
  comm->forward_comm(this);
  std::copy(setup_raise.begin(), setup_raise.begin() + nall, point_s0);
  bonds->restored = false;
}

// Surface-correction factor of each local point from its initial family volume; ghosts receive
// their owners' by forward communication. Collective: called on every rank at the same steps.
void PairPMB::exchange_surface_factors()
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

void PairPMB::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  if (!bonds || !bonds->built)
    error->all(FLERR, "Pair pdem/pmb: bond families are missing (the storage fix {} was removed)", FixBonds::fix_id);
  if (surface_correction && (list_stale || neighbor->ago == 0)) exchange_surface_factors();
  const bool list_may_change = list_stale || neighbor->ago == 0;    // the same on every rank
  bool refreshed = false;
  if (!list_stale && neighbor->ago == 0) {
    profile::Scope timer(profile::pmb_ghosts);
    refreshed = refresh_ghost_partners();
  }
  if (list_may_change) {
    profile::Scope timer(profile::pmb_relist);
    if (!refreshed) compile_bond_list();
    else rest_copies_stale = true;    // ghost partners re-resolved in the list
    resolve_missing_partners();
    if (mixed_precision) recentre_rows();    // after: points that lost their last partners count as broken
    bonds->breaks_since_look.clear();    // local indices may have changed; contacts rebuild their list
  }

  if (any_alpha && update->setupflag) raises_for_setup();
  pvector[0] = rows_active ? static_cast<double>(row_bonds.nbonds) : 0.0;
  pvector[1] = mixed_precision ? pvector[0] : 0.0;

  const int tally = (eflag_atom || vflag_atom) ? int(Tally::per_atom)
      : (eflag_either || vflag_either)          ? int(Tally::global)
                                                : int(Tally::none);
  using Kernel = void (PairPMB::*)();
  static constexpr Kernel kernels[3][4] = {
      {&PairPMB::eval<int(Tally::none), false, false, false>, &PairPMB::eval<int(Tally::none), true, false, false>,
       &PairPMB::eval<int(Tally::none), false, true, false>, &PairPMB::eval<int(Tally::none), true, true, false>},
      {&PairPMB::eval<int(Tally::global), false, false, false>, &PairPMB::eval<int(Tally::global), true, false, false>,
       &PairPMB::eval<int(Tally::global), false, true, false>, &PairPMB::eval<int(Tally::global), true, true, false>},
      {&PairPMB::eval<int(Tally::per_atom), false, false, false>,
       &PairPMB::eval<int(Tally::per_atom), true, false, false>,
       &PairPMB::eval<int(Tally::per_atom), false, true, false>, &PairPMB::eval<int(Tally::per_atom), true, true, false>}};
  // Rows are compiled only for elastic bonds (rows_active); per-atom tallies use the list.
  static constexpr Kernel row_kernels[2][2] = {
      {&PairPMB::eval<int(Tally::none), false, false, true>, &PairPMB::eval<int(Tally::none), false, true, true>},
      {&PairPMB::eval<int(Tally::global), false, false, true>, &PairPMB::eval<int(Tally::global), false, true, true>}};
  if (rows_active && tally != int(Tally::per_atom)) (this->*row_kernels[tally][any_alpha ? 1 : 0])();
  else {
    (this->*kernels[tally][(any_plastic ? 1 : 0) + (any_alpha ? 2 : 0)])();
    rest_copies_stale = true;    // bonds may have broken in the list only
  }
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
      view.force_per_length = laws::bond_force(bond.stiffness_length * bond.inv_ref_length, s) / r;
      visit(view);
    }
}

double PairPMB::stable_time_step()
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

void PairPMB::write_restart_settings(FILE *fp)
{
  fwrite(&horizon, sizeof(double), 1, fp);
  // precision shares lattice_rows' word (bit 1), so files written before it existed read as double.
  int flags[3] = {partial_volume ? 1 : 0, surface_correction ? 1 : 0, (lattice_rows ? 1 : 0) | (mixed_precision ? 2 : 0)};
  fwrite(flags, sizeof(int), 3, fp);
}

void PairPMB::read_restart_settings(FILE *fp)
{
  int flags[3] = {1, 0, 1};
  if (comm->me == 0) {
    utils::sfread(FLERR, &horizon, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, flags, sizeof(int), 3, fp, nullptr, error);
  }
  MPI_Bcast(&horizon, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(flags, 3, MPI_INT, 0, world);
  partial_volume = flags[0] != 0;
  surface_correction = flags[1] != 0;
  lattice_rows = (flags[2] & 1) != 0;
  mixed_precision = (flags[2] & 2) != 0;
}

void PairPMB::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++) fwrite(&density[i], sizeof(double), 1, fp);
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (!setflag[i][j]) continue;
      const double values[5] = {youngs_in[i][j], crit_stretch_in[i][j], fracture_energy_in[i][j], yield_in[i][j],
                                alpha_in[i][j]};
      fwrite(values, sizeof(double), 5, fp);
    }
}

void PairPMB::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  const int me = comm->me;
  for (int i = 1; i <= atom->ntypes; i++) {
    if (me == 0) utils::sfread(FLERR, &density[i], sizeof(double), 1, fp, nullptr, error);
    MPI_Bcast(&density[i], 1, MPI_DOUBLE, 0, world);
  }
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
      if (!setflag[i][j]) continue;
      double values[5];
      if (me == 0) utils::sfread(FLERR, values, sizeof(double), 5, fp, nullptr, error);
      MPI_Bcast(values, 5, MPI_DOUBLE, 0, world);
      youngs_in[i][j] = values[0];
      crit_stretch_in[i][j] = values[1];
      fracture_energy_in[i][j] = values[2];
      yield_in[i][j] = values[3];
      alpha_in[i][j] = values[4];
    }
}

double PairPMB::memory_usage() { return Pair::memory_usage() + bond_list_bytes(); }

// The force loop's list with its lattice rows and per-point bookkeeping (the families are FixBonds').
double PairPMB::bond_list_bytes() const
{
  const auto bytes = [](const auto &v) { return static_cast<double>(v.capacity() * sizeof(v[0])); };
  return bytes(bond_list) + bytes(first_bond) + bytes(listed_tags) + bytes(listed_images) +
      bytes(ghost_listed) + bytes(listed_plastic_set) + bytes(row_bonds.rows) + bytes(row_bonds.offsets) + bytes(row_bonds.intact) +
      bytes(row_slot_settled) + bytes(row_point) + bytes(row_number) + bytes(row_of_point) + bytes(rest_first) + bytes(rest_bonds) +
      bytes(rest_copies) +
      bytes(row_coords) + bytes(row_forces) + bytes(row_anchor) + bytes(row_coords_mixed) +
      bytes(row_forces_mixed);
}

int PairPMB::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  for (int k = 0; k < n; k++) buf[k] = (*forward_values)[list[k]];
  return n;
}

void PairPMB::unpack_forward_comm(int n, int first, double *buf)
{
  for (int k = 0; k < n; k++) (*forward_values)[first + k] = buf[k];
}

void *PairPMB::extract(const char *name, int &dim)
{
  dim = 0;
  if (strcmp(name, "horizon") == 0) return &horizon;
  return nullptr;
}

}    // namespace PDEM
