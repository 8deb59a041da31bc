// The drag-preserving lay-down (§VI) of real two-point hangs of the small towel onto the table of
// firmware-config/pr2.yaml (near edge x = 0.40, top z = 0.72).
#include "unfurl/plan/lay_down.hpp"

#include <gtest/gtest.h>

#include "test_articles.hpp"
#include "test_meshes.hpp"

namespace unfurl::plan {
namespace {

using testing::pr2;
using testing::require;
using testing::small_towel;

Eigen::Matrix3Xd hanging_of(const sim::PairRecord& record) {
  return Eigen::Map<const Eigen::Matrix3Xf>(record.positions_m.data(), 3,
                                            Eigen::Index(record.positions_m.size() / 3))
      .cast<double>();
}

const sim::PairRecord& top_corners() {
  const auto& towel = small_towel();
  const auto& record = towel.record(towel.landmark("top_left"), towel.landmark("top_right"));
  EXPECT_EQ(record.status, sim::SolveStatus::optimal);
  return record;
}

TEST(LayDown, GrippersAtTheNearEdgeAndTheHangLaidFlatAwayFromTheRobot) {
  const auto& record = top_corners();
  const LayDownPlacement placement{0.05, 0.0};
  const auto laid =
      require(lay_down(record.positions_m, record.first, record.second, pr2().table, placement));
  const double top = pr2().table_top_z_m(), edge = 0.40;
  // PairTable: `first` at +sep/2 on y, so held by the left gripper it stays on the left.
  EXPECT_NEAR(laid.left_gripper_m.x(), edge + 0.05, 1e-6);
  EXPECT_NEAR(laid.right_gripper_m.x(), edge + 0.05, 1e-6);
  EXPECT_NEAR(laid.left_gripper_m.y(), record.separation_m / 2, 1e-6);
  EXPECT_NEAR(laid.right_gripper_m.y(), -record.separation_m / 2, 1e-6);
  const Eigen::Matrix3Xd hanging = hanging_of(record);
  EXPECT_NEAR(laid.positions_m.row(2).minCoeff(), top, 1e-9);
  EXPECT_NEAR(laid.positions_m.row(2).maxCoeff(), top, 1e-9);
  // The lowest hanging vertex lies farthest out, at its depth below the grippers.
  int lowest = 0;
  hanging.row(2).minCoeff(&lowest);
  int farthest = 0;
  laid.positions_m.row(0).maxCoeff(&farthest);
  EXPECT_EQ(lowest, farthest);
  EXPECT_NEAR(laid.positions_m(0, farthest), edge + 0.05 - hanging(2, lowest), 1e-6);
  EXPECT_GT(laid.positions_m(0, farthest), edge + 0.3);  // a 0.40 m towel hangs ~0.4 m
  // The two-point optimum lies in the grippers' plane, so laying it down is a rigid motion.
  EXPECT_LT(hanging.row(0).cwiseAbs().maxCoeff(), 1e-9);
  for (int a = 0; a < hanging.cols(); a += 3) {
    for (int b = a + 1; b < hanging.cols(); b += 5) {
      EXPECT_NEAR((laid.positions_m.col(a) - laid.positions_m.col(b)).norm(),
                  (hanging.col(a) - hanging.col(b)).norm(), 1e-6);
    }
  }
  EXPECT_EQ(laid.off_table_count, 0);
}

// Cloth that hung beyond the left gripper would lie past the near edge after the side drag: the
// layout moves away from the robot until it clears the edge, as far as the right arm reaches.
TEST(LayDown, TheSideDragKeepsClothThatHungBeyondTheLeftGripperOnTheTable) {
  const double edge = 0.40;
  const auto hang = [](double half_separation_m) {
    Eigen::Matrix3Xd h(3, 4);
    h.col(0) << 0, half_separation_m, 1.0;         // left gripper
    h.col(1) << 0, -half_separation_m, 1.0;        // right gripper
    h.col(2) << 0, half_separation_m + 0.10, 0.7;  // 0.10 m beyond the left one, 0.3 m down
    h.col(3) << 0, 0.0, 0.5;
    return h;
  };
  // 2 cm, cloth 6 cm in, right gripper at most 0.46 m in; no minimum for the left gripper (the
  // next test).
  const LayDownPlacement placement = near_edge_side_drag({});
  const auto laid =
      require(lay_down(hang(0.15), 0, 1, pr2().table, placement, LayDownWay::side_drag));
  // Unmoved, vertex 2 would lie 0.02 + 0.15 − 0.25 = −0.08 m, before the near edge.
  EXPECT_NEAR(laid.positions_m(0, 2), edge + 0.06, 1e-9);
  EXPECT_NEAR(laid.left_gripper_m.x(), edge + 0.02 + 0.14, 1e-9);
  EXPECT_NEAR(laid.right_gripper_m.x() - laid.left_gripper_m.x(), 0.30, 1e-9);
  EXPECT_EQ(laid.off_table_count, 0);
  // Still 0.10 m of cloth nearer the robot than the left gripper, but 6 cm in from the near
  // edge: farther in than plan_side_drag requires (side_min_near_edge_clearance_m).
  EXPECT_NEAR(laid.near_overhang_m, 0.10, 1e-9);
  EXPECT_GE(laid.left_gripper_m.x() - edge - laid.near_overhang_m,
            placement.side_min_near_edge_clearance_m);
  // Held 0.44 m apart the right gripper is already at its reach: nothing moves, and the cloth
  // beyond the left gripper is flagged off the table.
  const auto wide =
      require(lay_down(hang(0.22), 0, 1, pr2().table, placement, LayDownWay::side_drag));
  EXPECT_NEAR(wide.left_gripper_m.x(), edge + 0.02, 1e-9);
  EXPECT_NEAR(wide.positions_m(0, 2), edge + 0.02 - 0.10, 1e-9);
  EXPECT_EQ(wide.off_table_count, 1);
  // Partway: 0.35 m apart leaves room for 0.09 m of the 0.145 m needed.
  const auto part =
      require(lay_down(hang(0.175), 0, 1, pr2().table, placement, LayDownWay::side_drag));
  EXPECT_NEAR(part.right_gripper_m.x(), edge + 0.46, 1e-9);
  // The draw back is not moved: there the grippers' line is parallel to the near edge.
  const auto drawn = require(lay_down(hang(0.15), 0, 1, pr2().table, placement));
  EXPECT_NEAR(drawn.left_gripper_m.x(), edge + placement.near_edge_margin_m, 1e-9);
  EXPECT_EQ(drawn.near_overhang_m, 0.0);
}

// The world's cloth beside the grippers reaches farther towards the robot than the model's, so
// the side drag's left gripper goes side_near_gripper_min_m in, as far as the right arm reaches.
TEST(LayDown, TheSideDragHoldsTheLeftGripperClearOfTheNearEdgeWhereTheRightArmReaches) {
  const double edge = 0.40;
  const auto hang = [](double separation_m) {
    Eigen::Matrix3Xd h(3, 3);
    h.col(0) << 0, separation_m / 2, 1.0;
    h.col(1) << 0, -separation_m / 2, 1.0;
    h.col(2) << 0, 0.0, 0.2;
    return h;
  };
  const LayDownPlacement placement;
  ASSERT_GT(placement.side_near_gripper_min_m, placement.side_near_edge_margin_m);
  const auto laid_left_x = [&](double separation_m, const LayDownPlacement& p) {
    const auto laid =
        require(lay_down(hang(separation_m), 0, 1, pr2().table, p, LayDownWay::side_drag));
    EXPECT_NEAR(laid.right_gripper_m.x() - laid.left_gripper_m.x(), separation_m, 1e-9);
    EXPECT_EQ(laid.off_table_count, 0);
    return laid.left_gripper_m.x();
  };
  // 0.15 m apart: all the way in.
  EXPECT_NEAR(laid_left_x(0.15, placement), edge + placement.side_near_gripper_min_m, 1e-9);
  // 0.30 m apart: the right gripper at its 0.46 m, the left one 0.16 m in.
  EXPECT_NEAR(laid_left_x(0.30, placement), edge + 0.16, 1e-9);
  // 0.44 m apart: no room, at the 2 cm margin.
  EXPECT_NEAR(laid_left_x(0.44, placement), edge + 0.02, 1e-9);
  // The fallback the planner lays by where the arms cannot lay it so far in: as near the edge as
  // the cloth margin allows (the left gripper holds cloth too).
  EXPECT_NEAR(laid_left_x(0.15, near_edge_side_drag(placement)),
              edge + placement.side_cloth_near_edge_margin_m, 1e-9);
}

TEST(LayDown, SwappedGrippersLayTheMirrorImage) {
  const auto& record = top_corners();
  const LayDownPlacement placement{0.05, 0.1};
  const auto laid =
      require(lay_down(record.positions_m, record.first, record.second, pr2().table, placement));
  const auto swapped =
      require(lay_down(record.positions_m, record.second, record.first, pr2().table, placement));
  for (int v = 0; v < laid.positions_m.cols(); ++v) {
    EXPECT_NEAR(swapped.positions_m(0, v), laid.positions_m(0, v), 1e-9);
    EXPECT_NEAR(swapped.positions_m(1, v) - 0.1, -(laid.positions_m(1, v) - 0.1), 1e-9);
  }
  EXPECT_NEAR(swapped.left_gripper_m.y(), 0.1 + record.separation_m / 2, 1e-6);
}

TEST(LayDown, EveryPairOfTheTableLaysDownOnTheTable) {
  const auto& towel = small_towel();
  int laid_count = 0;
  for (const auto& record : towel.pairs.records) {
    if (record.status != sim::SolveStatus::optimal) continue;
    const auto laid = lay_down(record.positions_m, record.first, record.second, pr2().table, {});
    ASSERT_TRUE(laid.ok()) << record.first << "," << record.second << ": " << laid.error().message;
    // A few vertices may lie a little above the grippers (between them); they land between the
    // grippers' line and the near edge.
    EXPECT_GE(laid->positions_m.row(0).minCoeff(), 0.45 - 0.03);
    EXPECT_EQ(laid->off_table_count, 0);
    ++laid_count;
  }
  EXPECT_GT(laid_count, int(towel.pairs.records.size() * 9 / 10));
}

TEST(LayDown, TheGarmentMovesWithTheTableAndVerticesPastItsEdgeAreFlagged) {
  const auto& record = top_corners();
  robot::OrientedBox table = pr2().table;
  table.pose.translation() += Eigen::Vector3d(0.3, -0.2, 0.1);
  const auto moved = require(lay_down(record.positions_m, record.first, record.second, table, {}));
  const auto here =
      require(lay_down(record.positions_m, record.first, record.second, pr2().table, {}));
  EXPECT_TRUE(moved.positions_m.isApprox(
      here.positions_m.colwise() + Eigen::Vector3d(0.3, -0.2, 0.1), 1e-9));
  // A table 0.2 m deep holds only what hung less than 0.15 m below the grippers.
  table = pr2().table;
  table.half_extents_m.x() = 0.1;
  table.pose.translation().x() = 0.5;
  const auto shallow =
      require(lay_down(record.positions_m, record.first, record.second, table, {}));
  const Eigen::Matrix3Xd hanging = hanging_of(record);
  int off = 0;
  for (int v = 0; v < hanging.cols(); ++v) {
    const bool beyond = -hanging(2, v) > 0.15 + 1e-6;
    if (std::abs(-hanging(2, v) - 0.15) < 1e-4) continue;  // on the edge itself
    EXPECT_EQ(shallow.on_table[size_t(v)], beyond ? 0 : 1) << v;
    off += beyond;
  }
  EXPECT_GT(off, 0);
  EXPECT_GE(shallow.off_table_count, off);
}

TEST(LayDown, RefusesWhatIsNotATwoPointHang) {
  const auto& record = top_corners();
  const auto& table = pr2().table;
  const int n = small_towel().pairs.vertex_count;
  EXPECT_FALSE(lay_down(record.positions_m, record.first, record.first, table, {}).ok());
  EXPECT_FALSE(lay_down(record.positions_m, record.first, n, table, {}).ok());
  Eigen::Matrix3Xd tilted = hanging_of(record);
  tilted(2, record.second) -= 0.05;
  const auto uneven = lay_down(tilted, record.first, record.second, table, {});
  ASSERT_FALSE(uneven.ok());
  EXPECT_NE(uneven.error().message.find("heights"), std::string::npos) << uneven.error().message;
  Eigen::Matrix3Xd broken = hanging_of(record);
  broken(0, 3) = std::nan("");
  EXPECT_FALSE(lay_down(broken, record.first, record.second, table, {}).ok());
}

}  // namespace
}  // namespace unfurl::plan
