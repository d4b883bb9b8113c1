#include "pd/pair_pdem_lps.h"

#include "common/global_restart.h"
#include "common/parse.h"
#include "common/virial.h"
#include "laws/pmb.h"
#include "pd/fix_pdem_bonds.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "memory.h"
#include "update.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

using namespace LAMMPS_NS;

namespace PDEM {

namespace {
enum class Tally { none, global, per_atom };
// Layout 1: the horizon, partial_volume, influence; per type E, nu, rho; per type pair (I <= J)
// its setflag and, if set, s0 as given (NaN = not given).
constexpr std::int32_t restart_layout = restart_layout_tag(6, 1);
}    // namespace

PairLPS::PairLPS(LAMMPS *lmp) : BondedPair(lmp) {}

PairLPS::~PairLPS()
{
  if (allocated) {
    memory->destroy(youngs);
    memory->destroy(poisson);
    memory->destroy(bulk);
    memory->destroy(shear);
    memory->destroy(crit_stretch_in);
    memory->destroy(crit_stretch);
    memory->destroy(step_micromodulus);
  }
}

void PairLPS::allocate()
{
  allocate_types();
  const int n = atom->ntypes + 1;
  memory->create(youngs, n, "pair:youngs");
  memory->create(poisson, n, "pair:poisson");
  memory->create(bulk, n, "pair:bulk");
  memory->create(shear, n, "pair:shear");
  memory->create(crit_stretch_in, n, n, "pair:crit_stretch_in");
  memory->create(crit_stretch, n, n, "pair:crit_stretch");
  memory->create(step_micromodulus, n, n, "pair:step_micromodulus");
  for (int i = 0; i < n; i++) {
    youngs[i] = poisson[i] = not_given;
    bulk[i] = shear[i] = 0.0;
    for (int j = 0; j < n; j++) {
      crit_stretch_in[i][j] = not_given;
      crit_stretch[i][j] = step_micromodulus[i][j] = 0.0;
    }
  }
}

/* pair_style pdem/lps horizon [partial_volume yes|no] [influence inverse|uniform] */
void PairLPS::settings(int narg, char **arg)
{
  const ArgReader args{error, lmp, "pair_style pdem/lps"};
  read_horizon(narg, arg, "pair_style pdem/lps <horizon> [partial_volume yes|no] [influence inverse|uniform]");
  influence = laws::Influence::inverse;
  for (int iarg = 1; iarg < narg; iarg += 2) {
    if (strcmp(arg[iarg], "surface_correction") == 0)
      error->all(FLERR, "pair_style pdem/lps: keyword surface_correction is pdem/pmb's; a state-based point's "
                        "dilatation is normalised by its own weighted volume, cut families included");
    if (bonded_keyword(args, narg, arg, iarg)) continue;
    if (strcmp(arg[iarg], "influence") == 0) {
      if (iarg + 1 >= narg)
        error->all(FLERR, "pair_style pdem/lps: keyword influence needs a value (inverse or uniform)");
      if (strcmp(arg[iarg + 1], "inverse") == 0) influence = laws::Influence::inverse;
      else if (strcmp(arg[iarg + 1], "uniform") == 0) influence = laws::Influence::uniform;
      else
        error->all(FLERR, "pair_style pdem/lps: keyword influence expects inverse (omega = delta/xi) or uniform "
                          "(omega = 1), got '{}'", arg[iarg + 1]);
    } else
      error->all(FLERR, "pair_style pdem/lps: unknown keyword '{}' (known: partial_volume influence)", arg[iarg]);
  }
}

/* pair_coeff I I E value nu value rho value s0 value;  pair_coeff I J s0 value */
void PairLPS::coeff(int narg, char **arg)
{
  if (narg < 2) error->all(FLERR, "Incorrect args for pair coefficients: pair_coeff I J keyword value ...");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);

