// Shared steps of the lay-down tests in the MuJoCo world (lay_down_world_test.cpp,
// side_drag_world_test.cpp): the grippers stand in for the arms, moved to the motion's tool poses.
#pragma once

#include <array>
#include <memory>
#include <opencv2/core.hpp>

#include "unfurl/plan/lay_down.hpp"
#include "unfurl/plan/regrasp_planner.hpp"

#include "unfurl/plan/lay_down_motion.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/world/cloth_world.hpp"

namespace unfurl::plan::testing {

world::TableBox table_of(const robot::RobotModel& robot);

// Both grippers grasp their vertex (left: ids[0]) from above where it lies in `flat`.
void grasp_where_they_lie(world::ClothWorld& world, const Eigen::Matrix3Xd& flat,
                          std::array<int, 2> ids, double table_top_z_m);

// The motion from its second waypoint on, executed as unfurld does (lay_down_motion.hpp): the
// base drives to the waypoint's place first (the grippers move with it), then the arms move;
// the grippers open before the retreat, then park, and the cloth settles.
void follow_lay_down(world::ClothWorld& world, const LayDownMotion& motion);

struct LaidInWorld {
  std::unique_ptr<world::ClothWorld> world;
  Eigen::Matrix3Xd positions_m;  // the world's vertices after the lay-down
  LaidDown predicted;
  cv::Mat3b frame;
  vision::PinholeCamera camera;
  vision::Plane table;
};

// Holds `held` (left, right) of the small towel (test_articles.hpp) in the world, hangs it in
// front of the table at the pair table's separation, lays it down along plan_lay_down_motion and
// takes the head camera's frame.
LaidInWorld lay_down_in_world(GraspState held);

}  // namespace unfurl::plan::testing
