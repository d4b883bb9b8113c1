#include "contact/fix_pdem_wall.h"

#include "common/dispatch.h"
#include "common/parse.h"
#include "laws/hertz_mindlin.h"
#include "pd/bonded_model.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "update.h"

#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;

namespace PDEM {

namespace {
constexpr const char *syntax =
    "fix ID group pdem/wall xplane|yplane|zplane lo hi (each a coordinate or NULL) | zcylinder R, then E value "
    "nu value [G value] [restitution e | damping psi] [tangential_damping psi_t] [friction mu] [rolling mu_r] "
    "[limit_damping yes|no]";
}    // namespace

/* fix ID group pdem/wall wallstyle args keyword value ... */
FixWall::FixWall(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  const ArgReader args{error, lmp, "fix pdem/wall"};
  if (narg < 4) error->all(FLERR, "Illegal fix pdem/wall command: expected '{}'", syntax);
  const std::string wallstyle = arg[3];
  int iarg = 4;
  if (wallstyle == "xplane" || wallstyle == "yplane" || wallstyle == "zplane") {
    shape = Shape::PLANE;
    axis = wallstyle[0] - 'x';
    if (iarg + 2 > narg)
      error->all(FLERR, "fix pdem/wall: {} needs two values, lo and hi (a coordinate or NULL each)", wallstyle);
    const char *which[2] = {"lo", "hi"};
    for (int k = 0; k < 2; k++) {
      const std::string text = arg[iarg + k];
      if (text == "NULL") continue;
      if (!utils::is_double(text))
        error->all(FLERR, "fix pdem/wall: {} {} expects a coordinate or NULL, got '{}'", wallstyle, which[k], text);
      const double at = text_to_double(text);
      if (!std::isfinite(at)) error->all(FLERR, "fix pdem/wall: {} {} expects a finite coordinate, got {}", wallstyle, which[k], text);
      planes.push_back({at, k == 0 ? +1 : -1});
    }
    if (planes.empty()) error->all(FLERR, "fix pdem/wall: {} lo and hi are both NULL: give at least one wall", wallstyle);
    if (planes.size() == 2 && !(planes[0].at < planes[1].at))
      error->all(FLERR, "fix pdem/wall: {} lo {} must lie below hi {}", wallstyle, planes[0].at, planes[1].at);
    iarg += 2;
  } else if (wallstyle == "zcylinder") {
    shape = Shape::ZCYLINDER;
    cylinder_radius = args.number(narg, arg, iarg - 1, Range::Positive, "the cylinder's radius, about the z axis", "zcylinder");
    iarg += 1;
  } else {
    error->all(FLERR, "fix pdem/wall: unknown wall style '{}' (known: xplane yplane zplane zcylinder); expected '{}'",
               wallstyle, syntax);
  }

  wall_E = wall_nu = not_given;
  wall_G = not_given;
  for (; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (key == "E") wall_E = args.number(narg, arg, iarg, Range::Positive, "the wall's Young's modulus, pressure units");
    else if (key == "nu") {
      wall_nu = args.number(narg, arg, iarg, Range::Any, "the wall's Poisson's ratio");
      if (!(wall_nu > -1.0 && wall_nu < 0.5))
        error->all(FLERR, "fix pdem/wall: keyword nu expects a Poisson's ratio in (-1, 0.5), got {}", wall_nu);
    } else if (key == "G") wall_G = args.number(narg, arg, iarg, Range::Positive, "the wall's shear modulus, pressure units");
    else if (key == "restitution") restitution = args.number(narg, arg, iarg, Range::UnitInterval, "coefficient of restitution");
    else if (key == "damping") damping = args.number(narg, arg, iarg, Range::NonNegative, "normal damping ratio psi_n");
    else if (key == "tangential_damping")
      tangential_damping = args.number(narg, arg, iarg, Range::NonNegative, "tangential damping ratio psi_t");
    else if (key == "friction") friction = args.number(narg, arg, iarg, Range::NonNegative, "Coulomb friction coefficient");
    else if (key == "rolling") rolling = args.number(narg, arg, iarg, Range::NonNegative, "rolling friction coefficient");
    else if (key == "limit_damping") limit_damping = args.yes_no(narg, arg, iarg);
    else
      error->all(FLERR, "fix pdem/wall: unknown keyword '{}' (known: E nu G restitution damping tangential_damping "
                        "friction rolling limit_damping)", key);
  }
  if (!given(wall_E) || !given(wall_nu))
    error->all(FLERR, "fix pdem/wall needs the wall's E and nu, e.g. 'fix floor all pdem/wall zplane 0 NULL E 206e9 "
                      "nu 0.28 restitution 0.8 friction 0.3'");
  if (restitution >= 0.0 && damping >= 0.0) error->all(FLERR, "fix pdem/wall: give restitution or damping, not both");
  if (!given(wall_G)) wall_G = laws::shear_modulus_from(wall_E, wall_nu);

  // The damping ratio for the contact's end as this wall has it (as pair pdem/hertz/mindlin); the
  // clamped one is an integration of about 25 ms, done once here rather than at every run.
  psi_n = 0.0;
  if (damping >= 0.0) psi_n = damping;
  else if (restitution >= 0.0)
    psi_n = limit_damping ? laws::damping_ratio_from_clamped_restitution(restitution)
                          : laws::damping_ratio_from_restitution(restitution);
  psi_t = tangential_damping >= 0.0 ? tangential_damping : psi_n;

  history_width = walls() * values_per_wall();
  vector_flag = 1;
  size_vector = 4;
  global_freq = 1;
  extvector = 1;
  dynamic_group_allow = 1;
  if (history_width > 0) {
    restart_peratom = 1;
    create_attribute = 1;
    maxexchange = history_width;
    grow_arrays(atom->nmax);
    atom->add_callback(Atom::GROW);
    atom->add_callback(Atom::RESTART);
    for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
  }
}

FixWall::~FixWall()
{
  if (history_width > 0) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(history);
}

int FixWall::setmask() { return FixConst::POST_FORCE; }

void FixWall::init()
{
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "fix pdem/wall needs sphere radius, mass, angular velocity and torque: use 'atom_style sphere' "
                      "or 'atom_style hybrid sphere peri'");
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "fix pdem/wall does not support run_style respa: use run_style verlet");
  const int *periodic = domain->periodicity;
  if ((shape == Shape::PLANE && periodic[axis]) || (shape == Shape::ZCYLINDER && (periodic[0] || periodic[1])))
    error->all(FLERR, "fix pdem/wall: a {} wall in a periodic dimension: make the box's boundary there non-periodic "
                      "(boundary f, s or m)", shape == Shape::ZCYLINDER ? "zcylinder" : "plane");
  const ContactModel *pair = ContactModel::of(lmp);
  if (!pair)
    error->all(FLERR, "fix pdem/wall takes the material of the atoms' types (E, nu) from pair style "
                      "pdem/hertz/mindlin: define it, with 'pair_coeff I I E ... nu ...' for each type that meets the wall");
  const int ntypes = atom->ntypes;
  e_star.assign(ntypes + 1, not_given);
  g_star.assign(ntypes + 1, not_given);
  pd_type.assign(ntypes + 1, 0);
  const BondedModel *pd = BondedModel::of(lmp);
  for (int t = 1; t <= ntypes; t++) {
    double E, nu, G;
    if (pair->type_material(t, E, nu, G)) {
      e_star[t] = laws::effective_modulus(E, nu, wall_E, wall_nu);
      g_star[t] = laws::effective_shear_modulus(G, nu, wall_G, wall_nu);
    }
    pd_type[t] = pd && pd->is_pd_type(t);
  }
}

