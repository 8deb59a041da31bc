// The side drag against the world's independent cloth engine (MuJoCo particles, not the planner's
// simulator): a t-shirt held by its shoulders hangs ~0.7 m, too deep to draw back onto the table
// (lay_down_motion.hpp); laid over the table's left edge along the planner's side-drag motion, it
// must land where lay_down's side-drag layout says.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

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

struct SideDragged {
  double tautness = 0;  // the grippers' separation over the geodesic between the held points
  LaidDown predicted;
  bool drawn_back = false;    // could the arms have drawn it back instead?
  Eigen::Matrix3Xd laid_m;    // the world's vertices after the side drag
  std::vector<double> off_m;  // sorted: how far each vertex the model puts on the table lies
  double table_top_z_m = 0, left_edge_y_m = 0;
  int on_table = 0;  // the world's vertices on the table top after the side drag
};

// Holds garment `file` by landmarks `left`, `right` in the world — `separation_m` apart, or at the
// pair table's separation rule (sim/tables.hpp: the taller single hang, clipped to what the cloth
// between the two reaches) — and lays it down along the planner's side-drag motion.
// `left_vertex` and `right_vertex`: names of landmarks or vertex ids.
// A placement that lays the side drag's cloth however near the near edge.
LayDownPlacement anywhere_in() {
  LayDownPlacement placement;
  placement.side_min_near_edge_clearance_m = -1.0;
  return placement;
}

SideDragged side_drag_in_world(const std::string& file, const std::string& left_vertex,
                               const std::string& right_vertex,
                               std::optional<double> separation_m = std::nullopt,
                               const LayDownPlacement& placement = {}) {
  const auto spec = require(garment::load_garment(testing::source_dir() + file));
  const auto mesh = require(garment::build_garment_mesh_near(spec, 300));
  const auto vertex = [&](const std::string& name) {
    return std::isdigit(static_cast<unsigned char>(name.front())) ? std::stoi(name)
                                                                  : mesh.landmarks.at(name);
  };
  const int left = vertex(left_vertex), right = vertex(right_vertex);
  const auto model = require(sim::ClothModel::create(mesh.mesh, 1.03, spec.id));
  sim::IpmSolver solver(model);
  const auto from_left = require(garment::geodesic_distances_from(mesh.mesh, left));
  if (!separation_m) {
    double hang_m = 0;
    for (int v : {left, right}) {
      const sim::SimResult one = solver.solve({{v, Eigen::Vector3d::Zero()}});
      EXPECT_TRUE(one.optimal()) << one.message;
      hang_m = std::max(hang_m, deepest_m(one.positions_m, 0.0));
    }
    separation_m = std::min(hang_m, 0.95 * 1.03 * from_left[right]);
  }
  SideDragged out;
  out.tautness = *separation_m / from_left[right];
  const sim::SimResult two = solver.solve({{left, Eigen::Vector3d(0, *separation_m / 2, 0)},
                                           {right, Eigen::Vector3d(0, -*separation_m / 2, 0)}});
  EXPECT_TRUE(two.optimal()) << two.message;
  const robot::RobotModel& robot = pr2();
  out.drawn_back =
      plan_lay_down_motion(robot, require(lay_down(two.positions_m, left, right, robot.table, {})))
          .ok();
  // As the planner lays it (regrasp_planner.cpp).
  SideDrag side = require(plan_side_drag(robot, two.positions_m, left, right, placement, {}));
  out.predicted = std::move(side.laid);
  const LayDownMotion& motion = side.motion;

  const world::TableBox table = testing::table_of(robot);
  out.table_top_z_m = table.top_z_m();
  out.left_edge_y_m = table.centre_m.y() + table.half_size_m.y();
  const world::ClothParameters parameters;
  const double radius_m = parameters.sphere_radius_per_edge * world::mean_edge_length_m(mesh.mesh);
  auto cloth = require(world::ClothWorld::create(
      mesh.mesh, world::layout_flat(mesh, table, radius_m, Eigen::Vector2d(0.80, 0.0), 0.0),
      parameters, table));
  world::ClothWorld& w = *cloth;
  EXPECT_TRUE(w.settle(2.0).ok());
  const Eigen::Matrix3Xd flat = w.positions_m();
  testing::grasp_where_they_lie(w, flat, {left, right}, table.top_z_m());
  // Up, and the hang in front of the table at the lower waypoint's separation, high.
  const LayDownWaypoint& lower = motion.waypoints.front();
  const Eigen::Vector3d high(0, 0, 0.75);
  Eigen::Isometry3d left_high = lower.left, right_high = lower.right;
  left_high.translation() += high;
  right_high.translation() += high;
  EXPECT_TRUE(world::move_grippers(w, world::pose_from_above(flat.col(left) + high),
                                   world::pose_from_above(flat.col(right) + high), 0.5)
                  .ok());
  EXPECT_TRUE(world::move_grippers(w, left_high, right_high, 0.5).ok());
  EXPECT_TRUE(w.settle(4.0).ok());
  EXPECT_TRUE(world::move_grippers(w, lower.left, lower.right, 0.3).ok());
  testing::follow_lay_down(w, motion);
  out.laid_m = w.positions_m();
  for (Eigen::Index v = 0; v < out.laid_m.cols(); ++v) {
    if (!out.predicted.on_table[size_t(v)]) continue;
    out.off_m.push_back(
        (out.laid_m.col(v).head<2>() - out.predicted.positions_m.col(v).head<2>()).norm());
  }
  std::sort(out.off_m.begin(), out.off_m.end());
  // The figures the comments below quote.
  for (Eigen::Index v = 0; v < out.laid_m.cols(); ++v) {
    out.on_table += out.laid_m(2, v) > out.table_top_z_m - 0.01;
  }
  if (!out.off_m.empty()) {
    std::printf(
        "side drag of %s by (%s, %s): %d of %ld vertices on the table; from the model "
        "%.1f cm at the median, %.1f cm at the 90th percentile\n",
        file.c_str(), left_vertex.c_str(), right_vertex.c_str(), out.on_table,
        long(out.laid_m.cols()), 100 * out.off_m[out.off_m.size() / 2],
        100 * out.off_m[out.off_m.size() * 9 / 10]);
  }
  return out;
}

