// Which state was laid down (laid_state_match.hpp): the neighbourhood, the rigid move to where
// the grippers let go, the silhouette overlap, and the match against the MuJoCo world's laid
// towel (its own cloth engine, not the planner's simulator) from a wrong and from the right
// estimate of what the world's grippers held.
#include "unfurl/plan/laid_state_match.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <set>

#include "test_articles.hpp"
#include "test_meshes.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/eval/disambiguation.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/geodesic.hpp"
#include "unfurl/plan/grasp_targets.hpp"
#include "unfurl/plan/regrasp_planner.hpp"
#include "unfurl/sim/cloth_model.hpp"
#include "unfurl/sim/ipm_solver.hpp"
#include "unfurl/sim/tables.hpp"
#include "unfurl/vision/segmentation.hpp"
#include "unfurl/vision/silhouette.hpp"
#include "world_lay_down.hpp"

namespace unfurl::plan {
namespace {

using testing::pr2;
using testing::require;
using testing::small_towel;

TEST(LaidStateMatch, NearbyStatesAreTheEstimateFirstThenPairsOfNearVerticesOnly) {
  const auto& towel = small_towel();
  const GraspState estimate{towel.landmark("top_left"), towel.landmark("top_right")};
  LaidStateMatchOptions options;
  options.neighbourhood_m = 0.08;
  options.max_neighbours = 5;
  const std::vector<GraspState> states = nearby_states(towel.geodesic_m, estimate, options);
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.front(), estimate);
  EXPECT_LE(states.size(), 36u);
  EXPECT_GT(states.size(), 9u);  // the towel's corners have more than two vertices within 8 cm
  std::set<std::pair<int, int>> seen;
  for (const GraspState& s : states) {
    EXPECT_NE(s.left, s.right);
    EXPECT_LE(towel.geodesic_m(estimate.left, s.left), 0.08);
    EXPECT_LE(towel.geodesic_m(estimate.right, s.right), 0.08);
    EXPECT_TRUE(seen.insert({s.left, s.right}).second) << "twice: " << s.left << ", " << s.right;
  }
}

TEST(LaidStateMatch, MovedToReleaseShiftsRigidlyAndRecountsWhatLiesOnTheTable) {
  const auto& towel = small_towel();
  const robot::RobotModel& robot = pr2();
  const GraspState held{towel.landmark("top_left"), towel.landmark("top_right")};
  const LaidDown laid = require(lay_down(towel.record(held.left, held.right).positions_m, held.left,
                                         held.right, robot.table, {}));
  ASSERT_EQ(laid.off_table_count, 0);
  const Eigen::Vector3d mid = (laid.left_gripper_m + laid.right_gripper_m) / 2;
  // Back towards the robot by 0.2 m: the grippers' line lies past the near edge, and with it
  // every vertex within 0.2 − near_edge_margin_m of it.
  const Eigen::Vector3d shift(-0.2, 0.03, 0);
  const LaidDown moved = moved_to_release(laid, mid + shift, robot.table);
  EXPECT_LT((moved.left_gripper_m - laid.left_gripper_m - shift).norm(), 1e-12);
  EXPECT_LT((moved.positions_m - laid.positions_m - shift.replicate(1, laid.positions_m.cols()))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  const double near_edge_x = robot.table.pose.translation().x() - robot.table.half_extents_m.x();
  int expected_off = 0;
  for (Eigen::Index v = 0; v < moved.positions_m.cols(); ++v) {
    const bool off = moved.positions_m(0, v) < near_edge_x;
    expected_off += off;
    EXPECT_EQ(moved.on_table[size_t(v)], off ? 0 : 1) << v;
  }
  EXPECT_GT(expected_off, 0);
  EXPECT_EQ(moved.off_table_count, expected_off);
}

TEST(LaidStateMatch, SilhouetteOverlapIsOneForItselfAndFallsWithTheShift) {
  const auto& towel = small_towel();
  const robot::RobotModel& robot = pr2();
  const GraspState held{towel.landmark("top_left"), towel.landmark("top_right")};
  const LaidDown laid = require(lay_down(towel.record(held.left, held.right).positions_m, held.left,
                                         held.right, robot.table, {}));
  const auto calibration = require(
      vision::load_camera_calibration(testing::source_dir() + "/firmware-config/camera.yaml"));
  vision::PinholeCamera camera = calibration.stereo.left;
  const Eigen::Vector3d centre = laid.positions_m.rowwise().mean();
  const auto angles = require(robot.head_angles_to_look_at(centre, robot::StereoEye::left));
  camera.world_from_camera =
      robot.head_camera_pose(angles.pan_rad, angles.tilt_rad, robot::StereoEye::left);
  const auto& triangles = towel.garment.mesh.triangles;
  const cv::Mat1b seen = vision::render_silhouette(camera, laid.positions_m, triangles);
  EXPECT_DOUBLE_EQ(silhouette_overlap(camera, laid.positions_m, triangles, seen), 1.0);
  double last = 1.0;
  for (double shift_m : {0.03, 0.08, 0.15}) {
    Eigen::Matrix3Xd shifted = laid.positions_m;
    shifted.row(1).array() += shift_m;
    const double overlap = silhouette_overlap(camera, shifted, triangles, seen);
    EXPECT_LT(overlap, last) << shift_m;
    last = overlap;
  }
  // The towel is 0.25 m wide: shifted 0.3 m sideways, nothing overlaps.
  Eigen::Matrix3Xd away = laid.positions_m;
  away.row(1).array() += 0.3;
  EXPECT_DOUBLE_EQ(silhouette_overlap(camera, away, triangles, seen), 0.0);
  EXPECT_DOUBLE_EQ(silhouette_overlap(camera, away, triangles, cv::Mat1b::zeros(seen.size())), 0.0);
}

// Each state's two-point hang `separation_m` apart, simulated by `solver` (which must outlive it).
HangOf simulated_hangs(sim::IpmSolver& solver, double separation_m) {
  return [&solver, separation_m](GraspState s) -> std::optional<Eigen::Matrix3Xd> {
    const sim::PairRecord r = sim::simulate_pair(solver, s.left, s.right, separation_m);
    if (r.status != sim::SolveStatus::optimal) return std::nullopt;
    return Eigen::Map<const Eigen::Matrix3Xf>(r.positions_m.data(), 3,
                                              Eigen::Index(r.positions_m.size() / 3))
        .cast<double>();
  };
}

// The world's towel held by its top corners, laid down; the match starts from an estimate that
// takes the left corner for a vertex ~10 cm down the side, and from the truth.
class LaidStateMatchInWorld : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto& towel = small_towel();
    truth_ = {towel.landmark("top_left"), towel.landmark("top_right")};
    laid_ = new testing::LaidInWorld(testing::lay_down_in_world(truth_));
    model_ = new sim::ClothModel(require(sim::ClothModel::create(towel.garment.mesh, 1.03)));
  }
  static void TearDownTestSuite() {
    delete laid_;
    delete model_;
  }