  const ArgReader args{error, lmp, "pair_coeff (pdem/lps)"};
  double e = not_given, nu = not_given, rho = not_given, s0 = not_given;
  for (int iarg = 2; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (key == "E") e = args.number(narg, arg, iarg, Range::Positive, "Young's modulus, pressure units");
    else if (key == "nu") {
      nu = args.number(narg, arg, iarg, Range::Any, "Poisson's ratio, in (-1, 0.5)");
      if (!(nu > -1.0 && nu < 0.5))
        error->all(FLERR, "pair_coeff (pdem/lps): keyword nu expects Poisson's ratio in (-1, 0.5), got {}", nu);
    } else if (key == "rho") rho = args.number(narg, arg, iarg, Range::Positive, "mass density, mass/volume");
    else if (key == "s0") s0 = args.number(narg, arg, iarg, Range::Positive, "critical stretch");
    else if (key == "G0" || key == "yield" || key == "alpha")
      error->all(FLERR, "pair_coeff (pdem/lps): keyword {} is pdem/pmb's and not supported by pdem/lps (give the "
                        "critical stretch s0)", key);
    else
      error->all(FLERR, "pair_coeff (pdem/lps): unknown keyword '{}' (known: E nu rho s0)", key);
  }
  const bool diagonal = covers_diagonal(ilo, ihi, jlo, jhi);
  if ((given(e) || given(nu) || given(rho)) && !(diagonal && ilo == jlo && ihi == jhi))
    error->all(FLERR, "pair_coeff (pdem/lps): E, nu and rho belong to one type; give them with pair_coeff I I "
                      "(an interface I J takes only s0)");

  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = std::max(jlo, i); j <= jhi; j++) {
      if (i == j) {
        if (!given(e) || !given(nu) || !given(rho) || !given(s0))
          error->all(FLERR, "pair_coeff (pdem/lps) for type {0} {0} needs E, nu, rho and s0, e.g. "
                            "'pair_coeff {0} {0} E 70e9 nu 0.33 rho 2500 s0 5e-4'", i);
        youngs[i] = e;
        poisson[i] = nu;
        density[i] = rho;
      }
      crit_stretch_in[i][j] = s0;    // an interface line without s0 takes the mean of its types' (derive_pair)
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients: no type pair matched");
}

// Each type keeps its K and G (a point's force state is its own material's); a bond's s0 is its
// type pair's, or at an interface without one the mean of its two types'. The stable-step
// micromodulus of a bond is the stiffer end's.
void PairLPS::derive_pair(int i, int j)
{
  for (const int t : {i, j}) {
    bulk[t] = laws::bulk_modulus(youngs[t], poisson[t]);
    shear[t] = laws::shear_modulus(youngs[t], poisson[t]);
  }
  double s0 = crit_stretch_in[i][j];
  if (!given(s0)) s0 = 0.5 * (crit_stretch_in[i][i] + crit_stretch_in[j][j]);
  crit_stretch[i][j] = crit_stretch[j][i] = s0;
  const double c = std::max(laws::stable_step_micromodulus(bulk[i], shear[i], horizon),
                            laws::stable_step_micromodulus(bulk[j], shear[j], horizon));
  if (!std::isfinite(c) || !std::isfinite(c * horizon * horizon * horizon * horizon))
    error->all(FLERR, "pair_coeff (pdem/lps) {} {}: E = {} Pa with horizon {} m gives a micromodulus that is not a "
                      "finite number: E is out of range", i, j, std::max(youngs[i], youngs[j]), horizon);
  step_micromodulus[i][j] = step_micromodulus[j][i] = c;
}

double PairLPS::init_one(int i, int j)
{
  if (setflag[i][j] == 0 && !(setflag[i][i] && setflag[j][j]))
    error->all(FLERR, "All pair coeffs are not set (pdem/lps types {} and {})", i, j);
  derive_pair(i, j);
  return 0.0;    // bonds come from the families, not from a neighbor list
}

