// The side drag against the world's independent cloth engine (MuJoCo particles, not the planner's
// simulator): a t-shirt held by its shoulders hangs ~0.7 m, too deep to draw back onto the table
// (lay_down_motion.hpp); laid over the table's left edge along the planner's side-drag motion, it
// must land where lay_down's side-drag layout says.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_meshes.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/geodesic.hpp"
#include "unfurl/plan/lay_down.hpp"
#include "unfurl/plan/lay_down_motion.hpp"
#include "unfurl/sim/cloth_model.hpp"
#include "unfurl/sim/ipm_solver.hpp"
#include "unfurl/world/cloth_world.hpp"
#include "unfurl/world/motion.hpp"
#include "world_lay_down.hpp"

namespace unfurl::plan {
namespace {

using testing::pr2;
using testing::require;

double deepest_m(const Eigen::Matrix3Xd& positions, double grip_z) {
  return grip_z - positions.row(2).minCoeff();
}

TEST(SideDragInWorld, ATShirtByItsShouldersLandsWhereTheModelSays) {
  const auto spec =
      require(garment::load_garment(testing::source_dir() + "/garments/test/tshirt_m.yaml"));
  const auto shirt = require(garment::build_garment_mesh_near(spec, 300));
  const int left = shirt.landmarks.at("left_shoulder"),
            right = shirt.landmarks.at("right_shoulder");
  const auto model = require(sim::ClothModel::create(shirt.mesh, 1.03, spec.id));
  sim::IpmSolver solver(model);
  // The pair table's separation rule (sim/tables.hpp): the taller single hang, clipped to what the
  // cloth between the two reaches.
  double hang_m = 0;
  for (int v : {left, right}) {
    const sim::SimResult one = solver.solve({{v, Eigen::Vector3d::Zero()}});
    ASSERT_TRUE(one.optimal()) << one.message;
    hang_m = std::max(hang_m, deepest_m(one.positions_m, 0.0));
  }
  const auto from_left = require(garment::geodesic_distances_from(shirt.mesh, left));
  const double separation_m = std::min(hang_m, 0.95 * 1.03 * from_left[right]);
  const sim::SimResult two = solver.solve({{left, Eigen::Vector3d(0, separation_m / 2, 0)},
                                           {right, Eigen::Vector3d(0, -separation_m / 2, 0)}});
  ASSERT_TRUE(two.optimal()) << two.message;
  const robot::RobotModel& robot = pr2();
  const LaidDown predicted =
      require(lay_down(two.positions_m, left, right, robot.table, {}, LayDownWay::side_drag));
  ASSERT_FALSE(plan_lay_down_motion(
      robot, require(lay_down(two.positions_m, left, right, robot.table, {}))));
  const LayDownMotion motion = require(plan_lay_down_motion(robot, predicted));

  const world::TableBox table = testing::table_of(robot);
  const world::ClothParameters parameters;
  const double radius_m = parameters.sphere_radius_per_edge * world::mean_edge_length_m(shirt.mesh);
  auto cloth = require(world::ClothWorld::create(
      shirt.mesh, world::layout_flat(shirt, table, radius_m, Eigen::Vector2d(0.80, 0.0), 0.0),
      parameters, table));
  world::ClothWorld& w = *cloth;
  ASSERT_TRUE(w.settle(2.0).ok());
  const Eigen::Matrix3Xd flat = w.positions_m();
  testing::grasp_where_they_lie(w, flat, {left, right}, table.top_z_m());
  // Up, and the hang in front of the table at the lower waypoint's separation, high.
  const LayDownWaypoint& lower = motion.waypoints.front();
  const Eigen::Vector3d high(0, 0, 0.75);
  Eigen::Isometry3d left_high = lower.left, right_high = lower.right;
  left_high.translation() += high;
  right_high.translation() += high;
  ASSERT_TRUE(world::move_grippers(w, world::pose_from_above(flat.col(left) + high),
                                   world::pose_from_above(flat.col(right) + high), 0.5)
                  .ok());
  ASSERT_TRUE(world::move_grippers(w, left_high, right_high, 0.5).ok());
  ASSERT_TRUE(w.settle(4.0).ok());
  ASSERT_TRUE(world::move_grippers(w, lower.left, lower.right, 0.3).ok());
  testing::follow_lay_down(w, motion);
  // Where the world's cloth lies against the model, over the vertices the model puts on the table
  // (the near sleeve's end hangs over the near edge: 14 of 190 vertices).
  const Eigen::Matrix3Xd laid = w.positions_m();
  std::vector<double> off_m;
  for (Eigen::Index v = 0; v < laid.cols(); ++v) {
    if (!predicted.on_table[size_t(v)]) continue;
    off_m.push_back((laid.col(v).head<2>() - predicted.positions_m.col(v).head<2>()).norm());
  }
  std::sort(off_m.begin(), off_m.end());
  // Measured: median 1.8 cm, 90% within 3.1 cm, at most 7.9 cm (all vertices). The draw back of
  // the small towel (lay_down_world_test.cpp) is 2.5 cm at the median.
  EXPECT_LT(off_m[off_m.size() / 2], 0.035);
  EXPECT_LT(off_m[off_m.size() * 9 / 10], 0.06);
  EXPECT_LT(off_m.back(), 0.12);
  // Nothing left hanging over the left edge: what hung lowest (the model puts it within 15 cm of
  // that edge) lies on the table. (Two vertices elsewhere that the model puts on the table hung
  // below its top here.)
  const double left_edge_y = table.centre_m.y() + table.half_size_m.y();
  for (Eigen::Index v = 0; v < laid.cols(); ++v) {
    if (predicted.on_table[size_t(v)] && predicted.positions_m(1, v) > left_edge_y - 0.15) {
      EXPECT_GT(laid(2, v), table.top_z_m() - 0.01) << v;
    }
  }
}

}  // namespace
}  // namespace unfurl::plan
