// What the rest of the plugin may know about a bonded PD material model (pair pdem/pmb today, a
// state-based law tomorrow): its horizon and PD types, its intact bonds with their forces, its
// stable time step and its bond storage. Computes, fixes and the contact style talk to this
// interface and never to a concrete pair class. Doc: doc/architecture.md.
#ifndef PDEM_PD_BONDED_MODEL_H
#define PDEM_PD_BONDED_MODEL_H

#include "common/instance_registry.h"
#include "lmptype.h"

#include <functional>

namespace LAMMPS_NS {
class LAMMPS;
}

namespace PDEM {

class FixBonds;

class BondedModel : public RegisteredPerInstance<BondedModel> {
 public:
  // One intact bond as consumers see it: i local, j local or ghost. A bond between two local points
  // is visited once and stands for both ends (acts_on_j); a bond to a ghost is visited from its
  // local end only.
  struct BondView {
    int i, j;
    bool acts_on_j;
    int slot_i;                 // position of j in i's family (FixBonds arrays)
    double ref_length;          // xi
    double weight_for_i;        // beta V_j: j's share of i's family volume
    double weight_for_j;        // beta V_i
    double force_per_length;    // force on i per unit of (x_j - x_i), N/m
  };

  // BondedModel::of(lmp): the model of this LAMMPS instance, or nullptr when the pair style (alone
  // or a sub-style of a hybrid) is not bonded. A bonded style registers itself while it exists.

  ~BondedModel() noexcept(false) override = default;

  virtual const char *style_name() const = 0;    // for messages: "pdem/pmb"
  virtual double horizon_length() const = 0;
  virtual bool is_pd_type(int type) const = 0;
  // The micromodulus c of a bond between types i and j (force per unit stretch, length and volume
  // squared, N/m^6), valid once the style has been initialised for a run.
  virtual double micromodulus_of(int itype, int jtype) const = 0;
  // Every intact bond at the positions of the last force evaluation; nothing before the first run.
  virtual void for_each_intact_bond(const std::function<void(const BondView &)> &visit) const = 0;
  // The material's stable time step, min over the local points (collective). A model may cache it
  // between list changes.
  virtual double stable_time_step() = 0;
  // The family storage (nullptr before the style's first init).
  virtual FixBonds *bond_storage() const = 0;

 protected:
  // Called by the style's constructor (the destructor unregisters). A second bonded style in one
  // instance is an error the style reports from init_style(): register_model() returns the one
  // already there.
  BondedModel *register_model(LAMMPS_NS::LAMMPS *lmp) { return RegisteredPerInstance::register_model(lmp, this); }
};

}    // namespace PDEM

#endif
