#include "contact/pair_pdem_hertz_mindlin.h"

#include "common/parse.h"
#include "common/profile.h"
#include "common/adaptive_step.h"
#include "common/dispatch.h"
#include "common/global_restart.h"
#include "contact/fix_pdem_contacts.h"
#include "laws/hertz_mindlin.h"
#include "pd/fix_pdem_bonds.h"
#include "pd/bonded_model.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

using namespace LAMMPS_NS;

namespace PDEM {

namespace {
// Value of a pair entry: as given, else (for I != J) the mean of the two types' own values,
// else `fallback`.
double pair_or_mean(double **in, int i, int j, double fallback)
{
  if (given(in[i][j])) return in[i][j];
  if (i == j) return fallback;
  const double a = given(in[i][i]) ? in[i][i] : fallback, b = given(in[j][j]) ? in[j][j] : fallback;
  return 0.5 * (a + b);
}
}    // namespace

PairHertzMindlin::PairHertzMindlin(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 0;
  restartinfo = 1;
  finitecutflag = 1;
  no_virial_fdotr_compute = 1;    // forces go to local atoms only (each side of a contact computes its own)
  register_model(lmp);    // a second instance is refused in init_style()
}

PairHertzMindlin::~PairHertzMindlin() noexcept(false)
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(youngs);
    memory->destroy(poisson);
    memory->destroy(shear);
    memory->destroy(max_radius);
    memory->destroy(restitution_in);
    memory->destroy(damping_in);
    memory->destroy(tangential_damping_in);
    memory->destroy(friction_in);
    memory->destroy(rolling_in);
    memory->destroy(e_star);
    memory->destroy(g_star);
    memory->destroy(psi_n);
    memory->destroy(psi_t);
    memory->destroy(friction);
    memory->destroy(rolling);
  }
  if (modify && modify->get_fix_by_id(contacts_fix_id)) modify->delete_fix(contacts_fix_id);
}

void PairHertzMindlin::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  memory->create(youngs, n, "pair:youngs");
  memory->create(poisson, n, "pair:poisson");
  memory->create(shear, n, "pair:shear");
  memory->create(max_radius, n, "pair:max_radius");
  for (double ***a : {&restitution_in, &damping_in, &tangential_damping_in, &friction_in, &rolling_in,
                      &e_star, &g_star, &psi_n, &psi_t, &friction, &rolling})
    memory->create(*a, n, n, "pair:coeff");
  for (int i = 0; i < n; i++) {
    youngs[i] = poisson[i] = shear[i] = not_given;
    max_radius[i] = 0.0;
    for (int j = 0; j < n; j++) {
      setflag[i][j] = 0;
      restitution_in[i][j] = damping_in[i][j] = tangential_damping_in[i][j] = not_given;
      friction_in[i][j] = rolling_in[i][j] = not_given;
    }
  }
}

/* pair_style pdem/hertz/mindlin [limit_damping] [partner_average] */
void PairHertzMindlin::settings(int narg, char **arg)
{
  limit_damping = partner_average = false;
  for (int iarg = 0; iarg < narg; iarg++) {
    if (strcmp(arg[iarg], "limit_damping") == 0)
      limit_damping = true;
    else if (strcmp(arg[iarg], "partner_average") == 0)
      partner_average = true;
    else
      error->all(FLERR, "pair_style pdem/hertz/mindlin: unknown keyword '{}' (known: limit_damping partner_average)",
                 arg[iarg]);
  }
}

/* pair_coeff I J [E v] [nu v] [G v] [restitution e | damping psi] [tangential_damping psi]
                  [friction mu] [rolling mu_r] */
