#include "lammps_session.h"

#include <gtest/gtest.h>

using PDEM::test::LammpsSession;

TEST(PairPMB, Placeholder) { LammpsSession lmp; }
