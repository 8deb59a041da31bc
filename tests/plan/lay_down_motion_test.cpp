// The lay-down motion on firmware-config/pr2.yaml's robot at the table (near edge x = 0.40, top
// z = 0.72): a shallow hang is laid by a 45° descent both arms follow on one IK branch; a deep
// one is refused before anything moves, naming where the arms fall short.
#include "unfurl/plan/lay_down_motion.hpp"

#include <gtest/gtest.h>

#include "test_articles.hpp"
#include "test_meshes.hpp"

namespace unfurl::plan {
namespace {

using testing::pr2;
using testing::require;

// What lay_down would give for a hang `depth_m` deep, grippers `separation_m` apart, laid 5 cm
// in from the near edge (only the fields the motion reads).
LaidDown laid_hang(double depth_m, double separation_m) {
  LaidDown laid;
  laid.depth_m = depth_m;
  laid.separation_m = separation_m;
  const double top = pr2().table_top_z_m();
  laid.left_gripper_m = Eigen::Vector3d(0.45, separation_m / 2, top);
  laid.right_gripper_m = Eigen::Vector3d(0.45, -separation_m / 2, top);
  return laid;
}

TEST(LayDownMotion, AShallowHangIsDrawnBackAndDownAt45DegreesToTheGrippersLine) {
  const LayDownMotionOptions options;
  const LaidDown laid = laid_hang(0.25, 0.30);
  const LayDownMotion motion = require(plan_lay_down_motion(pr2(), laid, options));
  const auto& w = motion.waypoints;
  ASSERT_GE(w.size(), 5u);
  EXPECT_EQ(w.front().kind, LayDownWaypoint::Kind::carry);
  EXPECT_EQ(w[1].kind, LayDownWaypoint::Kind::start);
  EXPECT_EQ(w[w.size() - 2].kind, LayDownWaypoint::Kind::release);
  EXPECT_EQ(w.back().kind, LayDownWaypoint::Kind::retreat);
  const double top = pr2().table_top_z_m();
  // The start: the lowest point clearance_m over the table beyond the grippers' line.
  const Eigen::Vector3d start = w[1].left.translation();
  EXPECT_NEAR(start.x(), 0.45 + 0.25 + options.clearance_m, 1e-9);
  EXPECT_NEAR(start.z() - 0.25, top + options.clearance_m + options.release_height_m, 1e-9);
  // The release at lay_down's gripper points.
  EXPECT_NEAR((w[w.size() - 2].left.translation() - laid.left_gripper_m).norm(),
              options.release_height_m, 1e-9);
  EXPECT_NEAR((w[w.size() - 2].right.translation() - laid.right_gripper_m).norm(),
              options.release_height_m, 1e-9);
  // The carry over the hang's place, carry_lift_m above the start's height, the base backed off.
  EXPECT_EQ(w.front().base_travel_m, options.hang_base_travel_m);
  EXPECT_NEAR(w.front().left.translation().x(),
              options.carry_point_m.x() + options.hang_base_travel_m, 1e-9);
  EXPECT_NEAR(w.front().left.translation().z(), start.z() + options.carry_lift_m, 1e-9);
  for (size_t i = 1; i + 1 < w.size(); ++i) {
    for (const Eigen::Isometry3d* pose : {&w[i].left, &w[i].right}) {
      const Eigen::Vector3d p = pose->translation();
      // On the 45° line: height over the release = distance beyond it.
      EXPECT_NEAR(p.z() - top - options.release_height_m, p.x() - 0.45, 1e-9) << i;
    }
  }
  for (size_t i = 0; i < w.size(); ++i) {
    // The joints reach the poses (forward kinematics, not the IK's own word)...
    const robot::RobotModel robot = pr2().with_base_at(w[i].base_travel_m, w[i].base_lateral_m);
    const Eigen::Isometry3d left = robot.tool_pose(robot::Side::left, w[i].left_q);
    const Eigen::Isometry3d right = robot.tool_pose(robot::Side::right, w[i].right_q);
    EXPECT_LT((left.translation() - w[i].left.translation()).norm(), 2e-3) << i;
    EXPECT_LT((right.translation() - w[i].right.translation()).norm(), 2e-3) << i;
    // ...and neighbours are close in joint space (one IK branch).
    if (i > 0) {
      EXPECT_LE((w[i].left_q - w[i - 1].left_q).cwiseAbs().maxCoeff(), options.max_joint_step_rad);
      EXPECT_LE((w[i].right_q - w[i - 1].right_q).cwiseAbs().maxCoeff(),
                options.max_joint_step_rad);
    }
  }
}

TEST(LayDownMotion, AHangTooDeepForTheArmsIsRefusedWithWhereTheyFallShort) {
  const auto motion = plan_lay_down_motion(pr2(), laid_hang(0.80, 0.30));
  ASSERT_FALSE(motion);
  const std::string& message = motion.error().message;
  EXPECT_NE(message.find("0.8 m deep"), std::string::npos) << message;
  EXPECT_NE(message.find("arm cannot reach"), std::string::npos) << message;
}

TEST(LayDownMotion, TheSmallTowelByItsTopCornersIsLaidFromTheTable) {
  // A real pair-table hang (0.25 × 0.40 m towel by the corners of a short side, ~0.4 m deep):
  // laid as lay_down places it, and the motion for it found.
  const auto& towel = testing::small_towel();
  const int a = towel.landmark("top_left"), b = towel.landmark("top_right");
  const auto& record = towel.record(a, b);
  const LaidDown laid = require(lay_down(record.positions_m, record.first, record.second,
                                         pr2().table, LayDownPlacement{0.05, 0.0}));
  EXPECT_NEAR(laid.separation_m, record.separation_m, 1e-6);
  EXPECT_GT(laid.depth_m, 0.3);
  const LayDownMotion motion = require(plan_lay_down_motion(pr2(), laid));
  EXPECT_NEAR(motion.waypoints[1].left.translation().x(), 0.45 + laid.depth_m + 0.03, 1e-9);
}

// What lay_down gives for the side drag of a hang `depth_m` deep, grippers `separation_m` apart:
// their line along x from 2 cm in from the near edge, what hung lowest 5 cm from the left edge.
LaidDown side_dragged_hang(double depth_m, double separation_m) {
  LaidDown laid;
  laid.way = LayDownWay::side_drag;
  laid.depth_m = depth_m;
  laid.separation_m = separation_m;
  const double top = pr2().table_top_z_m();
  const double line_y = 0.60 - 0.05 - depth_m;
  laid.left_gripper_m = Eigen::Vector3d(0.42, line_y, top);
  laid.right_gripper_m = Eigen::Vector3d(0.42 + separation_m, line_y, top);
  return laid;
}

TEST(SideDragMotion, AHangTooDeepToDrawBackIsTurnedBroughtBesideTheTableAndDraggedOverItsEdge) {
  const LayDownMotionOptions options;
  const LaidDown laid = side_dragged_hang(0.70, 0.44);  // a t-shirt by its shoulders
  ASSERT_FALSE(plan_lay_down_motion(pr2(), laid_hang(0.70, 0.44), options));
  const LayDownMotion motion = require(plan_lay_down_motion(pr2(), laid, options));
  EXPECT_EQ(motion.way, LayDownWay::side_drag);
  const auto& w = motion.waypoints;
  using Kind = LayDownWaypoint::Kind;
  ASSERT_EQ(w.size(), size_t(options.turn_steps) + 6);
  EXPECT_EQ(w.front().kind, Kind::lower);
  for (int k = 1; k <= options.turn_steps; ++k) EXPECT_EQ(w[size_t(k)].kind, Kind::turn) << k;
  const LayDownWaypoint& beside = w[w.size() - 5];
  const LayDownWaypoint& approach = w[w.size() - 4];
  const LayDownWaypoint& drag = w[w.size() - 3];
  const LayDownWaypoint& release = w[w.size() - 2];
  EXPECT_EQ(beside.kind, Kind::beside);
  EXPECT_EQ(approach.kind, Kind::approach);
  EXPECT_EQ(drag.kind, Kind::drag);
  EXPECT_EQ(release.kind, Kind::release);
  EXPECT_EQ(w.back().kind, Kind::retreat);
  const double top = pr2().table_top_z_m();
  // The lower: the grippers' line along y, in front of the table, at the drag height.
  const Eigen::Vector3d lower_left = w.front().left.translation();
  const Eigen::Vector3d lower_right = w.front().right.translation();
  EXPECT_NEAR(lower_left.y() - lower_right.y(), 0.44, 1e-3);
  EXPECT_NEAR(lower_left.x(), lower_right.x(), 1e-3);
  EXPECT_LT(std::max(lower_left.x(), lower_right.x()), 0.40);  // short of the near edge
  EXPECT_NEAR(lower_left.z(), top + options.drag_height_m, 1e-3);
  // Beside, approach and drag hold the same joints while the base drives.
  for (const LayDownWaypoint* p : {&beside, &approach}) {
    EXPECT_EQ(p->left_q, drag.left_q);
    EXPECT_EQ(p->right_q, drag.right_q);
  }
  EXPECT_EQ(w[size_t(options.turn_steps)].left_q, drag.left_q);
  // The drag ends with the tool points drag_height_m over lay_down's gripper points, the left
  // gripper nearer the robot, and they let go release_height_m over them; it starts with them
  // side_gap_m beyond the table's left edge.
  EXPECT_NEAR((drag.left.translation() - laid.left_gripper_m).norm(), options.drag_height_m, 2e-3);
  EXPECT_NEAR((drag.right.translation() - laid.right_gripper_m).norm(), options.drag_height_m,
              2e-3);
  EXPECT_NEAR((release.left.translation() - laid.left_gripper_m).norm(), options.release_height_m,
              2e-3);
  EXPECT_NEAR((release.right.translation() - laid.right_gripper_m).norm(), options.release_height_m,
              2e-3);
  EXPECT_NEAR(approach.left.translation().y(), 0.60 + options.side_gap_m, 2e-3);
  EXPECT_NEAR(approach.right.translation().y(), 0.60 + options.side_gap_m, 2e-3);
  EXPECT_NEAR(approach.base_lateral_m - drag.base_lateral_m, 0.05 + 0.70 + options.side_gap_m,
              2e-3);
  EXPECT_EQ(beside.base_travel_m, options.hang_base_travel_m);
  EXPECT_EQ(approach.base_travel_m, 0.0);
  const auto& lateral_limits = pr2().base_lateral_limits_m;
  for (size_t i = 0; i < w.size(); ++i) {
    EXPECT_GE(w[i].base_lateral_m, lateral_limits[0]) << i;
    EXPECT_LE(w[i].base_lateral_m, lateral_limits[1]) << i;
    const robot::RobotModel robot = pr2().with_base_at(w[i].base_travel_m, w[i].base_lateral_m);
    EXPECT_LT(
        (robot.tool_pose(robot::Side::left, w[i].left_q).translation() - w[i].left.translation())
            .norm(),
        2e-3)
        << i;
    EXPECT_LT(
        (robot.tool_pose(robot::Side::right, w[i].right_q).translation() - w[i].right.translation())
            .norm(),
        2e-3)
        << i;
    if (i > 0) {
      EXPECT_LE((w[i].left_q - w[i - 1].left_q).cwiseAbs().maxCoeff(), options.max_joint_step_rad);
      EXPECT_LE((w[i].right_q - w[i - 1].right_q).cwiseAbs().maxCoeff(),
                options.max_joint_step_rad);
    }
  }
}

TEST(SideDragMotion, ADragLongerThanTheBaseCanDriveIsRefusedNamingTheLimits) {
  const auto motion = plan_lay_down_motion(pr2(), side_dragged_hang(1.8, 0.35));
  ASSERT_FALSE(motion);
  const std::string& message = motion.error().message;
  EXPECT_NE(message.find("side drag"), std::string::npos) << message;
  EXPECT_NE(message.find("base.lateral_limits_m [-0.9, 0.9]"), std::string::npos) << message;
}

}  // namespace
}  // namespace unfurl::plan
