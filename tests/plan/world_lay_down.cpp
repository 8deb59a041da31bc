#include "world_lay_down.hpp"

#include <gtest/gtest.h>

#include "test_articles.hpp"
#include "test_meshes.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/world/camera_render.hpp"
#include "unfurl/world/motion.hpp"

namespace unfurl::plan::testing {

world::TableBox table_of(const robot::RobotModel& robot) {
  world::TableBox box;
  box.centre_m = robot.table.pose.translation();
  box.half_size_m = robot.table.half_extents_m;
  return box;
}

void grasp_where_they_lie(world::ClothWorld& w, const Eigen::Matrix3Xd& flat,
                          std::array<int, 2> ids, double table_top_z_m) {
  for (int g = 0; g < 2; ++g) {
    const Eigen::Vector3d at(flat(0, ids[size_t(g)]), flat(1, ids[size_t(g)]),
                             table_top_z_m + 0.005);
    EXPECT_TRUE(
        world::move_gripper(w, g, world::pose_from_above(at + Eigen::Vector3d(0, 0, 0.1)), 1.0)
            .ok());
    EXPECT_TRUE(world::move_gripper(w, g, world::pose_from_above(at), 0.4).ok());
    EXPECT_FALSE(w.close_gripper(g).vertices.empty()) << "gripper " << g << " caught nothing";
  }
}

void follow_lay_down(world::ClothWorld& w, const LayDownMotion& motion) {
  for (size_t k = 1; k < motion.waypoints.size(); ++k) {
    const LayDownWaypoint& p = motion.waypoints[k];
    const LayDownWaypoint& before = motion.waypoints[k - 1];
    const Eigen::Vector3d driven(p.base_travel_m - before.base_travel_m,
                                 p.base_lateral_m - before.base_lateral_m, 0);
    if (driven.norm() > 1e-9) {
      Eigen::Isometry3d left = before.left, right = before.right;
      left.translation() += driven;
      right.translation() += driven;
      EXPECT_TRUE(world::move_grippers(w, left, right, 0.2).ok())
          << "driving to the " << to_string(p.kind);
    }
    if (p.kind == LayDownWaypoint::Kind::retreat) {
      w.open_gripper(0);
      w.open_gripper(1);
    }
    EXPECT_TRUE(world::move_grippers(w, p.left, p.right, 0.15).ok()) << to_string(p.kind);
  }
  EXPECT_TRUE(world::move_grippers(w, world::park_pose(0), world::park_pose(1), 0.8).ok());
  EXPECT_TRUE(w.settle(3.0).ok());
}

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

}  // namespace unfurl::plan::testing
