// fix pdem/wall: Hertz–Mindlin contact of DEM spheres or PD points with a rigid, fixed wall (planes
// normal to an axis, or the inside of a z cylinder), with the law of pair pdem/hertz/mindlin
// (laws/hertz_mindlin.h) and the geometry of laws/wall_geometry.h. Doc: doc/fix_pdem_wall.md.
#ifndef PDEM_FIX_WALL_H
#define PDEM_FIX_WALL_H

#include "fix.h"

#include "contact/contact_model.h"

#include "laws/wall_geometry.h"

#include <vector>

namespace PDEM {

class FixWall : public LAMMPS_NS::Fix, public ContactStepLimit {
 public:
  FixWall(LAMMPS_NS::LAMMPS *, int, char **);
  ~FixWall() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_vector(int) override;

  // Largest step that resolves every contact with the walls (collective; laws::contact_step_limit).
  double contact_time_step(double steps) override;

  // Contact history per atom and wall: it migrates with the atom and goes into restart files.
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;

 private:
  enum class Shape { PLANE, ZCYLINDER };
  Shape shape = Shape::PLANE;
  int axis = 2;                       // plane normal: 0 x, 1 y, 2 z
  struct Plane {
    double at;
    int side;    // +1: the body lies above (lo wall), -1: below (hi wall)
  };
  std::vector<Plane> planes;          // one or two
  double cylinder_radius = 0.0;

  // The wall's material and the contact's coefficients (one set for every type the group holds).
  double wall_E = 0.0, wall_nu = 0.0, wall_G = 0.0;
  double restitution = -1.0, damping = -1.0, tangential_damping = -1.0;
  double friction = 0.0, rolling = 0.0;
  bool limit_damping = false;

  // Derived at init, per type.
  std::vector<double> e_star, g_star;
  std::vector<char> pd_type;          // PD points: no spin, no torque (as in the pair style)
  double psi_n = 0.0, psi_t = 0.0;

  int walls() const { return shape == Shape::PLANE ? static_cast<int>(planes.size()) : 1; }
  int values_per_wall() const { return (friction > 0.0 ? 3 : 0) + (rolling > 0.0 ? 3 : 0); }
  int history_width = 0;              // walls() * values_per_wall()
  double **history = nullptr;
  int nmax = 0;

  // Force on the walls summed over the group's local atoms, and contacts, since the last step.
  double wall_force[4] = {0.0, 0.0, 0.0, 0.0};
  double wall_force_all[4] = {0.0, 0.0, 0.0, 0.0};
  bool force_reduced = false;

  bool in_setup = false;
  template <bool DAMP, bool FRICTION, bool ROLLING, bool PULL_ALLOWED> void apply_walls();
  laws::WallContact geometry_of(int wall, const double *x, double r, laws::ContactGeometry &g) const;
  [[noreturn]] void crossed(int i, int wall) const;
};

}    // namespace PDEM

#endif
