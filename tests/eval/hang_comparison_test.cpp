#include "unfurl/eval/hang_comparison.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "../support/test_support.hpp"
#include "unfurl/estimate/candidate_set.hpp"
#include "unfurl/garment/garment_spec.hpp"

namespace unfurl::eval {
namespace {

using testing_support::require;
using testing_support::source_dir;

world::HeldPoint point_of(const garment::GarmentMesh& mesh, int vertex) {
  return {0, mesh.sheet[size_t(vertex)], mesh.rest_uv_m.col(vertex)};
}

// A towel held by a corner, its lowest point regrasped, then its second grasp, written by hand:
// the comparison reads the truth's held and lowest points against the article's own table, with
// the floor below the gripper clamping the depths as the estimator does.
TEST(HangComparison, MeasuresTheWorldsLowestPointAgainstTheSimulatedDepthsAboveTheFloor) {
  const auto spec = require(garment::load_garment(source_dir() + "/garments/test/hand_towel.yaml"));
  ThreadPool pool(2);
  estimate::CandidateOptions options;
  options.target_triangles = 120;
  const estimate::CandidateArticle towel = require(estimate::build_candidate(spec, pool, options));
  const garment::GarmentMesh& mesh = *towel.garment;
  const sim::HangingTable& table = towel.hanging;
  const int n = table.vertex_count;
  const auto deepest_from = [&](int held) {
    int best = 0;
    for (int j = 1; j < n; ++j) best = table.depth(held, j) > table.depth(held, best) ? j : best;
    return best;
  };
  const int corner = mesh.landmarks.at("top_left");
  const int opposite = deepest_from(corner);

  // Held by the corner at 1.5 m: the world's lowest point is the simulation's deepest vertex,
  // and the right gripper takes it.
  WorldSequence sequence;
  sequence.steps.resize(3);
  sequence.truth.resize(3);
  sequence.steps[0].kind = StepKind::pick_up;
  sequence.steps[0].holding = estimate::Gripper::left;
  world::GroundTruth& picked = sequence.truth[0];
  picked.held[0] = {point_of(mesh, corner)};
  picked.gripper_position_m[0] = Eigen::Vector3d(0.1, 0, 1.5);
  picked.cloth_min_m = Eigen::Vector3d(0, 0, 1.5 - 0.8 * table.height_m[size_t(corner)]);
  picked.lowest_point = point_of(mesh, opposite);

  // Held by that vertex only 0.4 m above the floor (lower than the towel hangs): every vertex the
  // simulation hangs deeper lies on the floor, so a deep vertex that is not the deepest is as
  // deep as it, and the height is the floor's.
  const double floor_m = 0.4;
  ASSERT_LT(floor_m + 0.1, table.height_m[size_t(opposite)]);
  int on_floor = -1, shallow = -1;
  for (int j = 0; j < n; ++j) {
    const double d = table.depth(opposite, j);
    if (on_floor < 0 && d > floor_m + 0.05 && j != deepest_from(opposite)) on_floor = j;
    if (shallow < 0 && j != opposite && d > 0.05 && d < floor_m - 0.1) shallow = j;
  }
  ASSERT_GE(on_floor, 0);
  ASSERT_GE(shallow, 0);
  sequence.steps[1].kind = StepKind::lowest_point_regrasp;
  sequence.steps[1].holding = estimate::Gripper::right;
  world::GroundTruth& regrasped = sequence.truth[1];
  regrasped.held[1] = {point_of(mesh, opposite)};
  regrasped.gripper_position_m[1] = Eigen::Vector3d(0.1, 0, floor_m);
  regrasped.cloth_min_m = Eigen::Vector3d(0, 0, 0.0);
  regrasped.lowest_point = point_of(mesh, on_floor);

  // The second grasp: the right gripper keeps its vertex, the left takes a shallow one.
  sequence.steps[2].kind = StepKind::second_grasp_and_spread;
  sequence.steps[2].holding = estimate::Gripper::right;
  world::GroundTruth& spread = sequence.truth[2];
  spread.held[0] = {point_of(mesh, shallow)};
  spread.held[1] = {point_of(mesh, opposite)};

  const auto hangs = compare_hangs(sequence, towel);
  ASSERT_EQ(hangs.size(), 2u);
  const HangComparison& first = hangs[0];
  EXPECT_EQ(first.step, 0u);
  EXPECT_EQ(first.held, corner);
  EXPECT_DOUBLE_EQ(first.floor_below_m, 1.5);
  EXPECT_NEAR(first.world_hang_m, 0.8 * table.height_m[size_t(corner)], 1e-9);
  EXPECT_NEAR(first.simulated_hang_m, table.height_m[size_t(corner)], 1e-6);
  EXPECT_EQ(first.world_lowest, opposite);
  EXPECT_NEAR(first.lowest_shortfall_m, 0.0, 1e-9);
  EXPECT_EQ(first.grasped, opposite);
  EXPECT_NEAR(first.grasped_shortfall_m, 0.0, 1e-9);

  const HangComparison& second = hangs[1];
  EXPECT_EQ(second.step, 1u);
  EXPECT_EQ(second.held, opposite);
  EXPECT_NEAR(second.world_hang_m, floor_m, 1e-12);
  EXPECT_NEAR(second.simulated_hang_m, floor_m, 1e-12);  // the floor's, not h_sim
  EXPECT_EQ(second.world_lowest, on_floor);
  EXPECT_NEAR(second.lowest_shortfall_m, 0.0, 1e-9);  // on the floor, as deep as the deepest
  EXPECT_EQ(second.grasped, shallow);
  EXPECT_NEAR(second.grasped_shortfall_m, floor_m - table.depth(opposite, shallow), 1e-6);

  // Without the floor so near, the same lowest point is short of the deepest by the difference.
  sequence.truth[1].gripper_position_m[1].z() = 5.0;
  const auto high = compare_hangs(sequence, towel);
  ASSERT_EQ(high.size(), 2u);
  EXPECT_NEAR(high[1].simulated_hang_m, table.height_m[size_t(opposite)], 1e-6);
  EXPECT_NEAR(high[1].lowest_shortfall_m,
              table.height_m[size_t(opposite)] - table.depth(opposite, on_floor), 1e-6);

  // A hang the world says nothing holds is left out; the pick-up's grasp is then unknown.
  sequence.truth[1].held[1].clear();
  const auto gap = compare_hangs(sequence, towel);
  ASSERT_EQ(gap.size(), 1u);
  EXPECT_EQ(gap[0].grasped, -1);
}

}  // namespace
}  // namespace unfurl::eval
