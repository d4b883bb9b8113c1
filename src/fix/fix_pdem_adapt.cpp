#include "fix/fix_pdem_adapt.h"
#include "common/profile.h"

#include "common/global_restart.h"
#include "common/parse.h"
#include "contact/contact_model.h"
#include "pd/bonded_model.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "modify.h"
#include "output.h"
#include "platform.h"
#include "pair.h"
#include "timer.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace PDEM {

FixAdaptiveTimeStep::FixAdaptiveTimeStep(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  const ArgReader args{error, lmp, "fix pdem/adapt"};
  if (narg < 4)
    error->all(FLERR, "Illegal fix pdem/adapt command: expected 'fix ID group pdem/adapt N [pd s] [contact K] "
                      "[displace f] [dtmin t] [dtmax t] [until t]'");
  nevery = adapt_every = positive_int(arg[3]);
  if (adapt_every < 1)
    error->all(FLERR, "fix pdem/adapt: N (every how many steps) must be a positive integer, got '{}'", arg[3]);
  for (int iarg = 4; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    auto value_or_off = [&](Range range, const char *meaning) {
      if (iarg + 1 < narg && strcmp(arg[iarg + 1], "off") == 0) return 0.0;
      return args.number(narg, arg, iarg, range, meaning);
    };
    if (key == "pd") {
      pd_safety = value_or_off(Range::UnitInterval, "safety factor on the PD stability limit, or off");
    } else if (key == "contact") {
      contact_steps = value_or_off(Range::Positive, "steps per contact, or off");
      if (contact_steps > 0.0 && contact_steps < 1.0)
        error->all(FLERR, "fix pdem/adapt: keyword contact expects at least 1 step per contact, got {}", arg[iarg + 1]);
    } else if (key == "displace") {
      max_move = value_or_off(Range::Positive, "largest move per step as a fraction of the radius, or off");
    } else if (key == "dtmin") {
      dtmin = args.number(narg, arg, iarg, Range::Positive, "smallest time step");
    } else if (key == "dtmax") {
      dtmax = args.number(narg, arg, iarg, Range::Positive, "largest time step");
    } else if (key == "until") {
      stop_time = args.number(narg, arg, iarg, Range::NonNegative, "elapsed simulated time at which the run ends");
    } else {
      error->all(FLERR, "fix pdem/adapt: unknown keyword '{}' (known: pd contact displace dtmin dtmax until)",
                 key);
    }
  }
  dtmax_given = dtmax > 0.0;
  // The end test needs every step; the criteria still run every N steps.
  if (stop_time >= 0.0) nevery = 1;
  if (dtmin > 0.0 && dtmax > 0.0 && dtmin > dtmax)
    error->all(FLERR, "fix pdem/adapt: dtmin {} is larger than dtmax {}", dtmin, dtmax);

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 5;
  global_freq = 1;
  extscalar = 0;
  extvector = 0;
  time_depend = 1;
  restart_global = 1;
}

int FixAdaptiveTimeStep::setmask() { return END_OF_STEP | POST_RUN; }

void FixAdaptiveTimeStep::init()
{
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "fix pdem/adapt does not support run_style respa");
  pd_model = BondedModel::of(lmp);
  contact_laws.clear();
  if (ContactModel *pair = ContactModel::of(lmp)) contact_laws.push_back(pair);
  for (Fix *fix : modify->get_fix_list())
    if (auto *law = dynamic_cast<ContactStepLimit *>(fix)) contact_laws.push_back(law);
  // The deck's timestep is the ceiling unless given. Taken once: at a later run's start update->dt
  // is this fix's own last step, not the deck's.
  if (dtmax == 0.0) dtmax = update->dt;
  if (!(dtmax > 0.0))
    error->all(FLERR, "fix pdem/adapt: the ceiling on the time step is the deck's timestep when dtmax is not "
                      "given, and that is {}: give 'dtmax t' or a positive timestep", update->dt);
  if (dtmin > dtmax)
    error->all(FLERR, "fix pdem/adapt: dtmin {} is larger than dtmax {}{}", dtmin, dtmax,
               dtmax_given ? "" : " (the deck's timestep, the ceiling when dtmax is not given)");
  if (pd_safety == 0.0 && contact_steps == 0.0 && max_move == 0.0)
    error->all(FLERR, "fix pdem/adapt: every criterion (pd, contact, displace) is off");
}

