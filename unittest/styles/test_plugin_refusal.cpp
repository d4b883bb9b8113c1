// A plugin built for another LAMMPS version must refuse to load. This runs in its own process:
// LAMMPS keeps loaded plugins registered process-wide, so no PDEM plugin may have been loaded before.
#include "lammps_session.h"

#include <gtest/gtest.h>

using PDEM::test::LammpsSession;

TEST(Plugin, RefusesAForeignLammpsVersion)
{
  LammpsSession lmp("");
  const std::string err = lmp.error_of("plugin load " PDEM_WRONG_VERSION_PLUGIN_FILE);
  EXPECT_NE(err.find("was compiled for LAMMPS"), std::string::npos) << err;
  EXPECT_NE(err.find("refuses to load"), std::string::npos) << err;
  // Nothing of the refused plugin was registered.
  const std::string later = lmp.error_of("units si\natom_style peri\nregion b block 0 1 0 1 0 1\n"
                                         "create_box 1 b\npair_style pdem/pmb 0.003");
  EXPECT_NE(later.find("Unrecognized pair style"), std::string::npos) << "[" << later << "]";
}

