// Wall contact geometry (laws/wall_geometry.h): normals, overlaps and lever arms by hand.
#include "laws/wall_geometry.h"

#include <gtest/gtest.h>

using namespace PDEM::laws;

TEST(WallGeometry, PlanesOnEitherSide)
{
  ContactGeometry g;
  const double x[3] = {0.3, -0.2, 1.004};
  // A floor at z = 1: the ball of radius 0.01 overlaps it by 0.006, normal +z.
  ASSERT_EQ(plane_wall_geometry(x, 0.01, 2, 1.0, +1, g), WallContact::TOUCHING);
  EXPECT_DOUBLE_EQ(g.D, 0.006);
  EXPECT_EQ(g.n[2], 1.0);
  EXPECT_EQ(g.n[0], 0.0);
  EXPECT_DOUBLE_EQ(g.a_i, 0.007);    // r - D/2: the contact point halfway into the overlap
  // A ceiling at z = 1.01 over it: 0.004 overlap, normal -z.
  ASSERT_EQ(plane_wall_geometry(x, 0.01, 2, 1.01, -1, g), WallContact::TOUCHING);
  EXPECT_NEAR(g.D, 0.004, 1e-15);
  EXPECT_EQ(g.n[2], -1.0);
  // An x wall far away, and one through the centre.
  EXPECT_EQ(plane_wall_geometry(x, 0.01, 0, 0.0, +1, g), WallContact::APART);
  EXPECT_EQ(plane_wall_geometry(x, 0.01, 0, 0.3, +1, g), WallContact::CROSSED);
  EXPECT_EQ(plane_wall_geometry(x, 0.01, 0, 0.4, +1, g), WallContact::CROSSED);
}

TEST(WallGeometry, InsideAZCylinder)
{
  ContactGeometry g;
  // At (0.6, 0.8) from the axis (distance 1) in a cylinder of radius 1.005: overlap 0.005 for r 0.01,
  // normal pointing back to the axis.
  const double x[3] = {0.6, 0.8, 5.0};
  ASSERT_EQ(zcylinder_wall_geometry(x, 0.01, 0.0, 0.0, 1.005, g), WallContact::TOUCHING);
  EXPECT_NEAR(g.D, 0.005, 1e-15);
  EXPECT_DOUBLE_EQ(g.n[0], -0.6);
  EXPECT_DOUBLE_EQ(g.n[1], -0.8);
  EXPECT_EQ(g.n[2], 0.0);
  EXPECT_EQ(zcylinder_wall_geometry(x, 0.01, 0.0, 0.0, 2.0, g), WallContact::APART);
  EXPECT_EQ(zcylinder_wall_geometry(x, 0.01, 0.0, 0.0, 0.9, g), WallContact::CROSSED);
  // On the axis: apart unless the ball is wider than the cylinder.
  const double on_axis[3] = {0.0, 0.0, 0.0};
  EXPECT_EQ(zcylinder_wall_geometry(on_axis, 0.01, 0.0, 0.0, 1.0, g), WallContact::APART);
  EXPECT_EQ(zcylinder_wall_geometry(on_axis, 2.0, 0.0, 0.0, 1.0, g), WallContact::CROSSED);
}