void FixWall::setup(int vflag)
{
  in_setup = true;
  post_force(vflag);
  in_setup = false;
}

laws::WallContact FixWall::geometry_of(int wall, const double *x, double r, laws::ContactGeometry &g) const
{
  if (shape == Shape::ZCYLINDER) return laws::zcylinder_wall_geometry(x, r, 0.0, 0.0, cylinder_radius, g);
  return laws::plane_wall_geometry(x, r, axis, planes[wall].at, planes[wall].side, g);
}

void FixWall::crossed(int i, int wall) const
{
  const std::string where = shape == Shape::ZCYLINDER
      ? fmt::format("the zcylinder of radius {}", cylinder_radius)
      : fmt::format("the {} wall {}plane at {}", planes[wall].side > 0 ? "lo" : "hi", char('x' + axis), planes[wall].at);
  error->one(FLERR, "fix pdem/wall: step {}: atom {} (radius {}) has its centre at or beyond {}, where the contact has "
                    "no normal: the wall was placed through atoms, or the time step let the atom pass (use fix "
                    "pdem/adapt or a smaller timestep)", update->ntimestep, atom->tag[i], atom->radius[i], where);
}

void FixWall::post_force(int)
{
  for (double &value : wall_force) value = 0.0;
  force_reduced = false;
  // One compiled loop per combination of effects, as in the pair style.
  with_flags([&](auto damp, auto fric, auto roll, auto pull) { apply_walls<damp(), fric(), roll(), pull()>(); },
             psi_n > 0.0 || psi_t > 0.0, friction > 0.0, rolling > 0.0, !limit_damping);
}