void PairHertzMindlin::coeff(int narg, char **arg)
{
  if (narg < 2) error->all(FLERR, "Incorrect args for pair coefficients: pair_coeff I J keyword value ...");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);

  const ArgReader args{error, lmp, "pair_coeff (pdem/hertz/mindlin)"};
  const bool diagonal = covers_diagonal(ilo, ihi, jlo, jhi);
  const bool single_pair = !diagonal && ilo == ihi && jlo == jhi;

  // E, nu, G are properties of a type. On a line for one pair I J they may take two values,
  // type I's then type J's (one value: both types). `second` receives the second value or NaN.
  auto material = [&](int &iarg, Range range, const char *meaning, double &second) {
    const double first = args.number(narg, arg, iarg, range, meaning);
    second = not_given;
    if (single_pair && iarg + 2 < narg && utils::is_double(arg[iarg + 2])) {
      second = args.number(narg, arg, iarg + 1, range, meaning, arg[iarg]);
      iarg++;
    }
    return first;
  };
  double E = not_given, nu = not_given, G = not_given, e = not_given, psi = not_given, psi_tan = not_given;
  double E2 = not_given, nu2 = not_given, G2 = not_given;
  double mu = not_given, mu_roll = not_given;
  for (int iarg = 2; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (key == "E") E = material(iarg, Range::Positive, "Young's modulus, pressure units", E2);
    else if (key == "nu") {
      nu = material(iarg, Range::Any, "Poisson's ratio", nu2);
      for (double value : {nu, nu2})
        if (given(value) && !(value > -1.0 && value < 0.5))
          error->all(FLERR, "pair_coeff (pdem/hertz/mindlin): keyword nu expects a Poisson's ratio in (-1, 0.5), "
                            "got {}", value);
    } else if (key == "G") G = material(iarg, Range::Positive, "shear modulus, pressure units", G2);
    else if (key == "restitution") e = args.number(narg, arg, iarg, Range::UnitInterval, "coefficient of restitution");
    else if (key == "damping") psi = args.number(narg, arg, iarg, Range::NonNegative, "normal damping ratio psi_n");
    else if (key == "tangential_damping")
      psi_tan = args.number(narg, arg, iarg, Range::NonNegative, "tangential damping ratio psi_t");
    else if (key == "friction") mu = args.number(narg, arg, iarg, Range::NonNegative, "Coulomb friction coefficient");
    else if (key == "rolling") mu_roll = args.number(narg, arg, iarg, Range::NonNegative, "rolling friction coefficient");
    else
      error->all(FLERR, "pair_coeff (pdem/hertz/mindlin): unknown keyword '{}' (known: E nu G restitution damping "
                        "tangential_damping friction rolling)", key);
  }
  if (given(e) && given(psi))
    error->all(FLERR, "pair_coeff (pdem/hertz/mindlin): give restitution or damping, not both");
  // A wildcard line that covers types' own pairs (e.g. * *) gives those types the material.
  if ((given(E) || given(nu) || given(G)) && !diagonal && !single_pair)
    error->all(FLERR, "pair_coeff (pdem/hertz/mindlin): E, nu and G belong to types; give them on a line for "
                      "one type (I I) or one pair (I J, with one value for both types or two values, I's then J's)");

  // Type materials first, so that an I I line can be checked for completeness.
  auto set_material = [&](int t, double Et, double nut, double Gt) {
    if (given(Et)) youngs[t] = Et;
    if (given(nut)) poisson[t] = nut;
    if (given(Gt)) shear[t] = Gt;
  };
  if (single_pair) {
    set_material(ilo, E, nu, G);
    set_material(jlo, given(E2) ? E2 : E, given(nu2) ? nu2 : nu, given(G2) ? G2 : G);
  } else {
    for (int t = std::max(ilo, jlo); t <= std::min(ihi, jhi); t++) set_material(t, E, nu, G);
  }

  int count = 0;
  for (int i = ilo; i <= ihi; i++) {
    for (int j = std::max(jlo, i); j <= jhi; j++) {
      if (i == j && (!given(youngs[i]) || !given(poisson[i])))
        error->all(FLERR, "pair_coeff (pdem/hertz/mindlin) for type {0} {0} needs E and nu, e.g. "
                          "'pair_coeff {0} {0} E 206e9 nu 0.28 restitution 0.8 friction 0.3'", i);
      restitution_in[i][j] = e;
      damping_in[i][j] = psi;
      tangential_damping_in[i][j] = psi_tan;
      friction_in[i][j] = mu;
      rolling_in[i][j] = mu_roll;
      setflag[i][j] = 1;
      count++;
    }
  }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients: no type pair matched");
}

