// Guards against silent garbage: fix pdem/guard stops on non-finite values, naming atom and step;
// pair pdem/hertz/mindlin warns about an extreme overlap, naming the pair and step.
#include "lammps_session.h"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <string>

using PDEM::test::LammpsSession;
using PDEM::test::scratch_path;

namespace {

std::string two_spheres(double v, double dt)
{
  // R = 10 mm, 0.2 mm apart.
  return PDEM::test::two_sphere_scene(0.01, 2e-4, v, "pair_style pdem/hertz/mindlin\npair_coeff * * E 206e9 nu 0.28") +
      fmt::format("timestep {}\n", dt);
}

}    // namespace

TEST(Stability, GuardStopsOnANonFiniteForceNamingAtomAndStep)
{
  LammpsSession lmp;
  lmp.run(two_spheres(1.0, 1e-7) + "fix g all pdem/guard 1\nrun 5");
  // An infinite external force on atom 2 from step 6 on.
  const std::string err = lmp.error_of("variable big atom (id==2)*1e308*10\nfix push all addforce v_big 0 0\nrun 5");
  // The force turns infinite in the set-up of the second run (step 5); the guard, checking after the
  // integrators moved the atoms, stops at step 6 on the velocity it produced, before LAMMPS's own
  // re-neighbouring check would fail with an anonymous "Non-numeric atom coords".
  EXPECT_NE(err.find("fix pdem/guard: step 6: atom 2 has a non-finite"), std::string::npos) << err;
}

TEST(Stability, GuardRejectsBadArguments)
{
  PDEM::test::expect_errors(two_spheres(1.0, 1e-7), {
      {"fix g all pdem/guard", "expected 'fix ID group pdem/guard N'"},
      {"fix g all pdem/guard 0", "expected 'fix ID group pdem/guard N'"},
      {"fix g all pdem/guard often", "expected 'fix ID group pdem/guard N'"},
  });
}

// A fixed step far too large for a 100 m/s steel impact (dt = 1e-4 s: 1 cm per step): the spheres
// run deep into each other and the contact style says so, once, naming the pair and the step.
TEST(Stability, ExtremeOverlapIsReportedNamingThePair)
{
  const std::string log = scratch_path("overlap.log");
  LammpsSession lmp;
  // The spheres then fly out of the box: let LAMMPS drop them rather than stop.
  lmp.run(two_spheres(100.0, 1e-4) + "thermo_modify lost ignore\nlog " + log + "\nrun 3\nlog none");
  if (LammpsSession::world_rank() != 0) return;
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("pair pdem/hertz/mindlin: step"), std::string::npos) << text;
  EXPECT_NE(text.find("atoms 1 and 2 overlap by"), std::string::npos) << text;
  size_t count = 0;
  for (size_t at = text.find("overlap by"); at != std::string::npos; at = text.find("overlap by", at + 1)) count++;
  EXPECT_EQ(count, 1u) << "once per run (per rank), then suppressed";
}
