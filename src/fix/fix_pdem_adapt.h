// fix ID group pdem/adapt N keyword value ...: every N steps, set the time step to the smallest of
// the PD stability limit, the contact resolution and a displacement limit, clamped to
// [dtmin, dtmax]. Doc: doc/fix_pdem_adapt.md.
#ifndef PDEM_FIX_ADAPT_H
#define PDEM_FIX_ADAPT_H

#include "fix.h"

#include <vector>

namespace PDEM {

class BondedModel;
class ContactStepLimit;

class FixAdaptiveTimeStep : public LAMMPS_NS::Fix {
 public:
  FixAdaptiveTimeStep(LAMMPS_NS::LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  void post_run() override;
  double compute_scalar() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  // "pd" and "contact": the safety factor and the steps per contact, 0 when that criterion is off
  // (the pair styles ask before warning about a step that the fix may not be limiting).
  void *extract(const char *, int &) override;

  // Global vector: [1] dt, [2] which limit set it, [3] elapsed time, [4] share of `until` reached,
  // [5] estimated wall seconds until `until` (0 without until). Which limit set the last step:
  enum Limit { NONE = 0, PD = 1, CONTACT = 2, DISPLACEMENT = 3, DTMAX = 4, DTMIN = 5 };

 private:
  double pd_safety = 0.8;          // fraction of the Silling-Askari limit; 0 = criterion off
  double contact_steps = 50.0;     // steps per contact half period; 0 = off
  double max_move = 0.1;           // fraction of a radius (or PD spacing) per step; 0 = off
  double dtmin = 0.0, dtmax = 0.0; // 0 = no bound (dtmax defaults to the deck's timestep)
  bool dtmax_given = false;        // dtmax from the fix command, not from the deck's timestep
  int adapt_every = 1;             // N: steps between adaptations (nevery is 1 with until)
  // until: the run ends after the step at which the elapsed time reaches this (s); < 0 = no end.
  // It replaces 'fix halt 1 v_time >= T', which would schedule the energy computes for every step.
  double stop_time = -1.0;
  bool stopped_run = false;
  double run_start_wall = 0.0, run_start_time = 0.0;    // this run's start: wall clock, elapsed time
  int limit = NONE;
  double last_wanted = 0.0;        // the step the criteria asked for, before clamping
  LAMMPS_NS::bigint dtmin_hits = 0;

  BondedModel *pd_model = nullptr;
  // The contact laws whose contacts the step resolves: the contact pair style, fix pdem/wall.
  std::vector<ContactStepLimit *> contact_laws;

  void adapt();
  double displacement_limit() const;
  void check_unlimited_step(double dt) const;
  double elapsed_time() const;
};

}    // namespace PDEM

#endif