void PairHertzMindlin::derive_pair(int i, int j)
{
  for (int t : {i, j})
    if (!given(youngs[t]) || !given(poisson[t]))
      error->all(FLERR, "Pair pdem/hertz/mindlin: type {} touches type {} but has no E and nu; give them on a "
                        "pair_coeff line with that type, e.g. 'pair_coeff {} {} E 70e9 380e9 nu 0.25 0.23'",
                 t, t == i ? j : i, i, j);
  const double gi = given(shear[i]) ? shear[i] : laws::shear_modulus_from(youngs[i], poisson[i]);
  const double gj = given(shear[j]) ? shear[j] : laws::shear_modulus_from(youngs[j], poisson[j]);
  e_star[i][j] = e_star[j][i] = laws::effective_modulus(youngs[i], poisson[i], youngs[j], poisson[j]);
  g_star[i][j] = g_star[j][i] = laws::effective_shear_modulus(gi, poisson[i], gj, poisson[j]);

  // Normal damping ratio of one entry: given directly, or from a restitution coefficient (for the
  // contact as it ends: at D = 0 with the dashpot's pull, or clamped at F = 0 with limit_damping).
  auto own_psi = [&](int a, int b) {
    if (given(damping_in[a][b])) return damping_in[a][b];
    if (given(restitution_in[a][b]))
      return limit_damping ? clamped_damping_ratio(restitution_in[a][b])
                           : laws::damping_ratio_from_restitution(restitution_in[a][b]);
    return not_given;
  };
  double pn = own_psi(i, j);
  if (!given(pn) && i != j) {
    const double a = own_psi(i, i), b = own_psi(j, j);
    pn = 0.5 * ((given(a) ? a : 0.0) + (given(b) ? b : 0.0));
  }
  if (!given(pn)) pn = 0.0;
  psi_n[i][j] = psi_n[j][i] = pn;
  psi_t[i][j] = psi_t[j][i] = pair_or_mean(tangential_damping_in, i, j, pn);
  friction[i][j] = friction[j][i] = pair_or_mean(friction_in, i, j, 0.0);
  rolling[i][j] = rolling[j][i] = pair_or_mean(rolling_in, i, j, 0.0);
}

bool PairHertzMindlin::type_material(int type, double &E, double &nu, double &G) const
{
  if (!allocated || type < 1 || type > atom->ntypes || !given(youngs[type]) || !given(poisson[type])) return false;
  E = youngs[type];
  nu = poisson[type];
  G = given(shear[type]) ? shear[type] : laws::shear_modulus_from(E, nu);
  return true;
}

double PairHertzMindlin::clamped_damping_ratio(double e)
{
  auto found = clamped_psi_of_restitution.find(e);
  if (found == clamped_psi_of_restitution.end())
    found = clamped_psi_of_restitution.emplace(e, laws::damping_ratio_from_clamped_restitution(e)).first;
  return found->second;
}

