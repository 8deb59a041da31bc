// The §IV estimator as a sequence of observations and actions, in the order the robot makes them:
//   pick up → observe_height → (lowest_point_regrasp → observe_height)×k → second_grasp (or
//   second_grasp_below) → observe_two_gripper_view, and unfurld's hang.lowest_pair_view goes on
//   with release → observe_height → second_grasp_below → observe_two_gripper_view.
// Each call checks that it comes in an order that makes sense (a height while two grippers hold,
// a view before the second grasp are refused as errors, the belief untouched). The daemon's
// state machine drives one of these; unfurl-identify and unfurl-eval replay recorded sequences
// through the same calls.
#pragma once

#include <Eigen/Geometry>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/belief.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/estimate/contour_update.hpp"
#include "unfurl/estimate/estimator_parameters.hpp"
#include "unfurl/estimate/observation.hpp"
#include "unfurl/estimate/pair_simulation_cache.hpp"
#include "unfurl/estimate/transition.hpp"

namespace unfurl::estimate {

class Estimator {
 public:
  // `candidates`, `cache` and `pool` must outlive the estimator; the cache may be shared by
  // estimators run one after another (simulations carry over).
  Estimator(std::span<const CandidateArticle> candidates, const EstimatorParameters& parameters,
            PairSimulationCache& cache, ThreadPool& pool, const FrameOptions& frame_options = {});

  // §IV-B: one gripper holds; `holding` is its tool pose, `others` any other gripper in view.
  // Applies the reading's height_m() where height_reading_applies (else the belief is unchanged
  // and the reading returned all the same).
  Result<HeightReading> observe_height(const HeadFrames& frames, const Eigen::Isometry3d& holding,
                                       std::span<const Eigen::Isometry3d> others = {});
  // §IV-B with a height measured by the caller.
  Status observe_height_m(double height_m);
  // The holding gripper is `height_m` above the floor (z = 0 of the robot's frame, pr2.yaml's base
  // footprint): the present hold's heights and its lowest-point transition count every simulated
  // depth as at most that (HangingHold). observe_height sets it from `holding`; every grasp or
  // release forgets it. Fails for a height that is not positive and finite.
  Status set_holder_above_floor_m(double height_m);
  // The frames' reading (estimate::observe_height_reading) without applying it.
  Result<HeightReading> measure_height(const HeadFrames& frames, const Eigen::Isometry3d& holding,
                                       std::span<const Eigen::Isometry3d> others = {}) const;
  // §IV-A: the free gripper took the lowest point, the other let go.
  Status lowest_point_regrasp();
  // §IV-C: the free gripper took the lowest point, `holding` kept its grasp.
  Status second_grasp(Gripper holding);
  // The free gripper took the hang grasp.depth_m below `holding`, which kept its grasp
  // (below_holder_transition).
  Status second_grasp_below(Gripper holding, const BelowHolderGrasp& grasp);
  // Both held; `released` let go, the other kept its grasp (release_transition).
  Status release(Gripper released);
  Result<ContourUpdateStats> observe_two_gripper_view(const vision::PinholeCamera& camera,
                                                      const cv::Mat3b& frame,
                                                      const Eigen::Isometry3d& left_tool,
                                                      const Eigen::Isometry3d& right_tool);

  // Progress of the contour update, which can take minutes with a cold cache (contour_update.hpp:
  // called from the pool's workers).
  void set_progress(ContourProgress progress) { progress_ = std::move(progress); }

  const Belief& belief() const { return belief_; }
  std::span<const CandidateArticle> candidates() const { return candidates_; }
  const EstimatorParameters& parameters() const { return parameters_; }
  const std::vector<double>& heights_m() const { return heights_m_; }
  // The last two-gripper view (for pictures: observed contour, gripper points).
  const std::optional<TwoGripperView>& last_view() const { return last_view_; }
  PairSimulationCache& cache() { return cache_; }

 private:
  std::span<const CandidateArticle> candidates_;
  EstimatorParameters parameters_;
  PairSimulationCache& cache_;
  ThreadPool& pool_;
  FrameOptions frame_options_;
  Belief belief_;
  std::vector<double> heights_m_;
  // The height applied for the present hold (the fold part of the next transition); reset by every
  // grasp or release.
  std::optional<double> hold_height_m_;
  double holder_above_floor_m_ = std::numeric_limits<double>::infinity();
  std::optional<TwoGripperView> last_view_;
  void forget_hold();
  ContourProgress progress_;
};

}  // namespace unfurl::estimate
