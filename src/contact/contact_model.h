// What the rest of the plugin may know about contact: the step that resolves a contact law's
// contacts (fix pdem/adapt asks every ContactStepLimit: the contact pair style and fix pdem/wall),
// and the contact pair style's materials and sphere contact forces (fix pdem/wall, compute
// pdem/fields/atom) through ContactModel::of(lmp), without the concrete class. Doc:
// doc/architecture.md.
#ifndef PDEM_CONTACT_MODEL_H
#define PDEM_CONTACT_MODEL_H

#include "common/instance_registry.h"
#include "lmptype.h"

#include <vector>

namespace PDEM {

class ContactStepLimit {
 public:
  virtual ~ContactStepLimit() noexcept(false) = default;
  // Largest step that resolves every contact of this law (collective); HUGE_VAL without contacts.
  virtual double contact_time_step(double steps) = 0;
};

class ContactModel : public ContactStepLimit, public RegisteredPerInstance<ContactModel> {
 public:
  // ContactModel::of(lmp): the contact pair style of this instance (alone or a sub-style of a
  // hybrid), or nullptr. It registers itself while it exists.
  ~ContactModel() noexcept(false) override = default;

  // The material a pair_coeff line gave a type (G from E and nu unless given); false if none.
  virtual bool type_material(int type, double &E, double &nu, double &G) const = 0;

  // Force each local atom receives from DEM spheres (partners of a type that is not a PD type),
  // 3 values per local atom. Recorded only while asked for: a compute asks in its init(), for that
  // run; the values belong to step sphere_contact_force_step().
  virtual void request_sphere_contact_force() = 0;
  virtual const std::vector<double> &sphere_contact_force() const = 0;
  virtual LAMMPS_NS::bigint sphere_contact_force_step() const = 0;

 protected:
  ContactModel *register_model(LAMMPS_NS::LAMMPS *lmp) { return RegisteredPerInstance::register_model(lmp, this); }
};

}    // namespace PDEM

#endif