void PairHertzMindlin::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Pair style pdem/hertz/mindlin needs sphere radius, mass, angular velocity and torque: "
                      "use 'atom_style sphere' or 'atom_style hybrid sphere peri'");
  if (!comm->ghost_velocity)
    error->all(FLERR, "Pair style pdem/hertz/mindlin needs ghost velocities: add 'comm_modify vel yes'");
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Pair style pdem/hertz/mindlin does not support run_style respa: use run_style verlet");
  // A second instance would share the one contact-history fix. pair_match(..., nsub 0) finds this
  // style unless a hybrid holds more than one of it.
  if (!force->pair_match("pdem/hertz/mindlin", 1, 0))
    error->all(FLERR, "Pair style pdem/hertz/mindlin may be used once per simulation: one sub-style takes "
                      "every contact pair (pair_coeff I J per pair)");

  any_damping = any_friction = any_rolling = false;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++)
      if (setflag[i][j] || (setflag[i][i] && setflag[j][j])) {
        derive_pair(i, j);
        any_damping |= psi_n[i][j] > 0.0 || psi_t[i][j] > 0.0;
        any_friction |= friction[i][j] > 0.0;
        any_rolling |= rolling[i][j] > 0.0;
      }

  // Only the neighbours a contact can reach: radius_i + radius_j + skin.
  neighbor->add_request(this, NeighConst::REQ_FULL | NeighConst::REQ_SIZE);

  history_size = (any_friction ? 3 : 0) + (any_rolling ? 3 : 0);
  contacts = dynamic_cast<FixContacts *>(modify->get_fix_by_id(contacts_fix_id));
  // Damped contacts keep each atom's last contact force too: the dashpot saw half-step velocities,
  // which a restart file does not hold (FixContacts::keep_last_force).
  if (history_size > 0 || any_damping) {
    if (!contacts)
      contacts = dynamic_cast<FixContacts *>(modify->add_fix(std::string(contacts_fix_id) + " all PDEM/CONTACTS"));
    if (!contacts) error->all(FLERR, "Pair style pdem/hertz/mindlin could not create its history fix");
    contacts->set_values_per_contact(history_size);
    contacts->keep_last_force(any_damping);
  }
  bonds = nullptr;    // found in setup(): pair pdem/pmb may create its storage after this init
  candidates.valid = false;
  overlap_warned = false;
  fixed_step_warned = false;
  // Recording sphere contact forces is off unless a compute asks again in this run's init.
  want_sphere_force = false;
  pd_type.assign(atom->ntypes + 1, 0);
  if (const BondedModel *model = BondedModel::of(lmp))
    for (int t = 1; t <= atom->ntypes; t++) pd_type[t] = model->is_pd_type(t);

  // Largest radius of each type, for the communication cutoff; every touching atom needs a
  // positive radius and mass (a zero radius never touches, a zero mass would divide by zero).
  std::vector<double> local(atom->ntypes + 1, 0.0);
  for (int i = 0; i < atom->nlocal; i++) {
    const int t = atom->type[i];
    if (touches_any(t)) {
      if (!(atom->radius[i] > 0.0) || !(atom->rmass[i] > 0.0))
        error->one(FLERR, "Pair pdem/hertz/mindlin: atom {} of type {} has radius {} and mass {}; contact needs both "
                          "positive (set ... diameter, set ... density or mass)",
                   atom->tag[i], t, atom->radius[i], atom->rmass[i]);
    }
    local[t] = std::max(local[t], atom->radius[i]);
  }
  MPI_Allreduce(local.data(), max_radius, atom->ntypes + 1, MPI_DOUBLE, MPI_MAX, world);
  // Spheres that fix pour or fix deposit will insert during the run count too: each reports the
  // largest radius it inserts of a type through Fix::extract("radius"), as stock granular styles use.
  for (const char *inserter : {"^pour", "^deposit"})
    for (auto *fix : modify->get_fix_by_style(inserter))
      for (int t = 1; t <= atom->ntypes; t++) {
        int type_in_dim_out = t;
        const auto *radius = static_cast<const double *>(fix->extract("radius", type_in_dim_out));
        if (radius && type_in_dim_out == 0) max_radius[t] = std::max(max_radius[t], *radius);
      }
  // A PD point's contact radius is about half its spacing, well inside its horizon. One beyond the
  // horizon is a missing 'set ... diameter' (LAMMPS's default diameter is 1, as a fix deposit or
  // fix pour insert gives without one): its contact cutoff would send neighbor multi binning a box
  // of such spheres for ever.
  if (const BondedModel *model = BondedModel::of(lmp))
    for (int t = 1; t <= atom->ntypes; t++)
      if (pd_type[t] && touches_any(t) && max_radius[t] > model->horizon_length())
        error->all(FLERR, "Pair pdem/hertz/mindlin: PD type {} has a contact radius of {}, beyond the {} horizon {}: "
                          "a PD point's radius is about half its spacing ('set type {} diameter <spacing>'; fix "
                          "deposit and fix pour need a diameter for PD types)",
                   t, max_radius[t], model->style_name(), model->horizon_length(), t);
}

bool PairHertzMindlin::touches_any(int t) const
{
  for (int u = 1; u <= atom->ntypes; u++)
    if (setflag[std::min(t, u)][std::max(t, u)]) return true;
  return false;
}

double PairHertzMindlin::init_one(int i, int j)
{
  if (setflag[i][j] == 0 && !(setflag[i][i] && setflag[j][j]))
    error->all(FLERR, "All pair coeffs are not set (pdem/hertz/mindlin types {} and {})", i, j);
  derive_pair(i, j);
  return max_radius[i] + max_radius[j];
}