// Held 0.44 m apart, the left gripper lies 2 cm in from the near edge (the right one at the
// arm's reach) with 9 cm of the model's cloth beyond it, past the edge: plan_side_drag does not
// lay such a hang (LayDownPlacement::side_min_near_edge_clearance_m; the shoulders are the goal,
// never laid down), but the model's accuracy is measured here all the same.
TEST(SideDragInWorld, ATShirtByItsShouldersLandsWhereTheModelSays) {
  const SideDragged shirt = side_drag_in_world("/garments/test/tshirt_m.yaml", "left_shoulder",
                                               "right_shoulder", std::nullopt, anywhere_in());
  EXPECT_FALSE(shirt.drawn_back);  // 0.70 m deep: too deep to draw back
  ASSERT_FALSE(shirt.off_m.empty());
  const std::vector<double>& off_m = shirt.off_m;
  // Where the world's cloth lies against the model, over the vertices the model puts on the table
  // (the near sleeve's end hangs over the near edge: 14 of 190 vertices). Measured: median
  // 2.9 cm, 90% within 3.9 cm, at most 8.3 cm (all vertices); tautness 0.98 (with the world's
  // cloth-on-cloth friction at 0.9 before 2026-12-14: 1.8, 3.1 and 7.9 cm). The draw back of the
  // small towel (lay_down_world_test.cpp) is 2.6 cm at the median.
  EXPECT_LT(off_m[off_m.size() / 2], 0.035);
  EXPECT_LT(off_m[off_m.size() * 9 / 10], 0.06);
  EXPECT_LT(off_m.back(), 0.12);
  // Nothing left hanging over the left edge: what hung lowest (the model puts it within 15 cm of
  // that edge) lies on the table. (Two vertices elsewhere that the model puts on the table hung
  // below its top here.)
  for (Eigen::Index v = 0; v < shirt.laid_m.cols(); ++v) {
    if (shirt.predicted.on_table[size_t(v)] &&
        shirt.predicted.positions_m(1, v) > shirt.left_edge_y_m - 0.15) {
      EXPECT_GT(shirt.laid_m(2, v), shirt.table_top_z_m - 0.01) << v;
    }
  }
}

