// §IV-C, the contour observation: held by two grippers at equal height, the garment's silhouette
// is compared with the predicted silhouette of every grasp state that still has mass. For each
// live (a, left, right) the two-point configuration is simulated at the observed separation (on
// the solver pool, through the PairSimulationCache), placed at the real grippers, rendered with
// the camera that took the frame (vision::predict_contour: the same mask-to-contour path as the
// observation), and scored by DTW; P(a, g) ∝ P(a, g) · p(c_ag) (contour_likelihood.hpp).
//
// A pair that cannot be held at the observed separation (the simulation is infeasible: the
// cloth between the points is shorter than the grippers are apart) is impossible and loses its
// mass. A pair whose simulation fails numerically, or whose predicted contour cannot be
// extracted (e.g. it leaves the image), is not evidence either way: it gets the lowest
// likelihood any scored state got, and is counted in the statistics.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <span>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/belief.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/estimate/estimator_parameters.hpp"
#include "unfurl/estimate/pair_simulation_cache.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/contour.hpp"
#include "unfurl/vision/mask_region.hpp"

namespace unfurl::estimate {

struct TwoGripperView {
  vision::PinholeCamera camera;                              // the camera that took the frame
  Eigen::Vector3d left_gripper_m = Eigen::Vector3d::Zero();  // grasp points, camera's world frame
  Eigen::Vector3d right_gripper_m = Eigen::Vector3d::Zero();
  // The observed contour: EstimatorParameters::contour_points points from the left gripper to the
  // right one (vision::extract_contour with start_px and end_px at the grippers' pixels).
  vision::Contour observed_px;
  // The regions masked out of the observed frame (grippers, arms): predicted masks lose the same.
  std::vector<vision::MaskRegion> exclude;

  double separation_m() const;  // horizontal distance between the grippers
};

struct ContourUpdateStats {
  size_t states = 0;                  // live states scored
  size_t pairs = 0;                   // distinct (article, unordered pair) among them
  size_t simulated = 0;               // simulations run now (the rest came from the cache)
  size_t infeasible = 0;              // states that lost their mass as impossible
  size_t solver_failures = 0;         // states without a usable simulation (numerical failure)
  size_t contour_failures = 0;        // states whose predicted contour could not be made
  double separation_m = 0;            // observed
  double simulated_separation_m = 0;  // the cache bucket's
  double best_cost = 0;               // lowest DTW cost of any state
  double wall_ms = 0;
};

// The options predict_contour gets for a view: M points, opened and closed at the grippers'
// pixels. Fails when a gripper does not project into the image.
Result<vision::ContourOptions> contour_options_for(const TwoGripperView& view,
                                                   const EstimatorParameters& parameters);

// The predicted contour of one state in the view's camera (or the reason there is none).
Result<vision::Contour> predict_state_contour(const CandidateArticle& article,
                                              const GraspState& state,
                                              const PairSimulation& simulation,
                                              const TwoGripperView& view,
                                              const vision::ContourOptions& options);

// Progress of a contour update: `done` of `total` work items (simulations, then scored states).
// Called from the pool's workers, about twice a second: it must be thread-safe and quick (the
// daemon checks its run thread in with the watchdog from here).
using ContourProgress = std::function<void(size_t done, size_t total)>;

enum class ContourOutcome : uint8_t { scored, infeasible, solver_failure, contour_failure };

struct ScoredState {
  int article = 0, state = 0;  // the belief's indices
  double cost = 0;             // DTW cost; +inf unless scored
  ContourOutcome outcome = ContourOutcome::scored;
};

struct ScoredStates {
  std::vector<ScoredState> states;  // every live state
  double worst_cost = 0;            // the highest cost scored: what an unscored state gets
  ContourUpdateStats stats;
};

// The work of the update without applying it: every live state simulated, predicted and scored
// (unfurl-fit's contour fit weighs the costs under other densities). Same requirements and
// errors as apply_contour_observation.
Result<ScoredStates> score_contour_states(
    const Belief& belief, std::span<const CandidateArticle> candidates, const TwoGripperView& view,
    const EstimatorParameters& parameters, PairSimulationCache& cache, ThreadPool& pool,
    const sim::SolverFactory& make_solver = sim::ipm_solver_factory(),
    const ContourProgress& progress = {});

// Applies the observation. The belief must be in the two-gripper phase with one article per
// candidate, in order (std::invalid_argument otherwise), and every candidate must have a model.
// Fails, leaving the belief unchanged, when the view is unusable (grippers not apart, a gripper
// off the image, an observed contour of another length than contour_points) or when no state
// keeps any mass.
Result<ContourUpdateStats> apply_contour_observation(
    Belief& belief, std::span<const CandidateArticle> candidates, const TwoGripperView& view,
    const EstimatorParameters& parameters, PairSimulationCache& cache, ThreadPool& pool,
    const sim::SolverFactory& make_solver = sim::ipm_solver_factory(),
    const ContourProgress& progress = {});

}  // namespace unfurl::estimate
