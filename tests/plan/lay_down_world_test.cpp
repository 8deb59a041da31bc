// The lay-down model against the world's independent cloth engine (MuJoCo particles, not the
// planner's simulator): the small towel held by two vertices in the world is laid down along the
// planner's lay-down motion, the world's head camera frame is segmented, and the next pair is
// located on it (Fig. 8). The world's own vertex positions are the truth: the model must predict
// where the cloth lands well enough for the jaws (1.2–1.5 cm half-width) to catch the next pair.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_articles.hpp"
#include "test_meshes.hpp"
#include "unfurl/plan/grasp_targets.hpp"
#include "unfurl/plan/lay_down.hpp"
#include "unfurl/plan/lay_down_motion.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/segmentation.hpp"
#include "unfurl/world/camera_render.hpp"
#include "unfurl/world/cloth_world.hpp"
#include "unfurl/world/motion.hpp"
#include "world_lay_down.hpp"

namespace unfurl::plan {
namespace {

using testing::pr2;
using testing::require;
using testing::small_towel;

struct LaidInWorld {
  std::unique_ptr<world::ClothWorld> world;
  Eigen::Matrix3Xd positions_m;  // the world's vertices after the lay-down
  LaidDown predicted;
  cv::Mat3b frame;
  vision::PinholeCamera camera;
  vision::Plane table;
};

// Holds `held` (left, right) in the world, hangs it in front of the table at the pair table's
// separation, lays it down along plan_lay_down_motion and takes the head camera's frame.
LaidInWorld lay_down_in_world(GraspState held) {
  const auto& towel = small_towel();
  const robot::RobotModel& robot = pr2();
  const auto& record = towel.record(held.left, held.right);
  LaidInWorld out;
  out.predicted = require(lay_down(record.positions_m, held.left, held.right, robot.table, {}));
  const LayDownMotion motion = require(plan_lay_down_motion(robot, out.predicted));

  const world::TableBox table = testing::table_of(robot);
  const world::ClothParameters parameters;
  const double radius_m =
      parameters.sphere_radius_per_edge * world::mean_edge_length_m(towel.garment.mesh);
  auto cloth = require(world::ClothWorld::create(
      towel.garment.mesh,
      world::layout_flat(towel.garment, table, radius_m, Eigen::Vector2d(0.65, 0.0), 0.0),
      parameters, table));
  world::ClothWorld& w = *cloth;
  out.world = std::move(cloth);
  EXPECT_TRUE(w.settle(2.0).ok());
  // Grasp both vertices from above where they lie, lift, and carry in front of the table.
  const Eigen::Matrix3Xd flat = w.positions_m();
  testing::grasp_where_they_lie(w, flat, {held.left, held.right}, table.top_z_m());
  const LayDownWaypoint& carry = motion.waypoints.front();
  const Eigen::Vector3d up(0, 0, 0.6);
  EXPECT_TRUE(world::move_grippers(w, world::pose_from_above(flat.col(held.left) + up),
                                   world::pose_from_above(flat.col(held.right) + up), 0.5)
                  .ok());
  // The carry is made with the base backed off (daemon: hang.base_travel_m).
  EXPECT_TRUE(world::move_grippers(w, carry.left, carry.right, 0.5).ok());
  EXPECT_TRUE(w.settle(4.0).ok());
  testing::follow_lay_down(w, motion);
  out.positions_m = w.positions_m();

  const auto calibration = require(
      vision::load_camera_calibration(testing::source_dir() + "/firmware-config/camera.yaml"));
  Eigen::Vector3d centre = out.predicted.positions_m.rowwise().mean();
  const auto angles = require(robot.head_angles_to_look_at(centre, robot::StereoEye::left));
  out.camera = calibration.stereo.left;
  out.table = calibration.table;
  out.camera.world_from_camera =
      robot.head_camera_pose(angles.pan_rad, angles.tilt_rad, robot::StereoEye::left);
  const world::RenderScene scene = world::scene_of(w, out.positions_m);
  out.frame = world::render_camera_frame(out.camera, scene, world::CameraNoise{}, 7);
  return out;
}

TEST(LayDownInWorld, TheTowelByItsTopCornersLandsWhereTheModelSaysAndItsBottomCornersAreFound) {
  const auto& towel = small_towel();
  const GraspState held{towel.landmark("top_left"), towel.landmark("top_right")};
  const GraspState next{towel.landmark("bottom_left"), towel.landmark("bottom_right")};
  const LaidInWorld laid = lay_down_in_world(held);

  // Where the world's cloth lies against the model, over every vertex (the top view).
  std::vector<double> off_m;
  for (Eigen::Index v = 0; v < laid.positions_m.cols(); ++v) {
    off_m.push_back(
        (laid.positions_m.col(v).head<2>() - laid.predicted.positions_m.col(v).head<2>()).norm());
  }
  const Eigen::Vector3d mean_shift =
      (laid.positions_m - laid.predicted.positions_m).rowwise().mean();
  std::sort(off_m.begin(), off_m.end());
  const double median_m = off_m[off_m.size() / 2];
  // Measured: median 2.6 cm, at most 4.3 cm, the mean shift 2.6 cm towards the robot (the hang
  // touches down 2 cm early: the grippers let go release_height_m above the table) and 2.4 cm up
  // (the world's particle cloth is that thick).
  EXPECT_LT(median_m, 0.04) << "mean shift " << mean_shift.transpose();
  EXPECT_LT(off_m.back(), 0.08);

  const cv::Mat1b mask = vision::segment_garment(laid.frame, {}, {});
  const LocatedGrasps found =
      require(locate_grasp_targets(laid.camera, laid.table, laid.predicted,
                                   towel.garment.mesh.triangles, mask, next, GraspParameters{}));
  // The jaws closed where the next pair was found catch it: the paper's success test, a caught
  // vertex within 5 cm of the one meant (on the garment). Measured: the grasp points 1.2 and
  // 1.5 cm from the world's vertices, the seen outline points 2.2 and 2.4 cm.
  world::ClothWorld& w = *laid.world;
  for (int g = 0; g < 2; ++g) {
    const LocatedGrasp& target = g == 0 ? found.left : found.right;
    const Eigen::Vector3d truth = laid.positions_m.col(target.vertex);
    EXPECT_LT((target.point_m.head<2>() - truth.head<2>()).norm(), 0.03) << target.vertex;
    Eigen::Isometry3d above = target.pose;
    above.translation().z() += 0.1;
    ASSERT_TRUE(world::move_gripper(w, g, above, 1.0).ok());
    ASSERT_TRUE(world::move_gripper(w, g, target.pose, 0.3).ok());
    const world::Grasp caught = w.close_gripper(g);
    ASSERT_FALSE(caught.vertices.empty()) << "gripper " << g << " closed on nothing";
    double nearest_m = 1e9;
    for (int v : caught.vertices) {
      nearest_m = std::min(nearest_m, towel.geodesic_m(target.vertex, v));
    }
    EXPECT_LT(nearest_m, 0.05) << "gripper " << g << " caught " << caught.vertices.size()
                               << " vertices, the nearest " << nearest_m << " m from vertex "
                               << target.vertex;
  }
}

}  // namespace
}  // namespace unfurl::plan