template <bool DAMP, bool FRICTION, bool ROLLING, bool PULL_ALLOWED, bool AVERAGE>
void PairHertzMindlin::eval(int eflag, int vflag)
{
  constexpr bool HISTORY = FRICTION || ROLLING;
  constexpr int roll_offset = FRICTION ? 3 : 0;
  double **x = atom->x, **v = atom->v, **f = atom->f, **omega = atom->omega, **torque = atom->torque;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int *type = atom->type;
  const tagint *tag = atom->tag;
  // The force computed while setting up a run must not advance the springs: the step it belongs
  // to has already advanced them (or a new run repeats the last force evaluation).
  const bool setup = update->setupflag != 0;
  const double dt = setup ? 0.0 : update->dt;
  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int nvalues = history_size;
  const bool record_sphere_force = want_sphere_force;
  static constexpr double no_spin[3] = {0.0, 0.0, 0.0};

  if (HISTORY && !setup) contacts->begin_rewrite();
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int itype = type[i];
    const int *jlist;
    int jnum;
    candidates_of(ii, i, jlist, jnum);
    // i's records are written anew: the contacts it has now (ended contacts drop out).
    if (HISTORY && !setup) contacts->start_records(i);
    // This pair's force and torque on i, in the order they are added to f and torque (DAMP: kept).
    double F_sum[3] = {0.0, 0.0, 0.0}, T_sum[3] = {0.0, 0.0, 0.0};
    bool touched = false;
    int next_record = 0;    // i's records are in candidate order: read them in one walk
    // partner_average: i's forces are divided by its number of touching partners N_i.
    double share = 1.0;
    if constexpr (AVERAGE) {
      int touching = 0;    // by the force loop's own test, so that the two agree at D = 0
      for (int jj = 0; jj < jnum; jj++) {
        const int j = jlist[jj] & NEIGHMASK;
        laws::ContactGeometry g;
        if (laws::sphere_sphere_geometry(x[i], x[j], radius[i], radius[j], g)) touching++;
      }
      if (touching > 1) share = 1.0 / touching;
    }

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      laws::ContactGeometry g;
      if (!laws::sphere_sphere_geometry(x[i], x[j], radius[i], radius[j], g)) {
        // Coincident centres have no contact normal: no force is defined, so say so rather than skip.
        if (g.dist == 0.0) coincident_centres(i, j);
        continue;
      }
      if (g.D > extreme_overlap * std::min(radius[i], radius[j]) && !overlap_warned) warn_overlap(i, j, g.D);
      const int jtype = type[j];
      const laws::ContactPair cp(e_star[itype][jtype], g_star[itype][jtype],
                                 laws::effective_radius(radius[i], radius[j]),
                                 laws::effective_mass(rmass[i], rmass[j]), psi_n[itype][jtype],
                                 psi_t[itype][jtype], friction[itype][jtype]);
      double history[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
      if (HISTORY) {
        if (const double *old = contacts->find_from(i, tag[j], next_record))
          for (int k = 0; k < nvalues; k++) history[k] = old[k];
      }
      // PD points are material points without rotation: they neither spin (omega taken as zero,
      // whatever an integrator left there) nor take torque. Left free, friction would spin the light
      // surface points like ball bearings under a sliding sphere and the tangential force would vanish.
      const double *omega_i = pd_type[itype] ? no_spin : omega[i];
      const double *omega_j = pd_type[jtype] ? no_spin : omega[j];
      const laws::PairResult res =
          laws::hertz_mindlin_pair<DAMP, DAMP, FRICTION, PULL_ALLOWED>(cp, g, v[i], v[j], omega_i, omega_j, dt, history);
      const bool takes_torque = !pd_type[itype];
      for (int k = 0; k < 3; k++) {
        f[i][k] += share * res.F_i[k];
        if (takes_torque) torque[i][k] += share * res.T_i[k];
      }
      if constexpr (DAMP) {
        touched = true;
        for (int k = 0; k < 3; k++) {
          F_sum[k] += share * res.F_i[k];
          if (takes_torque) T_sum[k] += share * res.T_i[k];
        }
      }
      if (record_sphere_force && !pd_type[jtype])
        for (int k = 0; k < 3; k++) sphere_force[3 * i + k] += share * res.F_i[k];
      if (ROLLING) {
        const double K_n = laws::hertz_normal_stiffness(cp, g.D);
        double M[3];
        laws::rolling_resistance_epsd(cp, rolling[itype][jtype], K_n, res.F_bound, g.n, omega_i, omega_j,
                                      dt, history + roll_offset, M);
        if (takes_torque)
          for (int k = 0; k < 3; k++) torque[i][k] += share * M[k];
        if (DAMP && takes_torque)
          for (int k = 0; k < 3; k++) T_sum[k] += share * M[k];
      }
      if (HISTORY && !setup) contacts->add_record(i, tag[j], history);
      if (eflag || vflag) {
        // Each contact is evaluated from both sides: each side tallies half (of the force it applies).
        if (eflag) {
          double w = laws::hertz_elastic_energy(cp, g.D);
          if (FRICTION) w += laws::mindlin_spring_energy(cp, g.D, history);
          if (eflag_global) eng_vdwl += 0.5 * w;
          if (eflag_atom) eatom[i] += 0.5 * w;
        }
        if (vflag) {
          const double d[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
          const double h = 0.5 * share;
          const double vir[6] = {h * d[0] * res.F_i[0], h * d[1] * res.F_i[1], h * d[2] * res.F_i[2],
                                 h * d[0] * res.F_i[1], h * d[0] * res.F_i[2], h * d[1] * res.F_i[2]};
          if (vflag_global)
            for (int k = 0; k < 6; k++) virial[k] += vir[k];
          if (vflag_atom)
            for (int k = 0; k < 6; k++) vatom[i][k] += vir[k];
        }
      }
    }

    if (DAMP && touched && !setup) contacts->add_last_force(i, update->ntimestep, F_sum, T_sum);
  }
  if (HISTORY && !setup) contacts->end_rewrite();
}