  // Every alternative hangs at the separation the world's grippers held (the truth's pair-table
  // separation), as unfurld simulates them at its grippers' separation.
  static LaidStateMatch match(GraspState estimate, std::span<const PriorState> also = {}) {
    const auto& towel = small_towel();
    const robot::RobotModel& robot = pr2();
    const double separation_m = towel.record(truth_.left, truth_.right).separation_m;
    sim::IpmSolver solver(*model_);
    const HangOf hang_of = simulated_hangs(solver, separation_m);
    // The estimate's own lay-down, its grippers letting go where the world's did.
    const auto hang = hang_of(estimate);
    EXPECT_TRUE(hang.has_value());
    const LaidDown planned = moved_to_release(
        require(lay_down(*hang, estimate.left, estimate.right, robot.table, {})),
        (laid_->predicted.left_gripper_m + laid_->predicted.right_gripper_m) / 2, robot.table);
    const cv::Mat1b mask = vision::segment_garment(laid_->frame, {}, {});
    return require(match_laid_state(laid_->camera, robot.table, {}, planned, estimate,
                                    towel.geodesic_m, towel.garment.mesh.triangles, mask, hang_of,
                                    {}, {}, also));
  }

  static double off_truth_m(GraspState s) {
    const auto& g = small_towel().geodesic_m;
    return g(truth_.left, s.left) + g(truth_.right, s.right);
  }

