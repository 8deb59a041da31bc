#include "unfurl/eval/disambiguation.hpp"

#include <gtest/gtest.h>

#include "../support/test_support.hpp"

#include <cstdlib>
#include <filesystem>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/estimate/candidate_set.hpp"
#include "unfurl/eval/disambiguation_report.hpp"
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

  const auto calibration =
      require(vision::load_camera_calibration(source_dir() + "/firmware-config/camera.yaml"));
  const auto robot = require(robot::load_robot_model(source_dir() + "/firmware-config/pr2.yaml"));
  WorldSequenceSettings settings;
  settings.lowest_point_regrasps = 1;
  const auto cameras = require(sequence_cameras(robot, calibration.stereo, settings));
  const auto sequences = run_world_sequences(std::span(&towel, 1), 1, 3, cameras, settings, 1);
  ASSERT_EQ(sequences.size(), 1u);
  ASSERT_TRUE(sequences[0]) << sequences[0].error().message;
  const WorldSequence& sequence = *sequences[0];
  ASSERT_EQ(sequence.steps.size(), 3u);
  ASSERT_EQ(sequence.truth.size(), 3u);
  EXPECT_EQ(sequence.steps[2].kind, StepKind::second_grasp_and_spread);
  // The separation is on the ladder.
  EXPECT_NEAR(std::fmod(sequence.separation_m + 1e-9, settings.separation_step_m), 0.0, 1e-6);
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
  EXPECT_TRUE(std::filesystem::exists(dir / "all-0.png"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace unfurl::eval
