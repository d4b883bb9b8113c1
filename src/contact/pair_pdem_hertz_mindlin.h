// pair_style pdem/hertz/mindlin: Hertz normal force, Mindlin tangential stick-slip with Coulomb
// friction, viscous damping and optional rolling resistance between spheres (DEM spheres and PD
// points seen as spheres of their contact radius). The law of one contact is laws/hertz_mindlin.h;
// this class is the LAMMPS glue. Doc: doc/pair_pdem_hertz_mindlin.md.
#ifndef PDEM_PAIR_HERTZ_MINDLIN_H
#define PDEM_PAIR_HERTZ_MINDLIN_H

#include "pair.h"

#include "contact/contact_model.h"

#include <map>
#include <vector>

namespace PDEM {

class FixContacts;
class FixBonds;

class PairHertzMindlin : public LAMMPS_NS::Pair, public ContactModel {
 public:
  explicit PairHertzMindlin(LAMMPS_NS::LAMMPS *);
  ~PairHertzMindlin() noexcept(false) override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void setup() override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  void reset_dt() override {}    // dt is read from update->dt every step, never cached
  double memory_usage() override;

  // Largest step that resolves every contact (collective): touching pairs by `steps` steps per
  // half period pi sqrt(m*/K_n); approaching pairs so that the first step in contact overlaps at
  // most D_max/steps (D_max: Hertz peak overlap at the closing speed); and no atom that touches
  // anything moving more than half the neighbor skin per step. HUGE_VAL without contacts.
  double contact_time_step(double steps) override;

  static constexpr const char *contacts_fix_id = "PDEM_CONTACTS";

  // ContactModel: walls (fix pdem/wall) meet a type's atoms with its material.
  bool type_material(int type, double &E, double &nu, double &G) const override;

  void request_sphere_contact_force() override { want_sphere_force = true; }
  const std::vector<double> &sphere_contact_force() const override { return sphere_force; }
  LAMMPS_NS::bigint sphere_contact_force_step() const override { return sphere_force_step; }

 private:
  bool limit_damping = false;    // clamp the total normal force at >= 0
  // The paper's form (Walayat et al. 2023, eqs. 14, 19, 24): an atom's contact force and torque are
  // the sum over its touching partners divided by their number. Not momentum-conserving.
  bool partner_average = false;

  // Per type (index 1..ntypes); NaN where not given.
  double *youngs = nullptr, *poisson = nullptr, *shear = nullptr;
  // Per type pair as given; NaN = mix from the two types.
  double **restitution_in = nullptr, **damping_in = nullptr, **tangential_damping_in = nullptr;
  double **friction_in = nullptr, **rolling_in = nullptr;
  // Derived per type pair.
  double **e_star = nullptr, **g_star = nullptr, **psi_n = nullptr, **psi_t = nullptr;
  double **friction = nullptr, **rolling = nullptr;
  double *max_radius = nullptr;

  bool any_damping = false, any_friction = false, any_rolling = false;
  // Damping ratio of a clamped contact (limit_damping) per restitution: an integration of about
  // 25 ms, kept across the runs of a deck (a deck of `run 1` loops calls init_one every step).
  std::map<double, double> clamped_psi_of_restitution;
  double clamped_damping_ratio(double e);
  int history_size = 0;    // doubles per contact: tangential (3) + rolling (3)
  FixContacts *contacts = nullptr;
  FixBonds *bonds = nullptr;    // pdem/pmb's families, to skip bonded PD-PD pairs
  static constexpr double extreme_overlap = 0.5;    // of the smaller radius: warn
  bool overlap_warned = false;
  // A fixed step too large for the contacts is warned about once a run (check_fixed_time_step).
  static constexpr double warn_below_steps = 10.0;
  static constexpr int check_every = 100;
  bool fixed_step_warned = false;
  void check_fixed_time_step();
  bool want_sphere_force = false;
  std::vector<double> sphere_force;
  LAMMPS_NS::bigint sphere_force_step = -1;
  std::vector<char> pd_type;    // per type: has pdem/pmb coefficients (a PD point)
  [[noreturn]] void coincident_centres(int i, int j);
  void warn_overlap(int i, int j, double D);

  void allocate();
  void derive_pair(int i, int j);
  bool touches_any(int type) const;    // some pair with this type is set explicitly
  bool joined_by_intact_bond(int i, int j) const;    // PD points with an intact bond (i local)

  // The pairs a contact can join: the neighbor list less the PD pairs joined by an intact bond
  // (they interact through the bond and never touch). Inside an intact PD body the contact cutoff
  // (2 r + skin) lies within the horizon, so this list is nearly empty and the step pays for
  // contacts, not for lattice neighbours. Rebuilt when the neighbor list is; a bond that breaks in
  // between adds its pair (FixBonds::breaks_since_look). Entries follow the list's ilist order.
  struct Candidates {
    std::vector<int> first;     // entry ii: partners[first[ii] .. first[ii + 1])
    std::vector<int> partners;  // local or ghost indices, special bits stripped
    std::vector<int> entry_of;  // local atom -> its entry, or -1
    LAMMPS_NS::bigint built_at_call = -1, built_at_step = -1;    // neighbor->ncalls, lastcall
    bool valid = false;
  } candidates;
  bool filters_bonds() const;
  void refresh_candidates(bool rebuild);
  void rebuild_candidates();
  void add_broken_pairs();
  void candidates_of(int ii, int i, const int *&partners, int &count) const;
  // PULL_ALLOWED: the damped normal force may turn tensile at the end of a contact (limit_damping no).
  // AVERAGE: partner_average.
  template <bool DAMP, bool FRICTION, bool ROLLING, bool PULL_ALLOWED, bool AVERAGE> void eval(int eflag, int vflag);
};

}    // namespace PDEM

#endif