  // The truth's left corner taken for the vertex nearest 10 cm from it, farthest from the top
  // right one (down the left side).
  static GraspState down_the_side_estimate() {
    const auto& towel = small_towel();
    int down_side = -1;
    double best = 1e9;
    for (int v = 0; v < int(towel.geodesic_m.rows()); ++v) {
      const double miss = std::abs(towel.geodesic_m(truth_.left, v) - 0.10) -
                          0.5 * towel.geodesic_m(truth_.right, v);
      if (miss < best) best = miss, down_side = v;
    }
    return {down_side, truth_.right};
  }

  static GraspState truth_;
  static testing::LaidInWorld* laid_;
  static sim::ClothModel* model_;
};

GraspState LaidStateMatchInWorld::truth_;
testing::LaidInWorld* LaidStateMatchInWorld::laid_ = nullptr;
sim::ClothModel* LaidStateMatchInWorld::model_ = nullptr;

TEST_F(LaidStateMatchInWorld, AWrongEstimateGivesWayToAStateNearerWhatWasHeld) {
  const GraspState estimate = down_the_side_estimate();
  ASSERT_GT(off_truth_m(estimate), 0.08);
  const LaidStateMatch m = match(estimate);
  // Measured: (see the closing note) — the estimate's overlap and the best's.
  EXPECT_GT(m.best().overlap, m.estimate_overlap + 0.03);
  EXPECT_LT(off_truth_m(m.best().state), 0.5 * off_truth_m(estimate))
      << "best (" << m.best().state.left << ", " << m.best().state.right << ") overlap "
      << m.best().overlap << ", the estimate's " << m.estimate_overlap;
}

TEST_F(LaidStateMatchInWorld, ABeliefStateBeyondTheNeighbourhoodWinsUnlessItIsChargedTooMuch) {
  const auto& towel = small_towel();
  // The estimate: the left side's corners (the bottom corners would hang as the top ones do: a
  // towel is symmetric), its right gripper's 0.47 m from the top right corner it held.
  const GraspState estimate{towel.landmark("top_left"), towel.landmark("bottom_left")};
  LaidStateMatchOptions options;
  ASSERT_GT(towel.geodesic_m(estimate.right, truth_.right), 2 * options.neighbourhood_m);
  const LaidStateMatch alone = match(estimate);
  EXPECT_GT(off_truth_m(alone.best().state), 0.3);
  const PriorState cheap[] = {{truth_, 0.05}};
  const LaidStateMatch found = match(estimate, cheap);
  EXPECT_EQ(found.best().state, truth_)
      << "best (" << found.best().state.left << ", " << found.best().state.right << ") overlap "
      << found.best().overlap << ", the estimate's " << found.estimate_overlap;
  EXPECT_DOUBLE_EQ(found.best().penalty, 0.05);
  // Charged more than it covers better, it loses.
  const LaidStateCandidate* truth_candidate = nullptr;
  for (const auto& c : found.candidates) {
    if (c.state == truth_) truth_candidate = &c;
  }
  ASSERT_NE(truth_candidate, nullptr);
  const PriorState dear[] = {{truth_, truth_candidate->overlap + 0.01}};
  EXPECT_NE(match(estimate, dear).best().state, truth_);
}

// From the wrong estimate, the plan made again from the state the match found, as it lies
// (RegraspPlanner::use_laid_start, as unfurld's plan_from_laid), locates its next pair on the
// world's laid towel where the world has those vertices: the jaws would close on them.
TEST_F(LaidStateMatchInWorld, ThePlanFromTheMatchedLayoutFindsItsNextPairOnTheWorldsCloth) {
  const auto& towel = small_towel();
  const GraspState estimate = down_the_side_estimate();
  const LaidStateMatch m = match(estimate);
  ASSERT_NE(m.best().state, estimate);
  const PlannerConfig config =
      require(load_planner_config(testing::source_dir() + "/firmware-config/planner.yaml"));
  RegraspPlanner planner(towel.geodesic_m, towel.pairs, pr2(), config);
  const std::vector<uint8_t> locatable =
      locatable_vertices(laid_->camera, m.best().laid, towel.garment.mesh.triangles);
  ASSERT_TRUE(planner.use_laid_start(m.best().state, m.best().laid, locatable));
  // The bottom corners: the truth's top ones are the towel's desired pair already.
  const std::array goal{towel.landmark("bottom_left"), towel.landmark("bottom_right")};
  const PlanOutcome outcome = planner.plan(m.best().state, goal);
  ASSERT_TRUE(outcome.ok()) << outcome.explanation;
  ASSERT_FALSE(outcome.plan->steps.empty());
  const PlanStep& first = outcome.plan->steps.front();
  const cv::Mat1b mask = vision::segment_garment(laid_->frame, {}, {});
  const LocatedGrasps found =
      require(locate_grasp_targets(laid_->camera, laid_->table, m.best().laid,
                                   towel.garment.mesh.triangles, mask, first.to, config.grasp));
  for (const LocatedGrasp* g : {&found.left, &found.right}) {
    const Eigen::Vector3d truth = laid_->positions_m.col(g->vertex);
    EXPECT_LT((g->point_m.head<2>() - truth.head<2>()).norm(), 0.03)
        << "vertex " << g->vertex << " of (" << first.to.left << ", " << first.to.right
        << "), planned from (" << m.best().state.left << ", " << m.best().state.right << ")";
  }
}

