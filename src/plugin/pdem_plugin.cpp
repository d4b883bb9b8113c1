// Entry point of pdemplugin.so: refuses a foreign LAMMPS version, then registers every PDEM style.
#include "plugin_abi.h"

#include "lammps.h"
#include "error.h"
#include "utils.h"

#include "contact/fix_pdem_contacts.h"
#include "contact/fix_pdem_wall.h"
#include "contact/pair_pdem_hertz_mindlin.h"
#include "contact/pair_pdem_short_range.h"
#include "fix/fix_pdem_adapt.h"
#include "fix/fix_pdem_damage.h"
#include "fix/fix_pdem_guard.h"
#include "analysis/compute_pdem_damage_atom.h"
#include "analysis/compute_pdem_fields_atom.h"
#include "analysis/compute_pdem_fragments.h"
#include "pd/fix_pdem_bonds.h"
#include "pd/pair_pdem_lps.h"
#include "pd/pair_pdem_pmb.h"

#include <string>

using namespace LAMMPS_NS;

namespace {

// LAMMPS's two creator signatures: pair styles take the instance, fixes and computes its arguments too.
template <class Style> void *create(void *lmp) { return new Style(static_cast<LAMMPS *>(lmp)); }
template <class Style> void *create(void *lmp, int narg, char **arg)
{
  return new Style(static_cast<LAMMPS *>(lmp), narg, arg);
}

struct StyleEntry {
  const char *style;
  const char *name;
  const char *info;
  pdem_creator_lmp *create_lmp;
  pdem_creator_args *create_args;
};

const StyleEntry pdem_styles[] = {
    {"pair", "pdem/pmb", "PDEM bond-based PMB peridynamics with damage", create<PDEM::PairPMB>, nullptr},
    {"pair", "pdem/lps", "PDEM state-based linear peridynamic solid (any Poisson ratio) with damage",
     create<PDEM::PairLPS>, nullptr},
    {"fix", "PDEM/BONDS", "PDEM bond families (internal, created by pair pdem/pmb)", nullptr,
     create<PDEM::FixBonds>},
    {"pair", "pdem/hertz/mindlin", "PDEM Hertz-Mindlin contact with damping, friction, rolling",
     create<PDEM::PairHertzMindlin>, nullptr},
    {"fix", "PDEM/CONTACTS", "PDEM contact history (internal, created by pair pdem/hertz/mindlin)", nullptr,
     create<PDEM::FixContacts>},
    {"pair", "pdem/short/range", "PDEM short-range repulsive force between PD points (the PD-SRRFM baseline)",
     create<PDEM::PairShortRange>, nullptr},
    {"fix", "pdem/wall", "PDEM Hertz-Mindlin contact with rigid walls (planes, z cylinder)", nullptr,
     create<PDEM::FixWall>},
    {"fix", "pdem/adapt", "PDEM adaptive time step (PD stability, contact resolution, displacement)", nullptr,
     create<PDEM::FixAdaptiveTimeStep>},
    // pdem/output says what the fix is (an HDF5 + XDMF writer); pdem/damage, its first name, stays.
    {"fix", "pdem/output", "PDEM damage and field output (HDF5 + XDMF)", nullptr, create<PDEM::FixDamageOutput>},
    {"fix", "pdem/damage", "PDEM damage and field output (HDF5 + XDMF), also named pdem/output", nullptr,
     create<PDEM::FixDamageOutput>},
    {"fix", "pdem/guard", "PDEM guard: stop on non-finite positions, velocities or forces", nullptr,
     create<PDEM::FixGuard>},
    {"compute", "pdem/damage/atom", "PDEM per-point damage", nullptr, create<PDEM::ComputeDamageAtom>},
    {"compute", "pdem/fields/atom", "PDEM per-point deformation gradient, strain, stress, contact force", nullptr,
     create<PDEM::ComputeFieldsAtom>},
    {"compute", "pdem/fragments", "PDEM fragments: bodies over intact bonds, their masses, eroded mass", nullptr,
     create<PDEM::ComputeFragments>},
};

}    // namespace

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto *host = static_cast<LAMMPS *>(lmp);
  const int host_version = lammps_version(lmp);

  // Class layouts change between LAMMPS versions; LAMMPS itself only logs a mismatch.
  if (host_version != PDEM_HOST_NUM_VERSION)
    host->error->all(FLERR,
                     "PDEM {} was compiled for LAMMPS {} (version id {}) but this LAMMPS is version "
                     "id {}: class layouts differ between versions, so PDEM refuses to load. "
                     "Rebuild PDEM against this LAMMPS (README.md, 'Using your own LAMMPS')",
                     PDEM_VERSION, PDEM_HOST_VERSION_STRING, PDEM_HOST_NUM_VERSION, host_version);

  auto register_style = reinterpret_cast<lammpsplugin_regfunc>(regfunc);
  for (const auto &entry : pdem_styles) {
    lammpsplugin_t plugin{};
    plugin.version = host->version;
    plugin.style = entry.style;
    plugin.name = entry.name;
    plugin.info = entry.info;
    plugin.author = "PDEM developers";
    if (entry.create_lmp)
      plugin.creator.v1 = entry.create_lmp;
    else
      plugin.creator.v2 = entry.create_args;
    plugin.handle = handle;
    register_style(&plugin, lmp);
  }
  utils::logmesg(host, "PDEM {} (hybrid peridynamics-DEM) loaded, built for LAMMPS {}\n", PDEM_VERSION,
                 PDEM_HOST_VERSION_STRING);
}
