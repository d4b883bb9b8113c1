#include "contact/pair_pdem_short_range.h"

#include "common/global_restart.h"
#include "common/parse.h"
#include "pd/bonded_model.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "lattice.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"

#include <array>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

namespace PDEM {

PairShortRange::PairShortRange(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 0;
  restartinfo = 1;
}

PairShortRange::~PairShortRange()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(stiffness_in);
    memory->destroy(stiffness);
  }
}

void PairShortRange::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  memory->create(stiffness_in, n, n, "pair:stiffness_in");
  memory->create(stiffness, n, n, "pair:stiffness");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      setflag[i][j] = 0;
      stiffness_in[i][j] = not_given;
      stiffness[i][j] = 0.0;
    }
}

/* pair_style pdem/short/range [factor f] [reach a b] [spacing l] */
void PairShortRange::settings(int narg, char **arg)
{
  const ArgReader args{error, lmp, "pair_style pdem/short/range"};
  rule = laws::ShortRangeRule{};
  factor = 15.0;
  spacing = 0.0;
  for (int iarg = 0; iarg < narg;) {
    const std::string key = arg[iarg];
    if (key == "factor") {
      factor = args.number(narg, arg, iarg, Range::Positive, "stiffness factor in k = factor c / horizon");
      iarg += 2;
    } else if (key == "reach") {
      rule.bond_reach = args.number(narg, arg, iarg, Range::Positive, "share of the reference distance", "reach");
      rule.lattice_reach = args.number(narg, arg, iarg + 1, Range::Positive, "lattice spacings", "reach");
      iarg += 3;
    } else if (key == "spacing") {
      spacing = args.number(narg, arg, iarg, Range::Positive, "lattice spacing, distance units");
      iarg += 2;
    } else {
      error->all(FLERR, "pair_style pdem/short/range: unknown keyword '{}' (known: factor reach spacing)", key);
    }
  }
}

/* pair_coeff I J [k value] */
void PairShortRange::coeff(int narg, char **arg)
{
  if (narg != 2 && narg != 4)
    error->all(FLERR, "Incorrect args for pair coefficients: pair_coeff I J [k value] (pdem/short/range)");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  double k = not_given;
  if (narg == 4) {
    if (strcmp(arg[2], "k") != 0)
      error->all(FLERR, "pair_coeff (pdem/short/range): unknown keyword '{}' (known: k)", arg[2]);
    k = ArgReader{error, lmp, "pair_coeff (pdem/short/range)"}.number(narg, arg, 2, Range::Positive,
                                                                       "short-range stiffness, force/length^7");
  }
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = std::max(jlo, i); j <= jhi; j++) {
      stiffness_in[i][j] = k;
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients: no type pair matched");
}

void PairShortRange::init_style()
{
  if (!atom->vfrac_flag || !atom->x0)
    error->all(FLERR, "Pair style pdem/short/range needs per-atom volume and reference positions: use 'atom_style "
                      "peri' or 'atom_style hybrid sphere peri'");
  spacing_used = spacing;
  if (spacing_used == 0.0) {
    if (!domain->lattice || domain->lattice->style == Lattice::NONE)
      error->all(FLERR, "pair_style pdem/short/range needs the lattice spacing l of its distance rule: give "
                        "'spacing l' or define a lattice");
    spacing_used = domain->lattice->xlattice;
  }
  stiffness_ready = false;
  neighbor->add_request(this);
}

double PairShortRange::init_one(int i, int j)
{
  if (setflag[i][j] == 0)
    error->all(FLERR, "All pair coeffs are not set (pdem/short/range types {} and {})", i, j);
  // The farthest any pair repels: b spacings (a lattice neighbour's 0.9 xi is shorter).
  return rule.lattice_reach * spacing_used;
}

void PairShortRange::setup() { derive_stiffness(); }