TEST_F(LaidStateMatchInWorld, TheRightEstimateStandsOrGivesWayToANearNeighbour) {
  const LaidStateMatch m = match(truth_);
  EXPECT_LT(off_truth_m(m.best().state), 0.05)
      << "best (" << m.best().state.left << ", " << m.best().state.right << ") overlap "
      << m.best().overlap << ", the estimate's " << m.estimate_overlap;
  EXPECT_GT(m.estimate_overlap, 0.7);
}

// unfurld's first lay-down also lays every state whose hang the tables hold (the whole article
// at the two-point view's separation), each charged by the belief. From an estimate whose right
// gripper is half the towel away, that search finds what the world held (up to the towel's
// symmetries), where the neighbourhood alone did not (the test above), every other state
// charged as one 5 nats down.
TEST_F(LaidStateMatchInWorld, TheWholeArticleSearchFindsWhatWasHeldFromAFarEstimate) {
  const auto& towel = small_towel();
  const robot::RobotModel& robot = pr2();
  const int n = int(towel.geodesic_m.rows());
  const double separation_m = towel.record(truth_.left, truth_.right).separation_m;
  // The whole table at the world's separation, one simulation per unordered pair, as unfurld's
  // pair cache holds it.
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) pairs.emplace_back(i, j);
  }
  std::vector<std::optional<Eigen::Matrix3Xd>> hangs(pairs.size());
  {
    ThreadPool pool(2);
    std::vector<std::unique_ptr<sim::IpmSolver>> solvers;
    for (size_t w = 0; w < pool.size(); ++w)
      solvers.push_back(std::make_unique<sim::IpmSolver>(*model_));
    pool.parallel_for(pairs.size(), [&](size_t k, size_t worker) {
      hangs[k] = simulated_hangs(*solvers[worker], separation_m)({pairs[k].first, pairs[k].second});
    });
  }
  const HangOf hang_of = [&](GraspState s) -> std::optional<Eigen::Matrix3Xd> {
    const auto at =
        std::lower_bound(pairs.begin(), pairs.end(),
                         std::pair(std::min(s.left, s.right), std::max(s.left, s.right)));
    return hangs[size_t(at - pairs.begin())];
  };
  const GraspState estimate{towel.landmark("top_left"), towel.landmark("bottom_left")};
  const double charge = 5 * LaidStateMatchOptions{}.belief_penalty_per_nat;
  std::vector<PriorState> every;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i != j) every.push_back({{i, j}, charge});
    }
  }
  const auto planned_hang = hang_of(estimate);
  ASSERT_TRUE(planned_hang.has_value());
  const LaidDown planned = moved_to_release(
      require(lay_down(*planned_hang, estimate.left, estimate.right, robot.table, {})),
      (laid_->predicted.left_gripper_m + laid_->predicted.right_gripper_m) / 2, robot.table);
  const cv::Mat1b mask = vision::segment_garment(laid_->frame, {}, {});
  size_t laid_count = 0;
  const LaidStateMatch m = require(match_laid_state(
      laid_->camera, robot.table, {}, planned, estimate, towel.geodesic_m,
      towel.garment.mesh.triangles, mask, hang_of, {}, {}, every, [&] { ++laid_count; }));
  EXPECT_GE(laid_count, every.size()) << "every state is scored once, the estimate with them";
  // Measured 896 of 2352: the rest hang too deep or too wide for lay_down's placement.
  EXPECT_GT(m.candidates.size(), every.size() / 3) << "a search of many states, not a few";
  const auto& uv = towel.garment.rest_uv_m;
  const eval::GraspError error =
      eval::grasp_error(towel.garment, m.best().state.left, m.best().state.right,
                        uv.col(truth_.left), uv.col(truth_.right));
  // Measured: the best (0, 15), 0 cm from the held pair up to symmetries, covers 0.874; the
  // estimate 0.459 (the test prints them).
  EXPECT_LT(error.best_m, eval::kGraspToleranceM)
      << "best (" << m.best().state.left << ", " << m.best().state.right << ") overlap "
      << m.best().overlap << ", the estimate's " << m.estimate_overlap;
  std::cout << "[ figures  ] " << m.candidates.size() << " states laid; the best ("
            << m.best().state.left << ", " << m.best().state.right << ") covers "
            << m.best().overlap << ", " << error.best_m * 100
            << " cm from what was held (up to symmetries); the estimate covers "
            << m.estimate_overlap << "\n";
}