void PairLPS::init_style()
{
  check_bonded_setup();
  max_crit_stretch = 0.0;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++)
      if (setflag[i][j] || (setflag[i][i] && setflag[j][j])) {
        derive_pair(i, j);
        max_crit_stretch = std::max(max_crit_stretch, crit_stretch[i][j]);
      }
  find_bond_storage();
  weighted_volume_column = bonds->point_column("weighted_volume", std::numeric_limits<double>::quiet_NaN());
  if (bonds->built) {
    // Families built by another bonded style (pdem/pmb in an earlier run of the deck) carry no
    // weighted volumes, and partners gone since cannot give theirs back.
    int missing = 0, any = 0;
    const double *m = bonds->point_values(weighted_volume_column);
    for (int i = 0; i < atom->nlocal; i++) missing |= (bonds->npartner[i] > 0 && std::isnan(m[i])) ? 1 : 0;
    MPI_Allreduce(&missing, &any, 1, MPI_INT, MPI_MAX, world);
    if (any)
      error->all(FLERR, "Pair pdem/lps: the bond families were built by another bonded style and hold no weighted "
                        "volumes; define pair_style pdem/lps before the first run (or read a restart file written "
                        "with it)");
  }
  set_ghost_cutoff();
}

// m_i = sum over the whole reference family of omega xi^2 beta V_j, once: all partners are local or
// ghosts while the families are built; later some may be deleted or far away, and m stays.
void PairLPS::families_ready()
{
  double *m = bonds->point_values(weighted_volume_column);
  const double *vfrac = atom->vfrac;
  for (int i = 0; i < atom->nlocal; i++) {
    double sum = 0.0;
    for (int p = 0; p < bonds->npartner[i]; p++) {
      const int j = local_index_of(bonds->partner[i][p]);
      if (j < 0) continue;    // (every partner is local or a ghost while families are built)
      const double xi = bonds->ref_length[i][p];
      sum += laws::weighted_volume_part(laws::influence(influence, xi, horizon) * partial_volume_of(i, j, xi) * vfrac[j],
                                        xi);
    }
    m[i] = sum;
  }
  ghost_constants_current = false;
}

void PairLPS::set_bond_constants(int i, int p, int j, ListedBond &bond)
{
  const double *vfrac = atom->vfrac;
  const int *type = atom->type;
  const double xi = bonds->ref_length[i][p];
  bond.inv_ref_length = 1.0 / xi;
  // For the stable step only (BondedPair::stable_time_step()); nonzero marks the bond intact.
  bond.stiffness_length = step_micromodulus[type[i]][type[j]] * listed_partial_volume(i, j, xi) * vfrac[i] * vfrac[j] * xi;
  bond.crit_stretch = crit_stretch[type[i]][type[j]];
}

void PairLPS::bond_listed(int, int i, int p, int j)
{
  const double *vfrac = atom->vfrac;
  const double xi = bonds->ref_length[i][p];
  const double k = laws::influence(influence, xi, horizon) * listed_partial_volume(i, j, xi) * vfrac[i] * vfrac[j];
  law_bonds.push_back({k * xi, k * xi * xi});
}

// Ghosts' m and Q, after every list update (the ghosts may be other atoms). Collective.
void PairLPS::communicate_ghost_constants()
{
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost, n = std::max(nall, atom->nmax);
  const int *type = atom->type;
  weighted_volume.assign(n, 0.0);
  deviatoric.assign(n, 0.0);
  const double *m = bonds->point_values(weighted_volume_column);
  for (int i = 0; i < nlocal; i++) {
    weighted_volume[i] = std::isnan(m[i]) ? 0.0 : m[i];
    if (setflag[type[i]][type[i]]) deviatoric[i] = laws::deviatoric_coefficient(shear[type[i]], weighted_volume[i]);
  }
  comm_forward = 1;
  for (std::vector<double> *values : {&weighted_volume, &deviatoric}) {
    forward_values = values;
    comm->forward_comm(this);
  }
  ghost_constants_current = true;
}

