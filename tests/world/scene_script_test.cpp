#include "unfurl/world/scene_script.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/world/motion.hpp"
#include "unfurl/world/world_garment.hpp"

namespace unfurl::world {
namespace {

TEST(SceneScript, ParsesTheKnownSteps) {
  auto steps = parse_script("pick-up, grasp-lowest,spread,lay-down");
  ASSERT_TRUE(steps.ok()) << steps.error().message;
  EXPECT_EQ(*steps, (std::vector<SceneStep>{SceneStep::pick_up, SceneStep::grasp_lowest,
                                            SceneStep::spread, SceneStep::lay_down}));
}

TEST(SceneScript, NamesTheBadStep) {
  auto steps = parse_script("pick-up,grasp-highest");
  ASSERT_FALSE(steps.ok());
  EXPECT_NE(steps.error().message.find("step 2"), std::string::npos) << steps.error().message;
  EXPECT_NE(steps.error().message.find("grasp-highest"), std::string::npos);
  EXPECT_FALSE(parse_script("").ok());
}

std::unique_ptr<ClothWorld> laid_towel() {
  const char* dir = std::getenv("UNFURL_SOURCE_DIR");
  auto spec =
      garment::load_garment(std::string(dir ? dir : ".") + "/garments/test/hand_towel.yaml");
  EXPECT_TRUE(spec.ok()) << spec.error().message;
  auto garment = make_world_garment(*spec, 3);
  EXPECT_TRUE(garment.ok()) << garment.error().message;
  const TableBox table;
  const ClothParameters parameters;
  const double radius_m =
      parameters.sphere_radius_per_edge * mean_edge_length_m(garment->mesh.mesh);
  auto cloth =
      ClothWorld::create(garment->mesh.mesh,
                         layout_flat(garment->mesh, table, radius_m, table.centre_m.head<2>(), 1.8),
                         parameters, table);
  EXPECT_TRUE(cloth.ok()) << cloth.error().message;
  for (int g : {kLeftGripper, kRightGripper}) (*cloth)->set_gripper_pose(g, park_pose(g));
  return std::move(*cloth);
}

TEST(SceneScript, AShakenHangEndsWhereItStartedStillHeld) {
  auto world = laid_towel();
  SceneSettings settings;
  settings.shake = {.cycles = 2, .amplitude_m = 0.05, .frequency_hz = 2.0};
  ASSERT_TRUE(run_step(*world, SceneStep::pick_up).ok());
  const Eigen::Vector3d hang = world->gripper_pose(kLeftGripper).translation();
  const double before_s = world->time_s();
  ASSERT_TRUE(shake_held(*world, kLeftGripper, settings.shake).ok());
  EXPECT_NEAR(world->time_s() - before_s, 1.0, 0.02);
  EXPECT_LT((world->gripper_pose(kLeftGripper).translation() - hang).norm(), 1e-9);
  EXPECT_FALSE(world->grasp(kLeftGripper).vertices.empty());
  EXPECT_EQ(world->slipped_count(kLeftGripper), 0);

  // No cycles: the paper's hang, the physics not stepped.
  const double unshaken_s = world->time_s();
  ASSERT_TRUE(shake_held(*world, kLeftGripper, ShakeSettings{}).ok());
  EXPECT_EQ(world->time_s(), unshaken_s);
}

TEST(SceneScript, AShakeWithoutAmplitudeIsRefused) {
  auto world = laid_towel();
  auto shaken =
      shake_held(*world, kLeftGripper, {.cycles = 1, .amplitude_m = 0, .frequency_hz = 2});
  ASSERT_FALSE(shaken.ok());
  EXPECT_NE(shaken.error().message.find("amplitude 0 m"), std::string::npos)
      << shaken.error().message;
}

}  // namespace
}  // namespace unfurl::world