// The hand towel by its top corners 0.30 m apart, 0.58 of the geodesic between them: slack, it
// hangs in folds the model (a planar hang) does not have. Until the side drag's layout moved
// clear of the near edge (LayDownPlacement::side_cloth_near_edge_margin_m) it landed 51 cm from
// the model at the median — the cloth that hung beyond the left gripper lay over the near edge
// and pulled the rest after it (9.1 cm with the cloth-on-cloth friction at 0.9). Clear of the
// edge: median 4.6 cm, 90% within 7.6 cm, at most 16.8 cm. The planner side-drags hangs down to
// 0.55 of the geodesic (planner.yaml lay_down.side_drag_min_tautness, 0.9 until the
// twenty-second session).
// unfurld's start after a below-holder second grasp (daemon/garment_run_steps.hpp): the left hem
// corner (two lowest-point regrasps' holder) on the left, vertex 89 (0.33 m from it along the
// cloth, what hung ~0.3 m below it) on the right, 0.29 m apart. The rest of the shirt lies beyond
// the right gripper, so the side drag lays it out over the table's far side: all of it lands on
// the table top (measured: 171 of 171, 11 cm from the model at the median). Mirrored — 89 in
// the left gripper, nearer the robot — the shirt hung 26 cm past the near gripper, over the near
// edge, and slid off the table after the release (e2e t-shirt seeds 2 and 3), hence unfurld's
// holder is the left gripper.
TEST(SideDragInWorld, AHemCornerAndThePointBelowItLandOnTheTableHeldLeftOfIt) {
  const SideDragged shirt =
      side_drag_in_world("/garments/test/tshirt_m.yaml", "left_hem", "89", 0.29);
  ASSERT_FALSE(shirt.off_m.empty());
  for (Eigen::Index v = 0; v < shirt.laid_m.cols(); ++v) {
    EXPECT_GT(shirt.laid_m(2, v), shirt.table_top_z_m - 0.01) << v;
  }
  EXPECT_LT(shirt.off_m[shirt.off_m.size() / 2], 0.15);
}

TEST(SideDragInWorld, ASlackTowelClearOfTheNearEdgeLandsWithinCentimetresOfTheModel) {
  const SideDragged towel =
      side_drag_in_world("/garments/test/hand_towel.yaml", "top_left", "top_right", 0.30);
  EXPECT_LT(towel.tautness, 0.9);
  ASSERT_FALSE(towel.off_m.empty());
  const std::vector<double>& off_m = towel.off_m;
  EXPECT_GT(off_m[off_m.size() / 2], 0.02);  // farther than the taut shirt's
  // The towel hangs 0.9 m, deeper than the table is high: since the world has a floor (fifteenth
  // session) its bottom drags there while the base drives up, and it lands 8.0 cm from the model
  // at the median, 10.1 cm at the 90th percentile (within 7 and 10 cm without the floor).
  EXPECT_LT(off_m[off_m.size() / 2], 0.09);
  EXPECT_LT(off_m[off_m.size() * 9 / 10], 0.12);
}

// A pair close together on wide cloth: the hand towel by vertices 41 and 42 (on its back sheet,
// 8 cm below the top edge and 8 cm either side of its middle), 0.15 m apart and taut, hangs
// 0.86 m. e2e towel seed 72's table regrasp took this pair, and its side drag left the towel
// on the floor in front of the table. So did this test with the left gripper 6 cm in from the
// near edge: the cloth beside the grippers lay 20 cm past the left one (the model: under 5 cm),
// over the near edge, and pulled the rest off the table once let go (0 of 167 vertices on the
// table). With the left gripper held 0.25 m in (LayDownPlacement::side_near_gripper_min_m):
// all 167 on the table, but folded as the model's flat layout is not: 18.6 cm from it at the
// median, 33 cm at the 90th percentile (the laid-state match, laid_state_match.hpp, takes it
// from there).
TEST(SideDragInWorld, ATowelHeldByTwoPointsCloseTogetherStaysOnTheTable) {
  const SideDragged towel = side_drag_in_world("/garments/test/hand_towel.yaml", "41", "42", 0.15);
  EXPECT_GT(towel.tautness, 0.9);  // taut: the planner side-drags it
  EXPECT_GT(towel.predicted.depth_m, 0.8);
  const LayDownPlacement placement;
  // pr2.yaml's table: the near edge at x = 0.40.
  EXPECT_NEAR(towel.predicted.left_gripper_m.x(), 0.40 + placement.side_near_gripper_min_m, 1e-9);
  EXPECT_GE(towel.on_table, towel.laid_m.cols() * 95 / 100);
  ASSERT_FALSE(towel.off_m.empty());
  EXPECT_LT(towel.off_m[towel.off_m.size() / 2], 0.22);
}