template <bool WITH_DIRECTION> inline int PairLPS::gather_geometry(int i, const double *x)
{
  const int n = first_bond[i + 1] - first_bond[i];
  const int widest = bonds->max_partners;
  if (static_cast<int>(bond_geometry.size()) < 5 * widest) bond_geometry.resize(5 * static_cast<size_t>(widest));
  double *gdx = bond_geometry.data(), *gdy = gdx + widest, *gdz = gdy + widest, *gr = gdz + widest, *gs = gr + widest;
  const ListedBond *own = bond_list.data() + first_bond[i];
  const double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2];
  // Partner loads and square roots without branches, so that the CPU overlaps them across bonds
  // (as pdem/pmb's list loop).
  for (int g = 0; g < n; g++) {
    const int j = own[g].j;
    const double dx = x[3 * j] - xi, dy = x[3 * j + 1] - yi, dz = x[3 * j + 2] - zi;
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (WITH_DIRECTION) gdx[g] = dx, gdy[g] = dy, gdz[g] = dz;
    gr[g] = r;
    gs[g] = laws::stretch_from_inverse(r, own[g].inv_ref_length);
  }
  return n;
}

void PairLPS::break_and_dilate()
{
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  const double *x = atom->x[0];
  const double *vfrac = atom->vfrac;
  const int *type = atom->type;
  // sum_j k xi^2 s = V_i sum_j omega beta V_j xi e: theta_i = 3 / (m_i V_i) times it; and for the
  // energy sum_j k xi^2 s^2 = V_i sum_j omega beta V_j e^2 (laws::deviatoric_sum_from_squares()).
  std::vector<double> &sum = dilatation;
  sum.assign(nlocal, 0.0);
  const bool squares = eflag_global || eflag_atom;
  if (squares) deviatoric_sum.assign(nlocal, 0.0);
  const int widest = bonds->max_partners;
  for (int i = 0; i < nlocal; i++) {
    const int n = gather_geometry<false>(i, x);
    const double *gs = bond_geometry.data() + 4 * widest;
    double sum_i = 0.0, squares_i = 0.0;
    for (int g = 0; g < n; g++) {
      const int b = first_bond[i] + g;
      ListedBond &bond = bond_list[b];
      if (bond.stiffness_length == 0.0) continue;    // broken
      const double s = gs[g];
      if (laws::bond_breaks(s, bond.crit_stretch)) {
        break_bond(i, bond);
        continue;
      }
      const double part = law_bonds[b].k_xi_xi * s;
      const bool local_pair = bond.slot_j != ghost_slot;
      sum_i += part;
      if (local_pair) sum[bond.j] += part;
      if (squares) {
        squares_i += part * s;
        if (local_pair) deviatoric_sum[bond.j] += part * s;
      }
    }
    sum[i] += sum_i;
    if (squares) deviatoric_sum[i] += squares_i;
  }
  volumetric.assign(std::max(nall, atom->nmax), 0.0);
  for (int i = 0; i < nlocal; i++) {
    const double m = weighted_volume[i];
    dilatation[i] = laws::dilatation(sum[i] / vfrac[i], m);
    if (setflag[type[i]][type[i]])
      volumetric[i] = laws::volumetric_coefficient(bulk[type[i]], shear[type[i]], dilatation[i], m);
  }
  comm_forward = 1;
  forward_values = &volumetric;
  comm->forward_comm(this);
  // P and Q side by side: the force loop reads both of a partner from one cache line.
  coefficients.resize(2 * static_cast<size_t>(nall));
  for (int i = 0; i < nall; i++) coefficients[2 * i] = volumetric[i], coefficients[2 * i + 1] = deviatoric[i];
}

