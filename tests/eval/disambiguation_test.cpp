#include "unfurl/eval/disambiguation.hpp"

#include <gtest/gtest.h>

#include "../support/test_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/estimate/candidate_set.hpp"
#include "unfurl/estimate/contour_likelihood.hpp"
#include "unfurl/estimate/estimator.hpp"
#include "unfurl/estimate/feature_weight_fit.hpp"
#include "unfurl/eval/disambiguation_report.hpp"
#include "unfurl/eval/observation_file.hpp"
#include "unfurl/eval/training_labels.hpp"
#include "unfurl/eval/world_sequence.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"

namespace unfurl::eval {
namespace {

using testing_support::require;
using testing_support::source_dir;

TEST(GraspError, CountsTheGarmentsSymmetriesAndNothingElse) {
  const auto towel_spec =
      require(garment::load_garment(source_dir() + "/garments/test/hand_towel.yaml"));
  const auto towel = require(garment::build_garment_mesh_near(towel_spec, 120));
  const int tl = towel.landmarks.at("top_left"), tr = towel.landmarks.at("top_right");
  const int bl = towel.landmarks.at("bottom_left"), br = towel.landmarks.at("bottom_right");
  const auto uv = [&](int v) { return Eigen::Vector2d(towel.rest_uv_m.col(v)); };
  // Held at (top-left, bottom-right); estimated (bottom-right, top-left): the towel turned
  // half a turn in its plane, which hangs the same.
  const auto turned = grasp_error(towel, br, tl, uv(tl), uv(br));
  EXPECT_NEAR(turned.direct_m, (uv(tl) - uv(br)).norm(), 1e-9);
  EXPECT_NEAR(turned.best_m, 0.0, 1e-9);
  // (top-left, top-right) is not (top-left, bottom-left) under any symmetry.
  EXPECT_GT(grasp_error(towel, tl, tr, uv(tl), uv(bl)).best_m, 0.4);

  const auto shirt_spec =
      require(garment::load_garment(source_dir() + "/garments/test/tshirt_m.yaml"));
  const auto shirt = require(garment::build_garment_mesh_near(shirt_spec, 200));
  const int ls = shirt.landmarks.at("left_shoulder"), rs = shirt.landmarks.at("right_shoulder");
  const auto suv = [&](int v) { return Eigen::Vector2d(shirt.rest_uv_m.col(v)); };
  // Left/right mirrored: the shirt seen from the back.
  EXPECT_NEAR(grasp_error(shirt, rs, ls, suv(ls), suv(rs)).best_m, 0.0, 1e-9);
  // But a shirt is not symmetric top to bottom: the hem is not the shoulders.
  const int hem = shirt.landmarks.at("left_hem");
  EXPECT_GT(grasp_error(shirt, hem, rs, suv(ls), suv(rs)).best_m, 0.3);
}

TEST(MassNearTruth, SumsTheStatesWithinFiveCentimetresOfThePointsHeldUpToTheMirror) {
  const auto spec = require(garment::load_garment(source_dir() + "/garments/test/tshirt_m.yaml"));
  const auto shirt = require(garment::build_garment_mesh_near(spec, 200));
  const int ls = shirt.landmarks.at("left_shoulder"), rs = shirt.landmarks.at("right_shoulder");
  const int hem = shirt.landmarks.at("left_hem");
  world::GroundTruth truth;
  truth.held[0].push_back({0, garment::Sheet::outline, shirt.rest_uv_m.col(ls)});
  truth.held[1].push_back({0, garment::Sheet::outline, shirt.rest_uv_m.col(rs)});
  // Held by the shoulders: (ls, rs) and its mirror (rs, ls) are right, (hem, rs) is not.
  auto pairs = require(estimate::Belief::two_grippers(
      {{{ls, rs}, {rs, ls}, {hem, rs}}}, {{std::log(0.2), std::log(0.3), std::log(0.5)}}));
  EXPECT_NEAR(mass_near_truth(pairs, 0, shirt, truth, estimate::Gripper::left), 0.5, 1e-12);

  // One gripper: the right one holds the right shoulder. Of a uniform belief, the vertices
  // within 5 cm of it or of its mirror image, the left shoulder, and no others.
  const int n = int(shirt.rest_uv_m.cols());
  const std::vector<int> counts{n};
  const auto uniform = estimate::Belief::uniform_one_gripper(counts);
  int near = 0;
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector2d p = shirt.rest_uv_m.col(v);
    near += (p - shirt.rest_uv_m.col(rs)).norm() <= 0.05 ||
            (p - shirt.rest_uv_m.col(ls)).norm() <= 0.05;
  }
  EXPECT_GE(near, 2);  // at least both shoulders
  EXPECT_NEAR(mass_near_truth(uniform, 0, shirt, truth, estimate::Gripper::right), double(near) / n,
              1e-12);
  // The holder's point counts, not the other gripper's: held 1 m off the garment, nothing is near.
  world::GroundTruth off = truth;
  off.held[1][0].catalogue_uv_m = Eigen::Vector2d(0, 2.0);
  EXPECT_EQ(mass_near_truth(uniform, 0, shirt, off, estimate::Gripper::right), 0.0);
  EXPECT_EQ(mass_near_truth(pairs, 0, shirt, off, estimate::Gripper::left), 0.0);
}

// The head cameras of the shipped calibration and robot model, where `settings` hang the garment.
SequenceCameras shipped_cameras(const WorldSequenceSettings& settings) {
  const auto calibration =
      require(vision::load_camera_calibration(source_dir() + "/firmware-config/camera.yaml"));
  const auto robot = require(robot::load_robot_model(source_dir() + "/firmware-config/pr2.yaml"));
  return require(sequence_cameras(robot, calibration.stereo, settings));
}

// One whole run in the world: the hand towel among itself and a much smaller towel. Slow (the
// MuJoCo cloth runs ~20 s); the full evaluation is `unfurl-eval disambiguation`.
TEST(WorldDisambiguation, IdentifiesTheTowelFromRenderedFramesAndWritesAReport) {
  const auto towel =
      require(garment::load_garment(source_dir() + "/garments/test/hand_towel.yaml"));
  const auto narrow = require(garment::make_variant(towel, "width_m", -0.25));
  const auto small = require(garment::make_variant(narrow, "length_m", -0.45));
  ThreadPool pool(2);
  estimate::CandidateOptions options;
  options.target_triangles = 120;
  std::vector<garment::GarmentSpec> specs{towel, small};
  specs[1].id = "small_towel";
  const auto candidates = require(estimate::build_candidates(specs, pool, options));

  WorldSequenceSettings settings;
  settings.lowest_point_regrasps = 1;
  const auto cameras = shipped_cameras(settings);
  const auto sequences = run_world_sequences(std::span(&towel, 1), 1, 3, cameras, settings, 1);
  ASSERT_EQ(sequences.size(), 1u);
  ASSERT_TRUE(sequences[0]) << sequences[0].error().message;
  const WorldSequence& sequence = *sequences[0];
  ASSERT_EQ(sequence.steps.size(), 3u);
  ASSERT_EQ(sequence.truth.size(), 3u);
  EXPECT_EQ(sequence.steps[2].kind, StepKind::second_grasp_and_spread);
  // The separation is on the ladder.
  EXPECT_NEAR(std::fmod(sequence.separation_m + 1e-9, settings.view_separation.step_m), 0.0, 1e-6);
  // After the spread both grippers hold.
  EXPECT_FALSE(sequence.truth[2].held[0].empty());
  EXPECT_FALSE(sequence.truth[2].held[1].empty());

  estimate::PairSimulationCache cache;
  const estimate::EstimatorParameters parameters;
  const Disambiguation result = score_sequence(sequence, candidates, parameters, cache, pool);
  ASSERT_EQ(result.failure, "");
  EXPECT_EQ(result.true_article, 0);
  EXPECT_TRUE(result.article_correct);
  EXPECT_EQ(result.heights_m.size(), 2u);
  EXPECT_GT(result.contour.states, 0u);
  EXPECT_TRUE(result.view.has_value());
  EXPECT_FALSE(result.map_predicted_px.empty());
  EXPECT_GE(result.truth_vertices[0], 0);
  // Both states' predicted contours are scored against the observed one; the same state, the
  // same cost.
  EXPECT_TRUE(std::isfinite(result.map_cost));
  ASSERT_FALSE(result.truth_predicted_px.empty());
  EXPECT_TRUE(std::isfinite(result.truth_cost));
  EXPECT_GT(result.truth_cost, 0.0);
  if (result.map_grasp ==
      estimate::GraspState{result.truth_vertices[0], result.truth_vertices[1]}) {
    EXPECT_DOUBLE_EQ(result.map_cost, result.truth_cost);
  }
  // The pick-up's hang and the regrasp's, each against the towel's simulation; the regrasp's
  // holder is the vertex the pick-up's hang was regrasped at.
  ASSERT_EQ(result.hangs.size(), 2u);
  EXPECT_EQ(result.hangs[0].grasped, result.hangs[1].held);
  for (const auto& hang : result.hangs) {
    EXPECT_GT(hang.world_hang_m, 0.1);
    EXPECT_GE(hang.lowest_shortfall_m, 0.0);
  }

  // The view as a decision (unfurl-fit's contour fit): the states the estimator held before the
  // view, each with its cost and whether it is right. Under the parameters' own f and d its
  // posterior mass on the right states is the estimator's after the whole sequence.
  const auto decision = require(label_view_decision(sequence, candidates, parameters, cache, pool));
  ASSERT_FALSE(decision.cost.empty());
  // The same run labelled again is the same decision, state for state (a replay's rounding must
  // not move which states are live: Belief::prune_by_mass keeps ties together).
  // Labelled again for the feature-weight fit, it also brings the predicted contours of the right
  // states and of the likeliest others: at the parameters' weights they cost what was scored.
  const auto again = require(label_view_decision(sequence, candidates, parameters, cache, pool, {},
                                                 WeightFitSampling{0.99, 200}));
  ASSERT_EQ(again.cost.size(), decision.cost.size());
  for (size_t k = 0; k < again.cost.size(); ++k) {
    EXPECT_NEAR(again.cost[k], decision.cost[k], 1e-6 * (1 + decision.cost[k]));
    EXPECT_NEAR(again.log_prior[k], decision.log_prior[k], 1e-6);
  }
  ASSERT_FALSE(again.observed_px.empty());
  ASSERT_EQ(again.kept.size(), again.kept_predicted_px.size());
  const auto kept_right = std::count_if(again.kept.begin(), again.kept.end(),
                                        [&](int k) { return again.correct[size_t(k)] != 0; });
  EXPECT_EQ(kept_right, std::count(again.correct.begin(), again.correct.end(), 1));
  EXPECT_LE(again.kept.size(), 200u + size_t(kept_right));
  EXPECT_GT(again.kept.size(), size_t(kept_right));
  const estimate::LabelledView rescored =
      estimate::rescore_kept_states(again, parameters.feature_weights, parameters.dtw_band, pool);
  for (size_t i = 0; i < again.kept.size(); ++i) {
    if (again.kept_predicted_px[i].empty()) continue;
    const double scored = decision.cost[size_t(again.kept[i])];
    EXPECT_NEAR(rescored.cost[i], scored, 1e-6 * (1 + scored)) << "kept state " << i;
  }
  EXPECT_EQ(decision.cost.size(), decision.log_prior.size());
  // The right states may all have been pruned before the view (the sanitizer build's world run
  // held the towel where none survived): then their mass is 0 on both sides, and the likeliest
  // states' probabilities below still check the posterior.
  const auto right_states = std::count(decision.correct.begin(), decision.correct.end(), 1);
  EXPECT_LT(size_t(right_states), decision.cost.size());
  std::vector<double> log_posterior;
  for (size_t k = 0; k < decision.cost.size(); ++k) {
    log_posterior.push_back(decision.log_prior[k] +
                            estimate::contour_log_likelihood(decision.cost[k], parameters));
  }
  const double top = *std::max_element(log_posterior.begin(), log_posterior.end());
  double all = 0, right = 0;
  for (size_t k = 0; k < log_posterior.size(); ++k) {
    all += std::exp(log_posterior[k] - top);
    if (decision.correct[k]) right += std::exp(log_posterior[k] - top);
  }
  estimate::Estimator estimator(candidates, parameters, cache, pool);
  ASSERT_TRUE(replay(observable_part(sequence), estimator));
  const estimate::Belief& after = estimator.belief();
  const world::GroundTruth& held = sequence.truth.back();
  double right_after = 0;
  for (int s = 0; s < after.state_count(0); ++s) {
    const estimate::GraspState g = after.grasp_state(0, s);
    if (grasp_error(*candidates[0].garment, g.first_vertex, g.second_vertex,
                    held.held[0].front().catalogue_uv_m, held.held[1].front().catalogue_uv_m)
            .best_m <= kGraspToleranceM) {
      right_after += std::exp(after.log_probability(0, s));
    }
  }
  EXPECT_NEAR(right / all, right_after, 1e-6);
  // The truth trace ends on the same mass, after an entry for every update of the belief: height,
  // regrasp, height, second grasp, view.
  ASSERT_EQ(result.truth_trace.size(), 5u);
  EXPECT_EQ(result.truth_trace[1].update, BeliefUpdate::lowest_point_regrasp);
  EXPECT_EQ(result.truth_trace[4].update, BeliefUpdate::two_gripper_view);
  EXPECT_NEAR(result.truth_trace.back().near_truth, right_after, 1e-9);
  EXPECT_NEAR(result.truth_trace.back().article, after.article_marginal()[0], 1e-9);
  EXPECT_EQ(result.truth_trace.back().held_vertex, result.truth_vertices);
  std::vector<double> posterior;
  for (const double lp : log_posterior) posterior.push_back(std::exp(lp - top) / all);
  std::sort(posterior.rbegin(), posterior.rend());
  const auto likeliest = after.top_k(5);
  ASSERT_FALSE(likeliest.empty());
  for (size_t i = 0; i < likeliest.size() && i < posterior.size(); ++i) {
    EXPECT_NEAR(likeliest[i].probability, posterior[i], 1e-6) << "the " << i << "th likeliest";
  }

  RunRecord record{
      result, {"hand_towel", "small_towel"}, alignment_picture(sequence, result, parameters)};
  EXPECT_FALSE(record.picture.empty());
  const auto dir = std::filesystem::temp_directory_path() / "unfurl-eval-test";
  std::filesystem::remove_all(dir);
  const SettingResults setting{"all", {record}, {}};
  ASSERT_TRUE(
      write_disambiguation_report(dir.string(), std::span(&setting, 1), "test", "defaults"));
  const auto report = require(read_file((dir / "report.md").string()));
  EXPECT_NE(report.find("| All test articles | "), std::string::npos);
  EXPECT_NE(report.find("all-0.png"), std::string::npos);
  EXPECT_NE(report.find("## How the world hangs against the simulation"), std::string::npos);
  EXPECT_NE(report.find("| after regrasp 1 | 1 |"), std::string::npos);
  // The run's row names the view's separation and both DTW costs, rounded.
  EXPECT_NE(
      report.find(cat(" | ", std::round(sequence.separation_m * 100) / 100, " | ",
                      std::lround(result.map_cost), " / ", std::lround(result.truth_cost), " | ")),
      std::string::npos)
      << report;
  EXPECT_TRUE(std::filesystem::exists(dir / "all-0.png"));
  std::filesystem::remove_all(dir);
}

// unfurld's sequence (hang.second_grasp: below_holder after the lowest-pair view) in the world:
// the right gripper lets go of the lowest point, the left keeps its end, and the right one takes
// the cloth 0.3 m below it, at the cloth's edge. Slow like the test above.
TEST(WorldDisambiguation, UnfurldsSequenceTakesTheClothBelowTheHolderAndIsScoredAtBothViews) {
  const auto towel =
      require(garment::load_garment(source_dir() + "/garments/test/hand_towel.yaml"));
  ThreadPool pool(2);
  estimate::CandidateOptions options;
  options.target_triangles = 120;
  const auto candidates = require(estimate::build_candidates(std::span(&towel, 1), pool, options));
  WorldSequenceSettings settings;
  settings.lowest_point_regrasps = 1;
  settings.below_holder = BelowHolderSequence{.depth_m = 0.30, .aim = BelowHolderAim::cloth_edge};
  const auto cameras = shipped_cameras(settings);
  const auto sequences = run_world_sequences(std::span(&towel, 1), 1, 3, cameras, settings, 1);
  ASSERT_TRUE(sequences[0]) << sequences[0].error().message;
  const WorldSequence& sequence = *sequences[0];
  ASSERT_EQ(sequence.steps.size(), 5u);
  ASSERT_EQ(sequence.truth.size(), 5u);
  EXPECT_EQ(sequence.steps[2].kind, StepKind::second_grasp_and_spread);
  EXPECT_EQ(sequence.steps[3].kind, StepKind::release_and_hang);
  EXPECT_EQ(sequence.steps[4].kind, StepKind::below_holder_grasp_and_spread);
  // The straight line from the holder to the point taken at the cloth's edge 0.3 m below it
  // (within 2 cm): at least that long, and the estimator's least length of cloth between them.
  EXPECT_GE(sequence.steps[4].below_holder_depth_m, 0.28);
  EXPECT_LT(sequence.steps[4].below_holder_depth_m, 0.8);
  // After the release only the left gripper holds, the same point it held in the lowest pair.
  const auto& pair = sequence.truth[2];
  const auto& released = sequence.truth[3];
  ASSERT_FALSE(pair.held[0].empty());
  ASSERT_FALSE(released.held[0].empty());
  EXPECT_TRUE(released.held[1].empty());
  EXPECT_LT((released.held[0].front().catalogue_uv_m - pair.held[0].front().catalogue_uv_m).norm(),
            0.02);
  // Then both hold; what hung 0.3 m below the left gripper is at least about that far from it
  // along the towel (no path is shorter than the straight line). It can be much farther: the
  // cloth's edge at that height was 0.86 m from the corner held, the towel hanging folded.
  const auto& last = sequence.truth[4];
  ASSERT_FALSE(last.held[0].empty());
  ASSERT_FALSE(last.held[1].empty());
  const double apart_m =
      (last.held[1].front().catalogue_uv_m - last.held[0].front().catalogue_uv_m).norm();
  EXPECT_GT(apart_m, 0.22);

  estimate::PairSimulationCache cache;
  const estimate::EstimatorParameters parameters;
  const Disambiguation result = score_sequence(sequence, candidates, parameters, cache, pool);
  ASSERT_EQ(result.failure, "");
  // Heights after the pick-up, the regrasp and the release; both views scored.
  EXPECT_EQ(result.heights_m.size(), 3u);
  EXPECT_TRUE(result.lowest_pair_view.scored);
  EXPECT_TRUE(result.lowest_pair_view.article_correct);  // the only candidate
  EXPECT_TRUE(std::isfinite(result.grasp_error_m));
  // height, regrasp, height, second grasp, view, release, height, second grasp, view.
  ASSERT_EQ(result.truth_trace.size(), 9u);
  EXPECT_EQ(result.truth_trace[5].update, BeliefUpdate::release);
  EXPECT_EQ(result.truth_trace[8].update, BeliefUpdate::two_gripper_view);
  // Letting go learns nothing: the release's belief over the kept end is the pair's marginal, so
  // the truth's mass near the kept end is at least the pair's near both ends.
  EXPECT_GE(result.truth_trace[5].near_truth + 1e-9, result.truth_trace[4].near_truth);
  EXPECT_EQ(result.truth_trace.back().held_vertex, result.truth_vertices);

  // The report says how both views scored.
  RunRecord record{result, {"hand_towel"}, alignment_picture(sequence, result, parameters)};
  const auto dir = std::filesystem::temp_directory_path() / "unfurl-eval-below-holder-test";
  std::filesystem::remove_all(dir);
  const SettingResults setting{"correct", {record}, {}};
  ASSERT_TRUE(
      write_disambiguation_report(dir.string(), std::span(&setting, 1), "test", "defaults"));
  const auto report = require(read_file((dir / "report.md").string()));
  const std::string row =
      cat("| Correct article only | 1 | – | ", result.lowest_pair_view.grasp_correct ? "100" : "0");
  EXPECT_NE(report.find(row), std::string::npos) << report;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace unfurl::eval