// Slack hangs laid as far in as the arms reach. The t-shirt by its shoulders 0.20 m apart (0.45
// of the geodesic between them): the right gripper cannot make the side drag 0.45 m in, and
// with the left one only as far in as the model's cloth needed (0.12 m) the whole shirt slid off
// the table after the release (0 of 171 vertices on it). Since plan_side_drag steps in 5 cm at a
// time, its left gripper is 0.20 m in: 167 of 171 on the table, 6.6 cm from the model at the
// median. The towel by its top corners 0.16 m apart (0.32): 167 of 167, 5.1 cm. Hence
// planner.yaml's side_drag_min_tautness 0.3.
TEST(SideDragInWorld, SlackHangsLaidAsFarInAsTheArmsReachStayOnTheTable) {
  for (const auto& [file, left, right, separation_m] :
       {std::tuple{"/garments/test/tshirt_m.yaml", "left_shoulder", "right_shoulder", 0.20},
        std::tuple{"/garments/test/hand_towel.yaml", "top_left", "top_right", 0.16}}) {
    SCOPED_TRACE(file);
    const SideDragged slack = side_drag_in_world(file, left, right, separation_m);
    EXPECT_LT(slack.tautness, 0.5);
    EXPECT_GE(slack.tautness, LayDownPlacement{}.side_drag_min_tautness);
    EXPECT_GE(in_from_near_edge_m(pr2().table, slack.predicted.left_gripper_m) -
                  slack.predicted.near_overhang_m,
              LayDownPlacement{}.side_min_near_edge_clearance_m - 1e-9);
    EXPECT_GE(slack.on_table, slack.laid_m.cols() * 95 / 100);
    ASSERT_FALSE(slack.off_m.empty());
    EXPECT_LT(slack.off_m[slack.off_m.size() / 2], 0.10);
  }
}
// The towel by (92, 36), 0.29 m apart and taut, hangs 0.86 m: the right gripper at its reach
// leaves the left one 0.15 m in, with 12 cm of the model's cloth beyond it, 3 cm in from the
// near edge. Laid so anyway, the whole towel slid off the table after the release (0 of 167
// vertices on it; e2e towel seed 72's second lay-down, found gone), which plan_side_drag refuses.
TEST(SideDragInWorld, ClothLaidCentimetresFromTheNearEdgePullsTheTowelOffTheTable) {
  LayDownPlacement as_laid = anywhere_in();  // as the e2e run laid it
  as_laid.side_cloth_near_edge_margin_m = 0.03;
  const SideDragged towel =
      side_drag_in_world("/garments/test/hand_towel.yaml", "92", "36", 0.29, as_laid);
  const double cloth_in_m = in_from_near_edge_m(pr2().table, towel.predicted.left_gripper_m) -
                            towel.predicted.near_overhang_m;
  EXPECT_LT(cloth_in_m, LayDownPlacement{}.side_min_near_edge_clearance_m);
  EXPECT_LT(towel.on_table, towel.laid_m.cols() / 2);
}

}  // namespace

// unfurld's start since the twenty-fourth session (unfurld.yaml hang.second_grasp: lowest_point,
// the paper's): the lowest pair as the two-point view holds it, 0.30 m apart — the towel by
// opposite corners (0.29 of the 1.03 m between them), the t-shirt by a hem corner and the other
// cuff (0.34 of 0.88 m). Both hang deeper than the table is high and stay on it whole: measured
// 167 of 167 vertices, 8.3 cm from the model at the median, and 171 of 171, 7.2 cm. Hence
// planner.yaml's side_drag_min_tautness 0.25.
TEST(SideDragInWorld, TheLowestPairsAsViewedLandOnTheTable) {
  for (const auto& [file, left, right] :
       {std::tuple{"/garments/test/hand_towel.yaml", "top_left", "bottom_right"},
        std::tuple{"/garments/test/tshirt_m.yaml", "left_hem", "right_cuff"}}) {
    const SideDragged lowest = side_drag_in_world(file, left, right, 0.30);
    EXPECT_GE(lowest.tautness, LayDownPlacement{}.side_drag_min_tautness) << file;
    EXPECT_LT(lowest.tautness, 0.35) << file;
    ASSERT_FALSE(lowest.off_m.empty()) << file;
    EXPECT_GE(lowest.on_table, int(0.97 * double(lowest.laid_m.cols()))) << file;
    EXPECT_LT(lowest.off_m[lowest.off_m.size() / 2], 0.12) << file;
  }
}

}  // namespace unfurl::plan
