#include "pd/bonded_model.h"

#include <map>

namespace PDEM {

namespace {
// One entry per LAMMPS instance (a process may run several, as the test harness does).
std::map<LAMMPS_NS::LAMMPS *, BondedModel *> &registry()
{
  static std::map<LAMMPS_NS::LAMMPS *, BondedModel *> models;
  return models;
}
}    // namespace

BondedModel *BondedModel::of(LAMMPS_NS::LAMMPS *lmp)
{
  const auto it = registry().find(lmp);
  return it == registry().end() ? nullptr : it->second;
}

BondedModel::~BondedModel() noexcept(false) { unregister_model(); }

BondedModel *BondedModel::register_model(LAMMPS_NS::LAMMPS *lmp)
{
  auto &entry = registry()[lmp];
  if (entry == nullptr) {
    entry = this;
    registered_in = lmp;
  }
  return entry;
}

void BondedModel::unregister_model()
{
  if (!registered_in) return;
  const auto it = registry().find(registered_in);
  if (it != registry().end() && it->second == this) registry().erase(it);
  registered_in = nullptr;
}

}    // namespace PDEM