// TALLY: forces only; energy and the global virial (the virial of bonds between local points from
// sum_i x_i (x) f_i afterwards, so that the loop pays per bond only for bonds to ghosts); or per-atom
// energy and virial, per bond. The energy's sums come from the first pass.
template <int TALLY> void PairLPS::eval()
{
  constexpr bool ENERGY = TALLY != int(Tally::none), PER_ATOM = TALLY == int(Tally::per_atom);
  const double *x = atom->x[0];
  double *f = atom->f[0];
  const int nlocal = atom->nlocal;
  const int *type = atom->type;
  const double *vfrac = atom->vfrac;
  const double *pq = coefficients.data();
  const bool want_energy = eflag_global || eflag_atom, want_virial = vflag_either;
  if (ENERGY && !PER_ATOM && want_virial) force_before.assign(f, f + 3 * nlocal);
  double vsum[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const int widest = bonds->max_partners;
  for (int i = 0; i < nlocal; i++) {
    const int n = gather_geometry<true>(i, x);
    const double *gdx = bond_geometry.data(), *gdy = gdx + widest, *gdz = gdy + widest, *gr = gdz + widest,
                 *gs = gr + widest;
    double fxi = 0.0, fyi = 0.0, fzi = 0.0;
    for (int g = 0; g < n; g++) {
      const int b = first_bond[i] + g;
      const ListedBond &bond = bond_list[b];
      if (bond.stiffness_length == 0.0) continue;
      const int j = bond.j;
      const double s = gs[g], dx = gdx[g], dy = gdy[g], dz = gdz[g];
      // Force on i per unit of (x_j - x_i): V_i V_j beta (t_ij + t_ji) / r.
      const double fr =
          law_bonds[b].k_xi * laws::pair_state_per_omega_xi(pq[2 * i] + pq[2 * j], pq[2 * i + 1] + pq[2 * j + 1], s) / gr[g];
      fxi += fr * dx, fyi += fr * dy, fzi += fr * dz;
      const bool local_pair = bond.slot_j != ghost_slot;
      if (local_pair) f[3 * j] -= fr * dx, f[3 * j + 1] -= fr * dy, f[3 * j + 2] -= fr * dz;
      if (!ENERGY || !want_virial) continue;
      if (PER_ATOM) {
        // -(x_j - x_i) (x) f_b; a bond to a ghost is tallied by both ranks, half each.
        const double share = local_pair ? 1.0 : 0.5;
        const double v[6] = {-fr * dx * dx, -fr * dy * dy, -fr * dz * dz, -fr * dx * dy, -fr * dx * dz, -fr * dy * dz};
        for (int k = 0; k < 6; k++) vsum[k] += share * v[k];
        if (vflag_atom) {
          for (int k = 0; k < 6; k++) vatom[i][k] += 0.5 * v[k];
          if (local_pair)
            for (int k = 0; k < 6; k++) vatom[j][k] += 0.5 * v[k];
        }
      } else if (!local_pair) {
        // The sum over local x_i (x) f_i counts this bond at x_i only: -1/2 (x_i + x_j) (x) f_b corrects it.
        const double fb[3] = {fr * dx, fr * dy, fr * dz};
        const double xs[3] = {2.0 * x[3 * i] + dx, 2.0 * x[3 * i + 1] + dy, 2.0 * x[3 * i + 2] + dz};
        add_outer_product(vsum, xs, fb, -0.5);
      }
    }
    f[3 * i] += fxi, f[3 * i + 1] += fyi, f[3 * i + 2] += fzi;
  }
  if (!ENERGY) return;
  if (want_energy)
    // Energy per point, E = sum_i V_i W_i over the local points (the squares from the first pass).
    for (int i = 0; i < nlocal; i++) {
      if (!setflag[type[i]][type[i]]) continue;
      const double m = weighted_volume[i];
      const double dev = laws::deviatoric_sum_from_squares(deviatoric_sum[i] / vfrac[i], dilatation[i], m);
      const double w = vfrac[i] * laws::energy_density(bulk[type[i]], shear[type[i]], dilatation[i], m, dev);
      if (eflag_global) eng_vdwl += w;
      if (eflag_atom) eatom[i] += w;
    }
  if (vflag_global) {
    for (int k = 0; k < 6; k++) virial[k] += vsum[k];
    if (!PER_ATOM)
      for (int i = 0; i < nlocal; i++) {
        const double df[3] = {f[3 * i] - force_before[3 * i], f[3 * i + 1] - force_before[3 * i + 1],
                              f[3 * i + 2] - force_before[3 * i + 2]};
        add_outer_product(virial, x + 3 * i, df);
      }
  }
}

void PairLPS::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  if (!bonds || !bonds->built)
    error->all(FLERR, "Pair pdem/lps: bond families are missing (the storage fix {} was removed)", FixBonds::fix_id);
  update_bond_list();
  if (!ghost_constants_current) communicate_ghost_constants();
  if (update->setupflag && update->whichflag == 1) warn_if_step_unstable();
  break_and_dilate();
  if (eflag_atom || vflag_atom) eval<int(Tally::per_atom)>();
  else if (eflag_either || vflag_either) eval<int(Tally::global)>();
  else eval<int(Tally::none)>();
}