void PairHertzMindlin::coincident_centres(int i, int j)
{
  error->one(FLERR, "pair pdem/hertz/mindlin: step {}: atoms {} and {} are at the same position, where the contact "
             "normal is undefined (check the deck's create_atoms/read_data coordinates)",
             update->ntimestep, atom->tag[i], atom->tag[j]);
}

// Hertz theory holds for overlaps small against the radii; half a radius means the step let two
// bodies run into each other. Say so once per run and rank, naming the pair.

void PairHertzMindlin::warn_overlap(int i, int j, double D)
{
  overlap_warned = true;
  // With fix pdem/adapt resolving contacts the step is not the cause: the contact is too soft, or
  // something else drives the bodies together.
  const bool adaptive = adaptive_step_limits(modify, "contact");
  const char *cause = adaptive
      ? "fix pdem/adapt resolves the contact in time, so the contact is too soft to stop the bodies (PD fragments "
        "driven together by their bonds, a stiffer material pair needed)"
      : "the time step is too large for this contact (use fix pdem/adapt or a smaller timestep), or the contact "
        "is too soft to stop the bodies (PD fragments driven together, a stiffer material pair)";
  error->warning(FLERR, "pair pdem/hertz/mindlin: step {}: atoms {} and {} overlap by {:.4g} = {:.0f}% of the smaller "
                        "radius, far outside Hertz theory: {}. Further such warnings suppressed in this run",
                 update->ntimestep, atom->tag[i], atom->tag[j], D,
                 100.0 * D / std::min(atom->radius[i], atom->radius[j]), cause);
}

void PairHertzMindlin::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  const bool ev = eflag_either || vflag_either;
  if (want_sphere_force) {
    sphere_force.assign(3 * static_cast<size_t>(atom->nlocal), 0.0);
    sphere_force_step = update->ntimestep;
  }
  {
    profile::Scope timer(profile::contact_candidates);
    refresh_candidates(update->setupflag != 0);
  }
  // The set-up after read_restart: the step's forces were computed with half-step velocities,
  // which the file does not hold; evaluate (for energy and virial) and then put back the force and
  // torque the straight run had, so that its next step repeats it.
  const bool restore = update->setupflag && contacts && contacts->read_from_restart && contacts->keeps_last_force();
  std::vector<double> before;
  if (restore) {
    before.resize(6 * static_cast<size_t>(atom->nlocal));
    for (int i = 0; i < atom->nlocal; i++)
      for (int k = 0; k < 3; k++) before[6 * i + k] = atom->f[i][k], before[6 * i + 3 + k] = atom->torque[i][k];
  }
  {
    profile::Scope timer(profile::contact_pairs);
    // One compiled loop per combination of effects: an effect a deck does not ask for is not in it.
    with_flags([&](auto damp, auto friction, auto rolling, auto pull_allowed, auto average) {
      eval<damp(), friction(), rolling(), pull_allowed(), average()>(ev && eflag_either, ev && vflag_either);
    }, any_damping, any_friction, any_rolling, !limit_damping, partner_average);
  }
  if (restore) {
    for (int i = 0; i < atom->nlocal; i++)
      if (const double *last = contacts->last_force_of(i, update->ntimestep))
        for (int k = 0; k < 3; k++)
          atom->f[i][k] = before[6 * i + k] + last[k], atom->torque[i][k] = before[6 * i + 3 + k] + last[3 + k];
    contacts->read_from_restart = false;
  }
  // Dynamics only: a minimization's "time step" is not one.
  if (!fixed_step_warned && update->whichflag == 1 && (update->setupflag || update->ntimestep % check_every == 0))
    check_fixed_time_step();
}

// PD points joined by an intact bond interact through the bond, not by contact (i local).
bool PairHertzMindlin::joined_by_intact_bond(int i, int j) const
{
  if (!bonds || !bonds->built || i >= atom->nlocal || bonds->npartner[i] == 0) return false;
  const int p = bonds->find_partner(i, atom->tag[j]);
  return p >= 0 && !bonds->broken[i][p];
}

void PairHertzMindlin::setup()
{
  bonds = FixBonds::find(modify);
  if (bonds) {
    bonds->record_breaks = true;
    bonds->breaks_since_look.clear();
  }
  candidates.valid = false;
}

bool PairHertzMindlin::filters_bonds() const { return bonds && bonds->built; }

