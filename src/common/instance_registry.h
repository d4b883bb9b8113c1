// One registered object per LAMMPS instance and interface (a process may run several instances, as
// the test harness does): the style that implements an interface (BondedModel, ContactModel)
// registers itself while it exists, and consumers find it with Model::of(lmp) without knowing
// the concrete class. Header-only; each Model has its own table.
#ifndef PDEM_COMMON_INSTANCE_REGISTRY_H
#define PDEM_COMMON_INSTANCE_REGISTRY_H

#include <map>

namespace LAMMPS_NS {
class LAMMPS;
}

namespace PDEM {

template <class Model> class RegisteredPerInstance {
 public:
  // The registered object of this instance, or nullptr.
  static Model *of(LAMMPS_NS::LAMMPS *lmp)
  {
    const auto it = registry().find(lmp);
    return it == registry().end() ? nullptr : it->second;
  }

 protected:
  // noexcept(false) as LAMMPS_NS::Pair's, which the registered styles also derive from.
  virtual ~RegisteredPerInstance() noexcept(false) { unregister_model(); }

  // Registers `self` unless another object holds the entry; returns the one registered.
  Model *register_model(LAMMPS_NS::LAMMPS *lmp, Model *self)
  {
    auto &entry = registry()[lmp];
    if (entry == nullptr) {
      entry = self;
      registered_in = lmp;
      registered = self;
    }
    return entry;
  }
  void unregister_model()
  {
    if (!registered_in) return;
    const auto it = registry().find(registered_in);
    if (it != registry().end() && it->second == registered) registry().erase(it);
    registered_in = nullptr;
    registered = nullptr;
  }

 private:
  LAMMPS_NS::LAMMPS *registered_in = nullptr;
  Model *registered = nullptr;
  static std::map<LAMMPS_NS::LAMMPS *, Model *> &registry()
  {
    static std::map<LAMMPS_NS::LAMMPS *, Model *> models;
    return models;
  }
};

}    // namespace PDEM

#endif