void FixAdaptiveTimeStep::setup(int)
{
  adapt();
  run_start_wall = platform::walltime();
  run_start_time = elapsed_time();
}

// As thermo keyword time: the time up to the last dt change plus the steps taken at this dt.
double FixAdaptiveTimeStep::elapsed_time() const
{
  return update->atime + static_cast<double>(update->ntimestep - update->atimestep) * update->dt;
}

void FixAdaptiveTimeStep::end_of_step()
{
  if (update->ntimestep % adapt_every == 0) adapt();
  if (stop_time < 0.0) return;
  const double elapsed = elapsed_time();
  if (elapsed >= stop_time && !stopped_run) {
    // As fix halt ... error continue: the run ends after this step, a following run may start.
    stopped_run = true;
    if (comm->me == 0)
      utils::logmesg(lmp, "fix pdem/adapt: elapsed time {:.8g} s reached until {:.8g} s at step {}: run ends\n",
                     elapsed, stop_time, update->ntimestep);
    timer->force_timeout();
  }
}

void FixAdaptiveTimeStep::post_run()
{
  if (stopped_run) timer->reset_timeout();
  stopped_run = false;
}

double FixAdaptiveTimeStep::displacement_limit() const
{
  double local = HUGE_VAL;
  double **v = atom->v;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    double length = 0.0;
    if (atom->radius_flag && atom->radius[i] > 0.0) length = atom->radius[i];
    else if (atom->vfrac_flag && atom->vfrac[i] > 0.0) length = std::cbrt(atom->vfrac[i]);
    const double speed = std::sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
    if (length > 0.0 && speed > 0.0) local = std::min(local, max_move * length / speed);
  }
  double dt = HUGE_VAL;
  MPI_Allreduce(&local, &dt, 1, MPI_DOUBLE, MPI_MIN, world);
  return dt;
}

// Nothing limits the step (no bond, no contact within reach, nothing moving for the displacement
// criterion, or those criteria off): the ceiling alone sets it. One that would carry an atom,
// at its speed and acceleration, beyond the box's size in one step is an error naming the
// ceiling (e.g. dtmax 1e300), not a run that ends in "Non-numeric atom coords". Collective.
void FixAdaptiveTimeStep::check_unlimited_step(double dt) const
{
  double local = 0.0;
  double **v = atom->v, **f = atom->f;
  const int *mask = atom->mask, *type = atom->type;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double m = atom->rmass_flag ? atom->rmass[i] : atom->mass[type[i]];
    const double speed = std::sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
    const double accel = std::sqrt(f[i][0] * f[i][0] + f[i][1] * f[i][1] + f[i][2] * f[i][2]) / m;
    local = std::max(local, speed * dt + accel * dt * dt);
  }
  double reach = 0.0;
  MPI_Allreduce(&local, &reach, 1, MPI_DOUBLE, MPI_MAX, world);
  const double size = std::max({domain->xprd, domain->yprd, domain->zprd});
  if (!(reach <= size))
    error->all(FLERR, "fix pdem/adapt: step {}: none of the criteria that are on limits the time step (no bond, no "
                      "contact within reach, nothing moving, or the criterion off), and its ceiling {} {} would carry "
                      "an atom {:.4g} in one step, beyond the box ({:.4g}): give a dtmax the scene allows",
               update->ntimestep, dtmax_given ? "dtmax" : "(the deck's timestep)", dt, reach, size);
}