// The small t-shirt the cross-article tests lay beside the towel: the catalogue's t-shirt cut to
// about the small towel's size (0.30 m across the chest, 0.42 m long, 0.12 m sleeves), its
// geodesics, no tables.
struct OtherArticle {
  garment::GarmentMesh garment;
  Eigen::MatrixXd geodesic_m;
  std::unique_ptr<sim::ClothModel> model;
};

const OtherArticle& small_tshirt() {
  static const OtherArticle cached = [] {
    auto spec =
        require(garment::load_garment(testing::source_dir() + "/garments/test/tshirt_m.yaml"));
    // In steps: the catalogue checks the sleeve against the chest at each.
    spec = require(garment::make_variant(spec, "sleeve_length_m", -0.04));
    spec = require(garment::make_variant(spec, "chest_width_m", -0.22));
    spec = require(garment::make_variant(spec, "sleeve_length_m", -0.04));
    spec = require(garment::make_variant(spec, "body_length_m", -0.30));
    OtherArticle out;
    out.garment = require(garment::build_garment_mesh_near(spec, 100));
    ThreadPool pool(2);
    out.geodesic_m = require(garment::geodesic_distances(out.garment.mesh, &pool));
    out.model = std::make_unique<sim::ClothModel>(
        require(sim::ClothModel::create(out.garment.mesh, 1.03, spec.id)));
    return out;
  }();
  return cached;
}

