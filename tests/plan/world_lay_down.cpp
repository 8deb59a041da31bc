#include "world_lay_down.hpp"

#include <gtest/gtest.h>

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

}  // namespace unfurl::plan::testing