// The stiffness from pdem/pmb's micromodulus, once that style has derived it for this run: at the
// run's set-up, or at the first force evaluation where LAMMPS skips the set-up (rerun, and other
// commands that use Verlet's minimal set-up).
void PairShortRange::derive_stiffness()
{
  stiffness_ready = true;
  const BondedModel *model = BondedModel::of(lmp);
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (!setflag[i][j]) continue;
      double k = stiffness_in[i][j];
      if (!given(k)) {
        if (!model || !model->is_pd_type(i) || !model->is_pd_type(j))
          error->all(FLERR, "pair pdem/short/range: types {} {} have no k and no bonded PD material to take it from: "
                            "give 'pair_coeff {} {} k value' or pdem/pmb coefficients for both types", i, j, i, j);
        k = laws::stock_short_range_stiffness(model->micromodulus_of(i, j), model->horizon_length(), factor);
      }
      stiffness[i][j] = stiffness[j][i] = k;
    }
}

void PairShortRange::compute(int eflag, int vflag)
{
  if (!stiffness_ready) derive_stiffness();
  ev_init(eflag, vflag);
  double **x = atom->x, **f = atom->f, **x0 = atom->x0;
  const double *vfrac = atom->vfrac;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const bool newton = force->newton_pair != 0;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double del[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
      const double rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
      if (rsq >= cutsq[type[i]][type[j]] || rsq == 0.0) continue;
      const double ref[3] = {x0[i][0] - x0[j][0], x0[i][1] - x0[j][1], x0[i][2] - x0[j][2]};
      const double d = laws::short_range_distance(rule, std::sqrt(ref[0] * ref[0] + ref[1] * ref[1] + ref[2] * ref[2]),
                                                  spacing_used);
      const double r = std::sqrt(rsq);
      if (r >= d) continue;
      const double k = stiffness[type[i]][type[j]];
      const double fpair = laws::short_range_force(k, vfrac[i], vfrac[j], d, r) / r;
      for (int c = 0; c < 3; c++) f[i][c] += del[c] * fpair;
      if (newton || j < nlocal)
        for (int c = 0; c < 3; c++) f[j][c] -= del[c] * fpair;
      if (evflag) {
        const double energy = eflag ? laws::short_range_energy(k, vfrac[i], vfrac[j], d, r) : 0.0;
        ev_tally(i, j, nlocal, newton, energy, 0.0, fpair, del[0], del[1], del[2]);
      }
    }
  }
  if (vflag_fdotr) virial_fdotr_compute();
}

namespace {
// Version 1: factor, reach a b, spacing (0: the lattice's, not yet taken), then per type pair (I <= J) its
// setflag and, if set, k as given (NaN: from pdem/pmb).
constexpr std::int32_t restart_layout = restart_layout_tag(4, 1);
}    // namespace

void PairShortRange::write_restart_settings(FILE *fp)
{
  write_restart_layout(fp, restart_layout);
  // The spacing in force (the lattice's, once a run has taken it): a restart file has no lattice.
  const double values[4] = {factor, rule.bond_reach, rule.lattice_reach, spacing > 0.0 ? spacing : spacing_used};
  fwrite(values, sizeof(double), 4, fp);
}

void PairShortRange::read_restart_settings(FILE *fp)
{
  read_restart_layout(lmp, fp, restart_layout, "pdem/short/range");
  double values[4];
  read_on_rank0_and_share(lmp, fp, values, 4);
  factor = values[0], rule.bond_reach = values[1], rule.lattice_reach = values[2], spacing = values[3];
}

void PairShortRange::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  write_type_pairs<1>(fp, atom->ntypes, setflag, [this](int i, int j) { return std::array<double, 1>{stiffness_in[i][j]}; });
}

void PairShortRange::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  read_type_pairs<1>(lmp, fp, atom->ntypes, setflag, [this](int i, int j, const double *p) { stiffness_in[i][j] = p[0]; });
}

}    // namespace PDEM
