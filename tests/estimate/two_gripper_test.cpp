// The two-gripper phase (§IV-C): the second-grasp transition, the contour likelihood, the pair
// simulation cache and the contour update.
//
// The observation in the contour tests is rendered from a different, finer mesh of the hand
// towel (its own triangulation and simulation), so the predicted and observed silhouettes are
// never the same polygons. That is still our simulator on both sides: these tests check the
// mechanics; the estimator's accuracy is measured in the independent world (unfurl-eval).
#include <gtest/gtest.h>

#include "../support/test_support.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>

#include "test_articles.hpp"
#include "unfurl/estimate/contour_likelihood.hpp"
#include "unfurl/estimate/contour_update.hpp"
#include "unfurl/estimate/height_model.hpp"
#include "unfurl/estimate/transition.hpp"
#include "unfurl/estimate/view_picture.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/sim/cloth_model.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/mask_region.hpp"
#include "unfurl/vision/silhouette.hpp"

namespace unfurl::estimate {
namespace {

using testing_support::require;
using testing_support::source_dir;

double total_mass(const Belief& belief) {
  double total = 0;
  for (int a = 0; a < belief.article_count(); ++a) {
    for (int s = 0; s < belief.state_count(a); ++s) total += belief.probability(a, s);
  }
  return total;
}

// The vertex of `model` nearest to the rest point (x, y).
int nearest_vertex(const sim::ClothModel& model, double x_m, double y_m) {
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (int v = 0; v < model.vertex_count(); ++v) {
    const double d = std::hypot(model.rest_m()(0, v) - x_m, model.rest_m()(1, v) - y_m);
    if (d < best_d) best_d = d, best = v;
  }
  return best;
}

// Rest-plane distance from vertex v of `model` to (x, y) under the best of the rectangle's four
// symmetries (a towel held at mirrored points hangs identically), both points mirrored alike.
double towel_pair_error_m(const sim::ClothModel& model, const GraspState& estimate,
                          const Eigen::Vector2d& left_truth, const Eigen::Vector2d& right_truth,
                          double length_m) {
  double best = std::numeric_limits<double>::infinity();
  for (int mirror_x = 0; mirror_x < 2; ++mirror_x) {
    for (int mirror_y = 0; mirror_y < 2; ++mirror_y) {
      const auto map = [&](Eigen::Vector2d p) {
        if (mirror_x) p.x() = -p.x();
        if (mirror_y) p.y() = length_m - p.y();
        return p;
      };
      const auto rest = [&](int v) { return Eigen::Vector2d(model.rest_m().col(v).head<2>()); };
      const double error = std::max((rest(estimate.first_vertex) - map(left_truth)).norm(),
                                    (rest(estimate.second_vertex) - map(right_truth)).norm());
      best = std::min(best, error);
    }
  }
  return best;
}

TEST(SecondGraspTransition, KeepsEachArticlesMassAndOrdersPairsByGripper) {
  const auto& towels = testing::towels();
  std::vector<int> counts;
  for (const auto& c : towels) counts.push_back(c.vertex_count());
  Belief one = Belief::uniform_one_gripper(counts);
  // Article 0 twice as likely as each of the others.
  one.log_probabilities(0)[0] += std::log(2.0);
  ASSERT_TRUE(one.normalise());
  const auto before = one.article_marginal();
  EstimatorParameters parameters;
  for (const double outlier : {0.0, 0.1})
    for (const Gripper holding : {Gripper::left, Gripper::right}) {
      SCOPED_TRACE(outlier);
      parameters.lowest_point_outlier_fraction = outlier;
      const Belief two = second_grasp_transition(one, towels, parameters, holding);
      EXPECT_EQ(two.phase(), GraspPhase::two_grippers);
      EXPECT_NEAR(total_mass(two), 1.0, 1e-9);
      const auto after = two.article_marginal();
      for (size_t a = 0; a < after.size(); ++a) EXPECT_NEAR(after[a], before[a], 1e-8);
      // Held vertex 0 of article 0 alone: its pairs carry its own mass times T'(0 → j), the
      // softmax without j = 0 mixed with ε_t uniform over the other vertices.
      const auto row = lowest_point_row(towels[0].hanging, 0, parameters.lambda_per_m);
      const double no_self = 1 - row[0];
      const double uniform = outlier / (towels[0].vertex_count() - 1);
      double pairs_of_zero = 0;
      for (int s = 0; s < two.state_count(0); ++s) {
        const GraspState g = two.grasp_state(0, s);
        ASSERT_NE(g.first_vertex, g.second_vertex);
        const int held = holding == Gripper::left ? g.first_vertex : g.second_vertex;
        const int grasped = holding == Gripper::left ? g.second_vertex : g.first_vertex;
        if (held != 0) continue;
        pairs_of_zero += two.probability(0, s);
        EXPECT_NEAR(two.probability(0, s),
                    one.probability(0, 0) * ((1 - outlier) * row[grasped] / no_self + uniform),
                    1e-9 + 1e-6 * two.probability(0, s));
      }
      EXPECT_NEAR(pairs_of_zero, one.probability(0, 0), 1e-8);
    }
}

// One gripper holds `vertex` of the one candidate `article`, for certain.
Belief held_by(const CandidateArticle& article, int vertex) {
  Belief one = Belief::uniform_one_gripper(std::vector<int>{article.vertex_count()});
  for (int v = 0; v < article.vertex_count(); ++v) {
    if (v != vertex) one.log_probabilities(0)[v] = -std::numeric_limits<double>::infinity();
  }
  EXPECT_TRUE(one.normalise());
  return one;
}

TEST(SecondGraspTransition, TheLowestPointIsTheLikeliestSecondGrasp) {
  const auto& towel = testing::towels()[0];
  const int corner = nearest_vertex(*towel.model, -0.25, 0.9);
  const Belief one = held_by(towel, corner);
  const Belief two =
      second_grasp_transition(one, std::span(&towel, 1), EstimatorParameters{}, Gripper::right);
  const GraspState best = two.map().grasp;
  EXPECT_EQ(best.second_vertex, corner);
  // Held by one corner, the towel's lowest point is the diagonally opposite corner.
  const Eigen::Vector2d lowest = towel.model->rest_m().col(best.first_vertex).head<2>();
  EXPECT_LT((lowest - Eigen::Vector2d(0.25, 0.0)).norm(), 0.05);
}

TEST(BelowHolderRow, WeighsTheRingAtTheGraspDepthAndAlmostNothingElse) {
  // Held by 0: vertex 1 hangs 0.10 m below it, 2 and 3 within [0.30, 0.39], 4 at 0.60.
  const auto article = testing::hand_built({{0, 0.1f, 0.3f, 0.35f, 0.6f},
                                            {0.1f, 0, 0.2f, 0.25f, 0.5f},
                                            {0.3f, 0.2f, 0, 0.05f, 0.3f},
                                            {0.35f, 0.25f, 0.05f, 0, 0.25f},
                                            {0.6f, 0.5f, 0.3f, 0.25f, 0}});
  const BelowHolderGrasp grasp{0.30, 1.3, 0.03};
  const auto row = below_holder_row(article.hanging, 0, grasp);
  ASSERT_EQ(row.size(), 5u);
  EXPECT_EQ(row[0], 0.0);  // the holder has it
  EXPECT_NEAR(row[2], row[3], 1e-12);
  EXPECT_NEAR(row[1] + row[2] + row[3] + row[4], 1.0, 1e-12);
  // 0.2 m above the ring's top edge and 0.21 m past its bottom: ~e^-22 of a ring vertex.
  EXPECT_LT(row[1], 1e-8 * row[2]);
  EXPECT_LT(row[4], 1e-8 * row[2]);
  // A vertex 3 cm outside the ring weighs e^-1/2 of one inside it.
  const auto near = below_holder_row(article.hanging, 0, BelowHolderGrasp{0.33, 1.0, 0.03});
  EXPECT_NEAR(near[2] / near[3], std::exp(-0.5) / std::exp(-0.5 * std::pow(0.02 / 0.03, 2)), 1e-5);
  // The outlier part is uniform over the other four.
  const auto mixed = below_holder_row(article.hanging, 0, grasp, 0.2);
  EXPECT_NEAR(mixed[1], 0.8 * row[1] + 0.05, 1e-12);
  EXPECT_NEAR(mixed[2], 0.8 * row[2] + 0.05, 1e-12);
  EXPECT_EQ(mixed[0], 0.0);
  EXPECT_THROW(below_holder_row(article.hanging, 5, grasp), std::out_of_range);
  EXPECT_THROW(below_holder_row(article.hanging, 0, BelowHolderGrasp{0.0, 1.3, 0.03}),
               std::invalid_argument);
  EXPECT_THROW(below_holder_row(article.hanging, 0, BelowHolderGrasp{0.3, 0.9, 0.03}),
               std::invalid_argument);
}

TEST(BelowHolderTransition, PutsTheMassOnVerticesTheGraspDepthAwayOnTheCloth) {
  const auto& towel = testing::towels()[0];
  const int corner = nearest_vertex(*towel.model, -0.25, 0.9);
  const Belief one = held_by(towel, corner);
  EstimatorParameters parameters;
  parameters.lowest_point_outlier_fraction = 0;
  const BelowHolderGrasp grasp{0.25, 1.3, 0.03};
  for (const Gripper holding : {Gripper::left, Gripper::right}) {
    const Belief two =
        below_holder_transition(one, std::span(&towel, 1), parameters, holding, grasp);
    ASSERT_EQ(two.phase(), GraspPhase::two_grippers);
    EXPECT_NEAR(total_mass(two), 1.0, 1e-9);
    // On the flat towel the cloth distance is the rest-shape distance: nearly all the mass lies
    // on vertices 0.25/σ to 1.3 · 0.25 m (and three sigmas either side: the farther rings have
    // more vertices) from the held corner, and the lowest point (the opposite corner, ~1 m away)
    // gets none of it.
    const Eigen::Vector2d held_at = towel.model->rest_m().col(corner).head<2>();
    double in_ring = 0;
    for (int s = 0; s < two.state_count(0); ++s) {
      const GraspState g = two.grasp_state(0, s);
      ASSERT_EQ(holding == Gripper::left ? g.first_vertex : g.second_vertex, corner);
      const int grasped = holding == Gripper::left ? g.second_vertex : g.first_vertex;
      const double apart_m = (towel.model->rest_m().col(grasped).head<2>() - held_at).norm();
      if (apart_m > 0.25 / 1.03 - 0.09 && apart_m < 1.3 * 0.25 + 0.09)
        in_ring += two.probability(0, s);
      if (apart_m > 0.6) {
        EXPECT_LT(two.probability(0, s), 1e-6) << grasped;
      }
    }
    EXPECT_GT(in_ring, 0.98);
  }
}

TEST(Belief, TwoGripperBeliefRefusesRepeatedOrDegeneratePairs) {
  EXPECT_FALSE(Belief::two_grippers({{{0, 1}, {0, 1}}}, {{0.0, 0.0}}));
  EXPECT_FALSE(Belief::two_grippers({{{2, 2}}}, {{0.0}}));
  EXPECT_FALSE(Belief::two_grippers({{{0, 1}}}, {{0.0, 0.0}}));
  EXPECT_FALSE(Belief::two_grippers({{{0, 1}}}, {{-std::numeric_limits<double>::infinity()}}));
  auto belief = Belief::two_grippers({{{0, 1}, {1, 0}}, {{3, 4}}}, {{0.0, 0.0}, {std::log(2.0)}});
  ASSERT_TRUE(belief);
  EXPECT_NEAR(belief->probability(1, 0), 0.5, 1e-12);
  EXPECT_EQ(belief->grasp_state(0, 1), (GraspState{1, 0}));
  // Pruning removes pairs from the list.
  auto skewed = Belief::two_grippers({{{0, 1}, {1, 0}, {2, 0}}}, {{0.0, -40.0, -1.0}});
  ASSERT_TRUE(skewed);
  EXPECT_EQ(skewed->prune_by_mass(), 1u);
  EXPECT_EQ(skewed->state_count(0), 2);
  EXPECT_EQ(skewed->grasp_state(0, 1), (GraspState{2, 0}));
}

TEST(ContourLikelihood, IsANormalisedDensityContinuousAtF) {
  EstimatorParameters p;
  p.contour_uniform_cost = 300;
  p.contour_decay_per_cost = 0.02;
  const double flat = contour_log_likelihood(0, p);
  EXPECT_NEAR(flat, -std::log(300 + 50.0), 1e-12);
  EXPECT_EQ(contour_log_likelihood(299.9, p), flat);
  EXPECT_NEAR(contour_log_likelihood(300, p), flat, 1e-12);
  EXPECT_NEAR(contour_log_likelihood(350, p), flat - 1.0, 1e-12);
  // ∫₀^∞ p(c) dc = 1 (midpoint rule out to where the tail is e^-40).
  double integral = 0;
  const double step = 0.05;
  for (double c = step / 2; c < 300 + 2000; c += step) {
    integral += std::exp(contour_log_likelihood(c, p)) * step;
  }
  EXPECT_NEAR(integral, 1.0, 1e-6);
  EXPECT_EQ(contour_log_likelihood(std::numeric_limits<double>::infinity(), p),
            -std::numeric_limits<double>::infinity());
  EXPECT_THROW(contour_log_likelihood(-1, p), std::invalid_argument);
  p.contour_decay_per_cost = 0;
  EXPECT_THROW(contour_log_likelihood(1, p), std::invalid_argument);
}

TEST(PairSimulationCache, SimulatesEachPairOncePerBucketAndPlacesItAtTheGrippers) {
  const auto& towel = testing::towels()[0];
  ThreadPool pool(2);
  PairSimulationCache cache(0.01);
  EXPECT_EQ(cache.bucket_of(0.604), 60);
  EXPECT_EQ(cache.bucket_of(0.596), 60);
  EXPECT_NEAR(cache.separation_of(60), 0.60, 1e-12);
  const int a = nearest_vertex(*towel.model, -0.25, 0.9),
            b = nearest_vertex(*towel.model, 0.25, 0.9);
  const int c = nearest_vertex(*towel.model, 0.25, 0.0);
  const std::vector<std::pair<int, int>> pairs{{a, b}, {b, a}, {a, c}};
  EXPECT_EQ(cache.fill(pool, towel, pairs, 40, sim::ipm_solver_factory()), 2u);
  EXPECT_EQ(cache.fill(pool, towel, pairs, 40, sim::ipm_solver_factory()), 0u);
  EXPECT_EQ(cache.fill(pool, towel, pairs, 41, sim::ipm_solver_factory()), 2u);
  EXPECT_EQ(cache.size(), 4u);
  const auto ab = cache.find(towel, b, a, 40);
  ASSERT_TRUE(ab);
  ASSERT_EQ(ab->status, sim::SolveStatus::optimal);
  EXPECT_EQ(cache.find(towel, a, b, 40), ab);
  EXPECT_FALSE(cache.find(towel, b, c, 40));
  // 0.40 m apart (bucket 40), not along y.
  const Eigen::Vector3d left(0.8, 0.1, 1.3), right = left + Eigen::Vector3d(-0.24, -0.32, 0);
  for (const auto& [l, r] : {std::pair{a, b}, std::pair{b, a}}) {
    const Eigen::Matrix3Xd placed = place_pair_configuration(*ab, l, r, left, right);
    EXPECT_LT((placed.col(l) - left).norm(), 1e-6);
    EXPECT_LT((placed.col(r) - right).norm(), 1e-6);
    // Everything hangs below the grippers, in their vertical plane.
    const Eigen::Vector3d normal = (left - right).cross(Eigen::Vector3d::UnitZ()).normalized();
    for (int v = 0; v < placed.cols(); ++v) {
      EXPECT_LE(placed(2, v), 1.3 + 1e-4);
      EXPECT_NEAR((placed.col(v) - left).dot(normal), 0.0, 1e-4);
    }
  }
  // Two corners 0.9 m apart along the cloth cannot be held 1.5 m apart.
  const std::vector<std::pair<int, int>> far{{a, c}};
  cache.fill(pool, towel, far, 150, sim::ipm_solver_factory());
  EXPECT_EQ(cache.find(towel, a, c, 150)->status, sim::SolveStatus::infeasible);
}

// A second process on the same directory reads the view's simulations instead of repeating
// them; a file that does not read back is simulated again and replaced, never used.
TEST(PairSimulationCache, PersistsABucketForTheNextProcessAndReplacesABadFile) {
  const auto& towel = testing::towels()[0];
  ThreadPool pool(2);
  char pattern[] = "/tmp/unfurl-pair-cache-XXXXXX";
  const std::string dir = mkdtemp(pattern);
  const int a = nearest_vertex(*towel.model, -0.25, 0.9),
            b = nearest_vertex(*towel.model, 0.25, 0.9);
  const int c = nearest_vertex(*towel.model, 0.25, 0.0);
  const std::vector<std::pair<int, int>> pairs{{a, b}, {a, c}};
  const auto solver = sim::ipm_solver_factory();
  std::shared_ptr<const PairSimulation> first_ab;
  {
    PairSimulationCache cache(0.01, dir);
    EXPECT_EQ(cache.fill(pool, towel, pairs, 40, solver), 2u);
    first_ab = cache.find(towel, a, b, 40);
  }
  PairSimulationCache probe(0.01, dir);
  const std::string path = probe.persisted_path(towel, 40);
  EXPECT_NE(path.find("-view-400mm.pairs"), std::string::npos) << path;
  ASSERT_TRUE(std::filesystem::exists(path));
  {
    PairSimulationCache cache(0.01, dir);
    EXPECT_EQ(cache.fill(pool, towel, pairs, 40, solver), 0u);
    const auto ab = cache.find(towel, b, a, 40);
    ASSERT_TRUE(ab && first_ab);
    ASSERT_EQ(ab->status, first_ab->status);
    EXPECT_EQ(ab->positions_m, first_ab->positions_m);
    EXPECT_DOUBLE_EQ(ab->separation_m, first_ab->separation_m);
    // A pair the file lacks is simulated and the file grows to hold it.
    const std::vector<std::pair<int, int>> more{{b, c}};
    EXPECT_EQ(cache.fill(pool, towel, more, 40, solver), 1u);
  }
  {
    PairSimulationCache cache(0.01, dir);
    const std::vector<std::pair<int, int>> all{{a, b}, {a, c}, {b, c}};
    EXPECT_EQ(cache.fill(pool, towel, all, 40, solver), 0u);
  }
  // Truncated: refused, everything simulated again, and the file rewritten whole.
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  {
    PairSimulationCache cache(0.01, dir);
    EXPECT_EQ(cache.fill(pool, towel, pairs, 40, solver), 2u);
  }
  {
    PairSimulationCache cache(0.01, dir);
    EXPECT_EQ(cache.fill(pool, towel, pairs, 40, solver), 0u);
  }
  // Another bucket's file under this bucket's name: its separation does not match, refused.
  {
    PairSimulationCache cache(0.01, dir);
    EXPECT_EQ(cache.fill(pool, towel, pairs, 41, solver), 2u);
  }
  std::filesystem::copy_file(probe.persisted_path(towel, 41), path,
                             std::filesystem::copy_options::overwrite_existing);
  {
    PairSimulationCache cache(0.01, dir);
    EXPECT_EQ(cache.fill(pool, towel, pairs, 40, solver), 2u);
    EXPECT_NEAR(cache.find(towel, a, b, 40)->separation_m, 0.40, 1e-9);
  }
  // Without a directory nothing is written.
  {
    PairSimulationCache cache(0.01);
    EXPECT_EQ(cache.fill(pool, towel, pairs, 42, solver), 2u);
    EXPECT_FALSE(std::filesystem::exists(probe.persisted_path(towel, 42)));
  }
  std::filesystem::remove_all(dir);
}

// The hand towel held by one corner, then by that corner and the lowest point, spread 0.6 m in
// front of the head camera: the observation rendered from an independent, finer mesh.
struct TowelScene {
  vision::PinholeCamera camera;
  TwoGripperView view;
  Eigen::Vector2d left_rest, right_rest;  // the held points in rest coordinates
  double one_point_height_m = 0;
};

TowelScene make_towel_scene() {
  const auto spec = require(garment::load_garment(source_dir() + "/garments/test/hand_towel.yaml"));
  const auto fine_mesh = require(garment::build_garment_mesh_near(spec, 220));
  const auto fine = require(sim::ClothModel::create(fine_mesh.mesh, 1.03, "fine towel"));
  auto solver = sim::ipm_solver_factory()(fine);
  const int corner = fine_mesh.landmarks.at("top_left");
  const auto hang = solver->solve({{corner, Eigen::Vector3d::Zero()}});
  EXPECT_TRUE(hang.optimal());
  int lowest = 0;
  hang.positions_m.row(2).minCoeff(&lowest);
  TowelScene scene;
  scene.one_point_height_m = -hang.positions_m(2, lowest);
  scene.camera =
      require(vision::load_camera_calibration(source_dir() + "/firmware-config/camera.yaml"))
          .stereo.left;
  scene.view.camera = scene.camera;
  scene.view.left_gripper_m = Eigen::Vector3d(0.8, 0.3, 1.35);
  scene.view.right_gripper_m = Eigen::Vector3d(0.8, -0.3, 1.35);
  // The first corner stays in the left gripper; the right one takes the lowest point.
  PairSimulation truth;
  const auto spread =
      solver->solve({{corner, Eigen::Vector3d(0, 0.3, 0)}, {lowest, Eigen::Vector3d(0, -0.3, 0)}});
  EXPECT_TRUE(spread.optimal());
  truth.status = spread.status;
  truth.positions_m = spread.positions_m.cast<float>();
  const Eigen::Matrix3Xd placed = place_pair_configuration(
      truth, corner, lowest, scene.view.left_gripper_m, scene.view.right_gripper_m);
  for (const auto& gripper : {scene.view.left_gripper_m, scene.view.right_gripper_m}) {
    if (auto ball = vision::project_ball(scene.camera, gripper, 0.03))
      scene.view.exclude.push_back(*ball);
  }
  const auto mask =
      vision::render_silhouette(scene.camera, placed, fine.triangles(), scene.view.exclude);
  const auto options = require(contour_options_for(scene.view, EstimatorParameters{}));
  scene.view.observed_px = require(vision::extract_contour(mask, options));
  scene.left_rest = fine.rest_m().col(corner).head<2>();
  scene.right_rest = fine.rest_m().col(lowest).head<2>();
  return scene;
}

Belief belief_before_view(const std::vector<CandidateArticle>& candidates, const TowelScene& scene,
                          const EstimatorParameters& parameters) {
  std::vector<int> counts;
  for (const auto& c : candidates) counts.push_back(c.vertex_count());
  Belief one = Belief::uniform_one_gripper(counts);
  EXPECT_TRUE(apply_height_observation(one, candidates, scene.one_point_height_m, parameters));
  one.prune_by_mass();
  return second_grasp_transition(one, candidates, parameters, Gripper::left);
}

TEST(ContourObservation, FindsTheTowelAndBothHeldCornersFromAnIndependentMesh) {
  const auto& towels = testing::towels();
  const TowelScene scene = make_towel_scene();
  const EstimatorParameters parameters;
  Belief belief = belief_before_view(towels, scene, parameters);
  const double entropy_before = belief.entropy_nats();
  ThreadPool pool(2);
  PairSimulationCache cache;
  const auto stats = apply_contour_observation(belief, towels, scene.view, parameters, cache, pool);
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_GT(stats->simulated, 0u);
  EXPECT_NEAR(stats->simulated_separation_m, 0.60, 1e-12);
  EXPECT_LT(belief.entropy_nats(), entropy_before - 1.0);
  const auto best = belief.map();
  EXPECT_EQ(best.article, 0);
  EXPECT_LT(
      towel_pair_error_m(*towels[0].model, best.grasp, scene.left_rest, scene.right_rest, 0.9),
      0.05);
  EXPECT_GT(belief.article_marginal()[0], 0.99);

  // The view's picture: the MAP state's predicted contour from the cache follows the observed
  // one (an independent mesh) to a few pixels; a state that was not simulated has none.
  const auto predicted = cached_state_contour(towels[0], best.grasp, scene.view, cache, parameters);
  ASSERT_TRUE(predicted) << predicted.error().message;
  ASSERT_EQ(predicted->size(), scene.view.observed_px.size());
  double mean_px = 0;
  for (size_t k = 0; k < predicted->size(); ++k)
    mean_px += ((*predicted)[k] - scene.view.observed_px[k]).norm() / predicted->size();
  EXPECT_LT(mean_px, 10.0);
  EXPECT_FALSE(cached_state_contour(towels[1], {0, 1}, scene.view, cache, parameters));
  const cv::Mat3b frame(scene.camera.height, scene.camera.width, cv::Vec3b(0, 0, 0));
  const cv::Mat3b picture =
      draw_view_alignment(frame, scene.view.observed_px, *predicted, parameters.feature_weights);
  int green = 0, magenta = 0;
  for (const cv::Vec3b& px : picture) {
    if (px == cv::Vec3b(0, 255, 0)) ++green;
    if (px == cv::Vec3b(255, 0, 255)) ++magenta;
  }
  EXPECT_GT(green, 100);
  EXPECT_GT(magenta, 20);                            // mostly under the green one, where they agree
  EXPECT_EQ(cv::countNonZero(frame.reshape(1)), 0);  // the frame itself is not drawn on

  // The same observation again comes entirely from the cache; progress ends at its total.
  std::mutex mutex;
  std::vector<std::pair<size_t, size_t>> reports;
  const auto again =
      apply_contour_observation(belief, towels, scene.view, parameters, cache, pool,
                                sim::ipm_solver_factory(), [&](size_t done, size_t total) {
                                  std::lock_guard lock(mutex);
                                  reports.emplace_back(done, total);
                                });
  ASSERT_TRUE(again);
  EXPECT_EQ(again->simulated, 0u);
  ASSERT_FALSE(reports.empty());
  EXPECT_EQ(reports.back().first, reports.back().second);
  EXPECT_EQ(reports.back().second, again->pairs + again->states);
  for (const auto& [done, total] : reports) EXPECT_LE(done, total);
}

TEST(ContourObservation, PairsThatCannotSpanTheSeparationLoseTheirMass) {
  const auto& towels = testing::towels();
  TowelScene scene = make_towel_scene();
  const EstimatorParameters parameters;
  Belief belief = belief_before_view(towels, scene, parameters);
  ThreadPool pool(2);
  PairSimulationCache cache;
  const auto stats = apply_contour_observation(belief, towels, scene.view, parameters, cache, pool);
  ASSERT_TRUE(stats);
  EXPECT_GT(stats->infeasible, 0u);
  // The small towel (0.25 × 0.40 m, diagonal 0.47 m) has no pair that reaches 0.6 m.
  EXPECT_EQ(belief.article_marginal()[1], 0.0);
}

TEST(ContourObservation, RefusesAnUnusableViewAndLeavesTheBeliefAlone) {
  const auto& towels = testing::towels();
  const TowelScene scene = make_towel_scene();
  const EstimatorParameters parameters;
  Belief belief = belief_before_view(towels, scene, parameters);
  const auto before = belief.top_k(3);
  ThreadPool pool(2);
  PairSimulationCache cache;
  TwoGripperView short_contour = scene.view;
  short_contour.observed_px.resize(50);
  EXPECT_FALSE(apply_contour_observation(belief, towels, short_contour, parameters, cache, pool));
  TwoGripperView together = scene.view;
  together.right_gripper_m = together.left_gripper_m + Eigen::Vector3d(0, 0, -0.1);
  const auto refused = apply_contour_observation(belief, towels, together, parameters, cache, pool);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("apart"), std::string::npos);
  TwoGripperView behind = scene.view;
  behind.left_gripper_m = Eigen::Vector3d(-1.0, 0.3, 1.35);
  EXPECT_FALSE(apply_contour_observation(belief, towels, behind, parameters, cache, pool));
  EXPECT_EQ(cache.size(), 0u);
  const auto after = belief.top_k(3);
  ASSERT_EQ(after.size(), before.size());
  for (size_t k = 0; k < after.size(); ++k) EXPECT_EQ(after[k].probability, before[k].probability);
}

}  // namespace
}  // namespace unfurl::estimate