// The t-shirt's states that a taut spread could not tell from the towel's held pair: every pair
// whose cloth between lies within 4 cm of the towel's, up to `most`, nearest first.
std::vector<PriorState> tshirt_states_as_long_as(double between_m, size_t most) {
  const Eigen::MatrixXd& g = small_tshirt().geodesic_m;
  std::vector<std::pair<double, GraspState>> near;
  for (int i = 0; i < int(g.rows()); ++i) {
    for (int j = 0; j < int(g.rows()); ++j) {
      if (i != j && std::abs(g(i, j) - between_m) < 0.04)
        near.push_back({std::abs(g(i, j) - between_m), {i, j}});
    }
  }
  std::stable_sort(near.begin(), near.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<PriorState> out;
  for (size_t k = 0; k < near.size() && k < most; ++k) out.push_back({near[k].second, 0.0});
  return out;
}

// unfurld's first lay-down lays the likeliest states of the articles next in the belief as the
// robot laid the identified one (lay_states_as_planned). The world's towel lies on the table:
// the towel's true state covers it better than any t-shirt state as long along the cloth.
TEST_F(LaidStateMatchInWorld, AnotherArticlesStatesCoverTheLaidTowelWorseThanItsOwn) {
  const auto& towel = small_towel();
  const robot::RobotModel& robot = pr2();
  const OtherArticle& tshirt = small_tshirt();
  const double separation_m = towel.record(truth_.left, truth_.right).separation_m;
  sim::IpmSolver solver(*tshirt.model);
  const HangOf tshirt_hang = simulated_hangs(solver, separation_m);
  const cv::Mat1b mask = vision::segment_garment(laid_->frame, {}, {});
  const LaidDown planned = moved_to_release(
      laid_->predicted, (laid_->predicted.left_gripper_m + laid_->predicted.right_gripper_m) / 2,
      robot.table);
  const std::vector<PriorState> states =
      tshirt_states_as_long_as(towel.geodesic_m(truth_.left, truth_.right), 40);
  ASSERT_GE(states.size(), 20u);
  const std::vector<LaidStateCandidate> laid_tshirts =
      lay_states_as_planned(laid_->camera, robot.table, {}, planned, int(tshirt.geodesic_m.rows()),
                            tshirt.garment.mesh.triangles, mask, tshirt_hang, states);
  ASSERT_GE(laid_tshirts.size(), states.size() / 2) << "most t-shirt states lay down";
  for (size_t k = 1; k < laid_tshirts.size(); ++k) {
    EXPECT_GE(laid_tshirts[k - 1].score, laid_tshirts[k].score);
  }
  const LaidStateMatch own = match(truth_);
  // Measured: the towel's best 0.87, the t-shirt's best 0.79 (the test prints them).
  const LaidStateCandidate& tshirt_best = laid_tshirts.front();
  EXPECT_GT(own.best().overlap, tshirt_best.overlap + LaidStateMatchOptions{}.other_article_margin)
      << "the t-shirt's (" << tshirt_best.state.left << ", " << tshirt_best.state.right
      << ") covers " << tshirt_best.overlap << ", the towel's best " << own.best().overlap;
  std::cout << "[ figures  ] the towel's best covers " << own.best().overlap << ", the best of "
            << laid_tshirts.size() << " t-shirt states " << tshirt_best.overlap << "\n";
}

TEST(LaidStateMatch, StatesLaidAsPlannedAreChargedTheirPenaltyAndLeaveOutWhatCannotLie) {
  const auto& towel = small_towel();
  const robot::RobotModel& robot = pr2();
  const GraspState held{towel.landmark("top_left"), towel.landmark("top_right")};
  const LaidDown planned = require(lay_down(towel.record(held.left, held.right).positions_m,
                                            held.left, held.right, robot.table, {}));
  const auto calibration = require(
      vision::load_camera_calibration(testing::source_dir() + "/firmware-config/camera.yaml"));
  vision::PinholeCamera camera = calibration.stereo.left;
  const auto angles = require(
      robot.head_angles_to_look_at(planned.positions_m.rowwise().mean(), robot::StereoEye::left));
  camera.world_from_camera =
      robot.head_camera_pose(angles.pan_rad, angles.tilt_rad, robot::StereoEye::left);
  const auto& triangles = towel.garment.mesh.triangles;
  const cv::Mat1b seen = vision::render_silhouette(camera, planned.positions_m, triangles);
  const int n = int(towel.geodesic_m.rows());
  const GraspState bottom{towel.landmark("bottom_left"), towel.landmark("bottom_right")};
  const GraspState no_hang{towel.landmark("top_left"), towel.landmark("bottom_left")};
  const HangOf hang_of = [&](GraspState s) -> std::optional<Eigen::Matrix3Xd> {
    if (s == no_hang) return std::nullopt;
    const sim::PairRecord& r = towel.record(s.left, s.right);
    return Eigen::Map<const Eigen::Matrix3Xf>(r.positions_m.data(), 3, Eigen::Index(n))
        .cast<double>();
  };
  const PriorState states[] = {{bottom, 0.3},  {held, 0.1},   {held, 0.0},
                               {no_hang, 0.0}, {{0, n}, 0.0}, {{3, 3}, 0.0}};
  const std::vector<LaidStateCandidate> laid =
      lay_states_as_planned(camera, robot.table, {}, planned, n, triangles, seen, hang_of, states);
  // The held pair once (its first entry), the bottom corners; not the one without a hang, a
  // vertex out of range or one vertex twice.
  ASSERT_EQ(laid.size(), 2u);
  EXPECT_EQ(laid[0].state, held);
  EXPECT_DOUBLE_EQ(laid[0].penalty, 0.1);
  EXPECT_NEAR(laid[0].overlap, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(laid[0].score, laid[0].overlap - 0.1);
  EXPECT_EQ(laid[1].state, bottom);
  EXPECT_DOUBLE_EQ(laid[1].score, laid[1].overlap - 0.3);
  EXPECT_DOUBLE_EQ(laid[1].offset_m, 0.0);
  // Let go where the planned lay-down let go.
  EXPECT_LT(((laid[1].laid.left_gripper_m + laid[1].laid.right_gripper_m) / 2 -
             (planned.left_gripper_m + planned.right_gripper_m) / 2)
                .norm(),
            1e-9);
}

}  // namespace
}  // namespace unfurl::plan
