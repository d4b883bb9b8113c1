// The plugin as LAMMPS sees it: registration, refusal of a foreign LAMMPS version, unloading.
#include "lammps_session.h"

#include "library.h"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

using PDEM::test::LammpsSession;

namespace {

const char *small_pd_scene = R"(
units si
atom_style peri
atom_modify map array
boundary s s s
lattice sc 0.001
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 box
set group all volume 1e-9
set group all mass 2.2e-6
pair_style pdem/pmb 0.0030001
pair_coeff 1 1 E 22.35e9 rho 2200 s0 5e-4
compute dmg all pdem/damage/atom
fix nve all nve
timestep 1e-8
)";

}    // namespace

// Every style doc/index.md lists is known to LAMMPS once the plugin is loaded (the session loads
// it), and one that does not exist is not; the small PD scene then runs with two of them.
TEST(Plugin, RegistersEveryStyle)
{
  LammpsSession lmp;
  const std::vector<std::pair<const char *, const char *>> styles = {
      {"pair", "pdem/pmb"},          {"pair", "pdem/hertz/mindlin"}, {"fix", "pdem/adapt"},
      {"fix", "pdem/output"},        {"fix", "pdem/damage"},         {"fix", "pdem/guard"},
      {"fix", "pdem/wall"},          {"pair", "pdem/short/range"},
      {"fix", "PDEM/BONDS"},         {"fix", "PDEM/CONTACTS"},       {"compute", "pdem/damage/atom"},
      {"compute", "pdem/fields/atom"}, {"compute", "pdem/fragments"}};
  for (const auto &[category, name] : styles)
    EXPECT_EQ(lammps_has_style(lmp.handle(), category, name), 1) << category << " " << name;
  EXPECT_EQ(lammps_has_style(lmp.handle(), "pair", "pdem/none"), 0) << "the check can fail";
  lmp.run(small_pd_scene);
  lmp.run("run 0");
  EXPECT_EQ(lmp.thermo("atoms"), 125.0);    // 5 x 5 x 5 lattice sites of the block, both faces included
}

TEST(Plugin, UnloadingThePairStyleLeavesLammpsUsable)
{
  LammpsSession lmp;
  lmp.run(small_pd_scene);
  lmp.run("run 10");
  lmp.run("uncompute dmg\nplugin unload pair pdem/pmb");
  // The pair style is reset to none; LAMMPS goes on with a stock style.
  lmp.run("pair_style zero 0.001\npair_coeff * *\nrun 10");
  EXPECT_EQ(lmp.thermo("step"), 20);
}

TEST(Plugin, UnloadingTheComputeAndBondStorageLeavesLammpsUsable)
{
  LammpsSession lmp;
  lmp.run(small_pd_scene);
  lmp.run("compute maxdmg all reduce max c_dmg\nthermo_style custom step pe c_maxdmg\nrun 10");
  lmp.run("plugin unload compute pdem/damage/atom");
  lmp.run("thermo_style one\nuncompute maxdmg\nrun 5");
  lmp.run("plugin unload fix PDEM/BONDS");
  // The families are gone with their fix: the pair style must say so, not rebuild them silently.
  const std::string err = lmp.error_of("run 5");
  EXPECT_NE(err.find("PDEM_BONDS"), std::string::npos) << err;
  lmp.run("pair_style zero 0.001\npair_coeff * *\nrun 5");
  EXPECT_EQ(lmp.thermo("step"), 20);
}
