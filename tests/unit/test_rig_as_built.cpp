// The rig as the lab built it: the parts of an experiment that say which
// surface, which geometry and which hopper the grains meet.
#include <gtest/gtest.h>

#include "protocols/experiment.hpp"
#include "rig/geometry.hpp"

using namespace protocols;

namespace {

double friction_with(const Experiment& e, const sim::Wall& w) {
  return e.materials.pair(e.materials.find(e.particle_material), w.material).friction;
}

// A roughened tube changes the particle-tube friction only: with the tube
// made of the base's material, the base keeps its own friction (0.45 for
// glass on steel), the tube gets the roughness's (0.8 for P40), and the
// resolved experiment reads back with the same frictions.
TEST(RigAsBuilt, WallFrictionBelongsToTheTube) {
  const Experiment e = load_experiment_text(reference_experiment_yaml(), "reference", {"tube.material=steel", "tube.roughness=P40"});
  const std::vector<sim::Wall> walls = rig::rig_walls(e.tube, e.materials);
  ASSERT_EQ(walls.size(), 2u);
  EXPECT_EQ(walls[0].name, "base");
  EXPECT_DOUBLE_EQ(friction_with(e, walls[0]), 0.45);
  EXPECT_DOUBLE_EQ(friction_with(e, walls[1]), 0.8);
  // The surface has the tube material's elastic properties.
  EXPECT_DOUBLE_EQ(e.materials.material(walls[1].material).youngs_modulus,
                   e.materials.material(e.materials.find("steel")).youngs_modulus);
  const Experiment again = load_experiment_text(resolved_yaml(e), "resolved.yaml");
  const std::vector<sim::Wall> walls2 = rig::rig_walls(again.tube, again.materials);
  EXPECT_DOUBLE_EQ(friction_with(again, walls2[0]), 0.45);
  EXPECT_DOUBLE_EQ(friction_with(again, walls2[1]), 0.8);
  // A smooth tube uses the stated pair as it is.
  const Experiment smooth = load_experiment_text(reference_experiment_yaml(), "reference");
  const std::vector<sim::Wall> walls3 = rig::rig_walls(smooth.tube, smooth.materials);
  EXPECT_DOUBLE_EQ(friction_with(smooth, walls3[1]), 0.3);
  EXPECT_DOUBLE_EQ(friction_with(smooth, walls3[0]), 0.45);
}

}  // namespace