// Forces as the last evaluation's dilatations give them.
void PairLPS::for_each_intact_bond(const std::function<void(const BondView &)> &visit) const
{
  if (!bonds || !bonds->built || list_stale) return;
  const int nall = atom->nlocal + atom->nghost;
  if (static_cast<int>(volumetric.size()) < nall || static_cast<int>(deviatoric.size()) < nall) return;
  double **x = atom->x;
  const double *vfrac = atom->vfrac;
  for (int i = 0; i < atom->nlocal; i++)
    for (int b = first_bond[i]; b < first_bond[i + 1]; b++) {
      const ListedBond &bond = bond_list[b];
      if (bond.stiffness_length == 0.0) continue;
      const int j = bond.j;
      const double d[3] = {x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]};
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const double xi = 1.0 / bond.inv_ref_length;
      BondView view;
      view.i = i;
      view.j = j;
      view.acts_on_j = bond.slot_j != ghost_slot;
      view.slot_i = bond.slot_i;
      view.ref_length = xi;
      const double beta = partial_volume_of(i, j, xi);
      view.weight_for_i = beta * vfrac[j];
      view.weight_for_j = beta * vfrac[i];
      const double s = laws::stretch_from_inverse(r, bond.inv_ref_length);
      view.force_per_length = law_bonds[b].k_xi *
          laws::pair_state_per_omega_xi(volumetric[i] + volumetric[j], deviatoric[i] + deviatoric[j], s) / r;
      visit(view);
    }
}

void PairLPS::write_restart_settings(FILE *fp)
{
  write_restart_layout(fp, restart_layout);
  fwrite(&horizon, sizeof(double), 1, fp);
  int flags[2] = {partial_volume ? 1 : 0, influence == laws::Influence::inverse ? 1 : 0};
  fwrite(flags, sizeof(int), 2, fp);
}

void PairLPS::read_restart_settings(FILE *fp)
{
  read_restart_layout(lmp, fp, restart_layout, "pdem/lps");
  int flags[2] = {1, 1};
  read_on_rank0_and_share(lmp, fp, &horizon, 1);
  read_on_rank0_and_share(lmp, fp, flags, 2);
  partial_volume = flags[0] != 0;
  surface_correction = false;
  influence = flags[1] ? laws::Influence::inverse : laws::Influence::uniform;
}

void PairLPS::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++) {
    const double values[3] = {youngs[i], poisson[i], density[i]};
    fwrite(values, sizeof(double), 3, fp);
  }
  write_type_pairs<1>(fp, atom->ntypes, setflag,
                      [this](int i, int j) { return std::array<double, 1>{crit_stretch_in[i][j]}; });
}

void PairLPS::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  for (int i = 1; i <= atom->ntypes; i++) {
    double values[3];
    read_on_rank0_and_share(lmp, fp, values, 3);
    youngs[i] = values[0], poisson[i] = values[1], density[i] = values[2];
  }
  read_type_pairs<1>(lmp, fp, atom->ntypes, setflag,
                     [this](int i, int j, const double *values) { crit_stretch_in[i][j] = values[0]; });
}

double PairLPS::bond_list_bytes() const
{
  const auto bytes = [](const auto &v) { return static_cast<double>(v.capacity() * sizeof(v[0])); };
  return BondedPair::bond_list_bytes() + bytes(law_bonds) + bytes(weighted_volume) + bytes(volumetric) +
      bytes(deviatoric) + bytes(coefficients) + bytes(dilatation) + bytes(deviatoric_sum) + bytes(force_before);
}

double PairLPS::memory_usage() { return Pair::memory_usage() + bond_list_bytes(); }

}    // namespace PDEM