template <bool DAMP, bool FRICTION, bool ROLLING, bool PULL_ALLOWED> void FixWall::apply_walls()
{
  static constexpr double still[3] = {0.0, 0.0, 0.0};    // the wall neither moves nor turns
  constexpr int roll_offset = FRICTION ? 3 : 0;
  constexpr int per_wall = (FRICTION ? 3 : 0) + (ROLLING ? 3 : 0);
  double **x = atom->x, **v = atom->v, **f = atom->f, **omega = atom->omega, **torque = atom->torque;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int *type = atom->type, *mask = atom->mask;
  // The force computed while setting up a run does not advance the springs (as in the pair style).
  const double dt = in_setup ? 0.0 : update->dt;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    for (int w = 0; w < walls(); w++) {
      laws::ContactGeometry g;
      const laws::WallContact contact = geometry_of(w, x[i], radius[i], g);
      double *stored = per_wall ? history[i] + w * per_wall : nullptr;
      if (contact == laws::WallContact::CROSSED) crossed(i, w);
      if (contact == laws::WallContact::APART) {
        for (int k = 0; k < per_wall; k++) stored[k] = 0.0;    // the next contact starts afresh
        continue;
      }
      const int t = type[i];
      if (!given(e_star[t]))
        error->one(FLERR, "fix pdem/wall: atom {} of type {} touches the wall, but pair pdem/hertz/mindlin gives that "
                          "type no E and nu: add 'pair_coeff {} {} E ... nu ...'", atom->tag[i], t, t, t);
      const laws::ContactPair cp(e_star[t], g_star[t], radius[i], rmass[i], psi_n, psi_t, friction);
      double h[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
      for (int k = 0; k < per_wall; k++) h[k] = stored[k];
      const double *spin = pd_type[t] ? still : omega[i];
      const laws::PairResult res =
          laws::hertz_mindlin_pair<DAMP, DAMP, FRICTION, PULL_ALLOWED>(cp, g, v[i], still, spin, still, dt, h);
      for (int k = 0; k < 3; k++) {
        f[i][k] += res.F_i[k];
        wall_force[k] -= res.F_i[k];
        if (!pd_type[t]) torque[i][k] += res.T_i[k];
      }
      wall_force[3] += 1.0;
      if constexpr (ROLLING) {
        double M[3];
        laws::rolling_resistance_epsd(cp, rolling, laws::hertz_normal_stiffness(cp, g.D), res.F_bound, g.n, spin,
                                      still, dt, h + roll_offset, M);
        if (!pd_type[t])
          for (int k = 0; k < 3; k++) torque[i][k] += M[k];
      }
      if (!in_setup)
        for (int k = 0; k < per_wall; k++) stored[k] = h[k];
    }
  }
}

// 0-2: the force the group exerts on the walls (N, summed over every wall); 3: contacts.
double FixWall::compute_vector(int n)
{
  if (!force_reduced) {
    MPI_Allreduce(wall_force, wall_force_all, 4, MPI_DOUBLE, MPI_SUM, world);
    force_reduced = true;
  }
  return wall_force_all[n];
}

double FixWall::contact_time_step(double steps)
{
  double local = HUGE_VAL;
  double **x = atom->x, **v = atom->v;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int *type = atom->type, *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit) || !given(e_star[type[i]])) continue;
    for (int w = 0; w < walls(); w++) {
      laws::ContactGeometry g;
      if (geometry_of(w, x[i], radius[i], g) == laws::WallContact::CROSSED) continue;
      const double closing = -laws::dot3(v[i], g.n);
      local = std::min(local, laws::contact_step_limit(rmass[i], e_star[type[i]], radius[i], g.dist - radius[i],
                                                       closing, steps));
    }
  }
  double dt = HUGE_VAL;
  MPI_Allreduce(&local, &dt, 1, MPI_DOUBLE, MPI_MIN, world);
  return dt;
}

void FixWall::grow_arrays(int n)
{
  nmax = n;
  if (history_width > 0) memory->grow(history, n, history_width, "pdem/wall:history");
}

void FixWall::copy_arrays(int i, int j, int)
{
  std::memcpy(history[j], history[i], history_width * sizeof(double));
}

void FixWall::set_arrays(int i)
{
  for (int k = 0; k < history_width; k++) history[i][k] = 0.0;
}

int FixWall::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < history_width; k++) buf[k] = history[i][k];
  return history_width;
}

int FixWall::unpack_exchange(int i, double *buf)
{
  for (int k = 0; k < history_width; k++) history[i][k] = buf[k];
  return history_width;
}

// LAMMPS per-atom restart layout: the count of this fix's values, then the history.
int FixWall::pack_restart(int i, double *buf)
{
  buf[0] = history_width + 1;
  for (int k = 0; k < history_width; k++) buf[k + 1] = history[i][k];
  return history_width + 1;
}

void FixWall::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  const int stored = static_cast<int>(extra[nlocal][m]) - 1;
  if (stored != history_width)
    error->one(FLERR, "fix pdem/wall {}: the restart file holds {} history values per atom where this fix keeps {}: "
                      "define the fix with the walls, friction and rolling it had when the file was written",
               id, stored, history_width);
  for (int k = 0; k < history_width; k++) history[nlocal][k] = extra[nlocal][m + 1 + k];
}

int FixWall::size_restart(int) { return history_width + 1; }
int FixWall::maxsize_restart() { return history_width + 1; }

double FixWall::memory_usage() { return static_cast<double>(nmax) * history_width * sizeof(double); }

}    // namespace PDEM