void FixAdaptiveTimeStep::adapt()
{
  profile::Scope timer(profile::adapt);
  // Every criterion is collective; a criterion that is off or has nothing to limit costs nothing.
  double wanted = HUGE_VAL;
  limit = NONE;
  auto consider = [&](double dt, Limit which) {
    if (dt < wanted) wanted = dt, limit = which;
  };
  if (pd_safety > 0.0 && pd_model) consider(pd_safety * pd_model->stable_time_step(), PD);
  if (contact_steps > 0.0)
    for (ContactStepLimit *law : contact_laws) consider(law->contact_time_step(contact_steps), CONTACT);
  if (max_move > 0.0) consider(displacement_limit(), DISPLACEMENT);
  last_wanted = wanted;

  double dt = wanted;
  if (dt > dtmax) dt = dtmax, limit = DTMAX;
  if (wanted == HUGE_VAL) check_unlimited_step(dt);
  if (dtmin > 0.0 && dt < dtmin) {
    // The scene asks for a smaller step than allowed: say so, do not hide it.
    if (comm->me == 0 && (dtmin_hits < 10 || dtmin_hits % 1000 == 0))
      error->warning(FLERR, "fix pdem/adapt: step {}: time step held at dtmin = {} although the {} limit asks "
                            "for {}{}", update->ntimestep, dtmin,
                     limit == PD ? "PD stability" : limit == CONTACT ? "contact" : "displacement", wanted,
                     dtmin_hits == 9 ? " (further warnings only every 1000th time)" : "");
    dtmin_hits++;
    dt = dtmin, limit = DTMIN;
  }
  if (dt == update->dt) return;

  // The sequence of fix dt/reset: keep elapsed time exact, then tell everything that caches dt.
  update->update_time();
  update->dt = dt;
  update->dt_default = 0;
  if (force->pair) force->pair->reset_dt();
  for (auto &ifix : modify->get_fix_list()) ifix->reset_dt();
  output->reset_dt();
}

// The restart record: its layout version, the ceiling in use (the deck's timestep when no dtmax
// was given: after read_restart the timestep is the adaptive step of the moment, not the ceiling).
void FixAdaptiveTimeStep::write_restart(FILE *fp)
{
  const double state[2] = {1.0, dtmax};
  write_global_restart(comm->me, fp, state, 2);
}

void FixAdaptiveTimeStep::restart(char *buf)
{
  const auto *state = reinterpret_cast<const double *>(buf);
  if (state[0] != 1.0) {
    if (comm->me == 0)
      error->warning(FLERR, "fix pdem/adapt: restart record of an unknown layout ({}) ignored", state[0]);
    return;
  }
  if (!dtmax_given && state[1] > 0.0) dtmax = state[1];
  // LAMMPS keeps the elapsed time as the time at the last change of dt plus the steps since; a
  // restart file written during a run holds both, but the next run's Integrate::init moves the
  // step of the last change to the current step without adding the steps since. Bringing the time
  // up to date now, with LAMMPS's own update, gives them back. When anything between read_restart
  // and this fix already did (timestep, reset_timestep), the steps since are 0 and this adds 0.
  update->update_time();
}

double FixAdaptiveTimeStep::compute_scalar() { return update->dt; }

void *FixAdaptiveTimeStep::extract(const char *name, int &dim)
{
  dim = 0;
  if (strcmp(name, "pd") == 0) return &pd_safety;
  if (strcmp(name, "contact") == 0) return &contact_steps;
  return nullptr;
}

double FixAdaptiveTimeStep::compute_vector(int n)
{
  if (n == 0) return update->dt;
  if (n == 1) return limit;
  if (n == 2) return elapsed_time();
  // Progress towards until, and the wall time left at the pace of this run so far: a run of
  // ceil(T / dtmin) steps ended by until makes LAMMPS's own cpuremain meaningless. Each rank
  // reports its own clock, as cpuremain does.
  if (stop_time < 0.0) return 0.0;
  const double now = elapsed_time(), share = now >= stop_time ? 1.0 : now / stop_time;
  if (n == 3) return share;
  const double done = now - run_start_time;
  if (!(done > 0.0) || share >= 1.0) return 0.0;
  return (platform::walltime() - run_start_wall) * (stop_time - now) / done;
}

}    // namespace PDEM