// Neighbours of entry ii (atom i) that a contact can join.
void PairHertzMindlin::candidates_of(int ii, int i, const int *&partners, int &count) const
{
  if (candidates.valid) {
    partners = candidates.partners.data() + candidates.first[ii];
    count = candidates.first[ii + 1] - candidates.first[ii];
  } else {
    partners = list->firstneigh[i];
    count = list->numneigh[i];
  }
}

// Current candidates for this step: rebuilt after a re-neighbouring (or when asked), else only the
// pairs whose bonds broke since the last look are added.
void PairHertzMindlin::refresh_candidates(bool rebuild)
{
  if (!filters_bonds()) {
    candidates.valid = false;
    return;
  }
  if (rebuild || !candidates.valid || candidates.built_at_call != neighbor->ncalls ||
      candidates.built_at_step != neighbor->lastcall)
    rebuild_candidates();
  else if (!bonds->breaks_since_look.empty())
    add_broken_pairs();
  bonds->breaks_since_look.clear();
}

void PairHertzMindlin::rebuild_candidates()
{
  const int inum = list->inum;
  candidates.first.assign(inum + 1, 0);
  candidates.partners.clear();
  candidates.entry_of.assign(atom->nlocal, -1);
  for (int ii = 0; ii < inum; ii++) {
    const int i = list->ilist[ii];
    candidates.first[ii] = static_cast<int>(candidates.partners.size());
    if (i < atom->nlocal) candidates.entry_of[i] = ii;
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (!joined_by_intact_bond(i, j)) candidates.partners.push_back(j);
    }
  }
  candidates.first[inum] = static_cast<int>(candidates.partners.size());
  candidates.built_at_call = neighbor->ncalls;
  candidates.built_at_step = neighbor->lastcall;
  candidates.valid = true;
}

// A pair whose bond broke joins both its ends' entries (an end that is a ghost here is the owning
// rank's to add), if the neighbor list holds it: a pair outside it cannot come within the
// contact cutoff before the next re-neighbouring.
void PairHertzMindlin::add_broken_pairs()
{
  std::vector<std::pair<int, int>> added;    // (entry, partner)
  auto add = [&](int i, int j) {
    if (i >= atom->nlocal || candidates.entry_of[i] < 0) return;
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++)
      if ((jlist[jj] & NEIGHMASK) == j) {
        added.emplace_back(candidates.entry_of[i], j);
        return;
      }
  };
  for (const auto &[i, j] : bonds->breaks_since_look) {
    add(i, j);
    add(j, i);
  }
  if (added.empty()) return;
  std::sort(added.begin(), added.end());
  const int inum = static_cast<int>(candidates.first.size()) - 1;
  std::vector<int> first(inum + 1, 0), partners;
  partners.reserve(candidates.partners.size() + added.size());
  size_t next = 0;
  for (int ii = 0; ii < inum; ii++) {
    first[ii] = static_cast<int>(partners.size());
    partners.insert(partners.end(), candidates.partners.begin() + candidates.first[ii],
                    candidates.partners.begin() + candidates.first[ii + 1]);
    for (; next < added.size() && added[next].first == ii; next++) partners.push_back(added[next].second);
  }
  first[inum] = static_cast<int>(partners.size());
  candidates.first.swap(first);
  candidates.partners.swap(partners);
}

