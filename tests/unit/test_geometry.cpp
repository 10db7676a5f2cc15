// The rig's geometry: the tube, the gap and the base as separate load paths.
#include <gtest/gtest.h>

#include <cmath>

#include "rig/geometry.hpp"

namespace {

TEST(RigGeometry, TubeHangsAboveTheBaseAsItsOwnLoadPath) {
  sim::MaterialTable t;
  t.add_material({"pmma", 3e9, 0.4, 1180});
  t.add_material({"steel", 200e9, 0.3, 7800});
  rig::RigGeometry g;
  const auto walls = rig::rig_walls(g, t);
  ASSERT_EQ(walls.size(), 2u);
  EXPECT_EQ(walls[0].name, "base");
  EXPECT_EQ(walls[1].name, "tube");
  EXPECT_DOUBLE_EQ(walls[1].radius, 0.026);
  EXPECT_DOUBLE_EQ(walls[1].axial_min, 0.0005);
  common::Vec3 n;
  // A grain resting on the base at the wall corner touches the base and the
  // tube; one centred in the gap below the tube's end does not touch the tube.
  EXPECT_LT(walls[1].surface_gap({0.0241, 0, 0.002}, 0.002, n), 0.0);
  EXPECT_GT(walls[1].surface_gap({0.0241, 0, 0.0004}, 0.002, n), 1e10);
  EXPECT_DOUBLE_EQ(rig::roughness_friction(rig::parse_roughness("P40")), 0.8);
  g.roughness = rig::Roughness::P120;
  EXPECT_DOUBLE_EQ(g.wall_friction_value(), 0.6);
  g.wall_friction = 0.5;
  EXPECT_DOUBLE_EQ(g.wall_friction_value(), 0.5);
  EXPECT_THROW(rig::parse_roughness("P80"), std::invalid_argument);
}

}  // namespace