double PairHertzMindlin::contact_time_step(double steps)
{
  double local = HUGE_VAL;
  double **x = atom->x, **v = atom->v;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int *type = atom->type;
  if (list) {
    refresh_candidates(false);
    for (int ii = 0; ii < list->inum; ii++) {
      const int i = list->ilist[ii];
      const int *jlist;
      int jnum;
      candidates_of(ii, i, jlist, jnum);
      for (int jj = 0; jj < jnum; jj++) {
        const int j = jlist[jj] & NEIGHMASK;
        const double d[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
        const double dist = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (dist <= 0.0) continue;
        const double gap = dist - (radius[i] + radius[j]);
        const double closing =
            -((v[i][0] - v[j][0]) * d[0] + (v[i][1] - v[j][1]) * d[1] + (v[i][2] - v[j][2]) * d[2]) / dist;
        // Bonded PD pairs are not candidates (they never touch).
        local = std::min(local, laws::contact_step_limit(laws::effective_mass(rmass[i], rmass[j]),
                                                         e_star[type[i]][type[j]],
                                                         laws::effective_radius(radius[i], radius[j]), gap,
                                                         closing, steps));
      }
    }
  }
  // Pairs not yet in the neighbor list: no atom that touches anything may move more than half the
  // skin in one step, or two could pass from beyond the list's reach to deep overlap (or through
  // each other) between two checks of the list.
  // The list is checked every `every` steps and not rebuilt within `delay` of the last build: the
  // half skin has to last that many steps.
  const double steps_between_checks = std::max({1, neighbor->every, neighbor->delay});
  if (neighbor->skin > 0.0)
    for (int i = 0; i < atom->nlocal; i++) {
      if (!touches_any(type[i])) continue;
      const double speed = std::sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
      if (speed > 0.0) local = std::min(local, 0.5 * neighbor->skin / (speed * steps_between_checks));
    }
  double dt = HUGE_VAL;
  MPI_Allreduce(&local, &dt, 1, MPI_DOUBLE, MPI_MIN, world);
  return dt;
}

// Under a fixed step (no fix pdem/adapt resolving contacts), whether the step resolves the
// contacts of this moment: checked at set-up and every check_every steps until it warns once a run.
void PairHertzMindlin::check_fixed_time_step()
{
  if (adaptive_step_limits(modify, "contact")) {
    fixed_step_warned = true;    // nothing to watch in this run
    return;
  }
  const double limit = contact_time_step(warn_below_steps);
  if (!(update->dt > limit)) return;
  if (update->dt > absurd_step_factor * limit)
    error->all(FLERR, "pair pdem/hertz/mindlin: step {}: the timestep {:.6g} is more than {:.0f} times the contact "
                      "resolution limit {:.4g}: contacts would be passed through and the coordinates run away. Use fix "
                      "pdem/adapt with its contact criterion, or a timestep <= {:.4g}",
               update->ntimestep, update->dt, absurd_step_factor, limit, limit);
  fixed_step_warned = true;
  if (comm->me == 0)
    error->warning(FLERR, "pair pdem/hertz/mindlin: step {}: the time step {} is above the contact resolution limit "
                          "{:.4g} ({:.0f} steps per contact half period, an approaching pair's first step in contact at "
                          "most 1/{:.0f} of its peak overlap, no atom moving more than half the neighbor skin): contacts "
                          "are overshot or missed, and the dashpot's restitution is off by about 0.15/N for N steps "
                          "per half period (doc/theory.md 4.2). Use fix pdem/adapt with its contact criterion, or a "
                          "timestep <= {:.4g}. Not repeated in this run",
                   update->ntimestep, update->dt, limit, warn_below_steps, warn_below_steps, limit);
}

namespace {
// Version 2: the limit_damping and partner_average flags, then per type E nu G and per type pair
// (I <= J) its setflag and, if set, e psi psi_t mu rolling as given (NaN = not given). Version 1
// had the first flag only.
constexpr std::int32_t restart_layout = restart_layout_tag(2, 2);
}    // namespace

void PairHertzMindlin::write_restart_settings(FILE *fp)
{
  write_restart_layout(fp, restart_layout);
  const int flags[2] = {limit_damping ? 1 : 0, partner_average ? 1 : 0};
  fwrite(flags, sizeof(int), 2, fp);
}

void PairHertzMindlin::read_restart_settings(FILE *fp)
{
  read_restart_layout(lmp, fp, restart_layout, "pdem/hertz/mindlin");
  int flags[2] = {0, 0};
  read_on_rank0_and_share(lmp, fp, flags, 2);
  limit_damping = flags[0] != 0;
  partner_average = flags[1] != 0;
}

void PairHertzMindlin::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++) {
    const double t[3] = {youngs[i], poisson[i], shear[i]};
    fwrite(t, sizeof(double), 3, fp);
  }
  write_type_pairs<5>(fp, atom->ntypes, setflag, [this](int i, int j) {
    return std::array<double, 5>{restitution_in[i][j], damping_in[i][j], tangential_damping_in[i][j],
                                 friction_in[i][j], rolling_in[i][j]};
  });
}

void PairHertzMindlin::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  for (int i = 1; i <= atom->ntypes; i++) {
    double t[3];
    read_on_rank0_and_share(lmp, fp, t, 3);
    youngs[i] = t[0], poisson[i] = t[1], shear[i] = t[2];
  }
  read_type_pairs<5>(lmp, fp, atom->ntypes, setflag, [this](int i, int j, const double *p) {
    restitution_in[i][j] = p[0], damping_in[i][j] = p[1], tangential_damping_in[i][j] = p[2];
    friction_in[i][j] = p[3], rolling_in[i][j] = p[4];
  });
}

double PairHertzMindlin::memory_usage()
{
  return Pair::memory_usage() +
      sizeof(int) * (candidates.first.capacity() + candidates.partners.capacity() + candidates.entry_of.capacity());
}

}    // namespace PDEM
