// Which state was laid down? (beyond the paper) A step lays the estimate of the held state down
// and finds the next grasps by aligning that state's predicted outline with the seen one (§VI,
// Fig. 8). When the estimate is a few vertices off (the demo's t-shirt: 13 cm at Identify, the
// grasp state's probability 0.03), the alignment follows a wrong outline to wrong points. The
// laid garment is another look at what is held: the states near the estimate (each held vertex
// with its nearest geodesic neighbours) are laid down as the robot laid the estimate — the same
// way, the grippers letting go at the same place — and scored by how well their silhouettes
// cover the seen garment (intersection over union), less a penalty per metre of geodesic offset
// from the estimate (the estimate keeps a head start: neighbouring states differ by little, and
// the world's cloth never lies exactly as simulated). The best one's laid configuration then
// stands in for the estimate's when the next grasps are located.
//
// The alternatives' hangs come from the caller (`HangOf`: in unfurld the pair simulation cache at
// the separation the grippers held, in tests the pair table), so the match costs one simulation
// per alternative at most, plus a silhouette each (~1 ms).
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/plan/lay_down.hpp"
#include "unfurl/plan/planner_config.hpp"
#include "unfurl/plan/regrasp_planner.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/mask_region.hpp"

namespace unfurl::plan {

// A state to score beside the estimate's neighbourhood (unfurld: the belief's likeliest), with
// what its overlap is charged.
struct PriorState {
  GraspState state;
  double penalty = 0;
};

struct LaidStateCandidate {
  GraspState state;
  LaidDown laid;        // where its cloth would lie, the grippers let go where the robot's did
  double overlap = 0;   // intersection over union of its silhouette with the seen garment
  double offset_m = 0;  // geodesic distance from the estimate, summed over both grippers
  double penalty = 0;   // the smaller of the offset's and its PriorState's
  double score = 0;     // overlap − penalty
};

struct LaidStateMatch {
  std::vector<LaidStateCandidate> candidates;  // best first
  double estimate_overlap = 0;                 // the estimate's own
  const LaidStateCandidate& best() const { return candidates.front(); }
};

// The ordered states near `estimate`, the estimate first; pairs of one vertex are left out.
std::vector<GraspState> nearby_states(const Eigen::MatrixXd& geodesic_m, GraspState estimate,
                                      const LaidStateMatchOptions& options);

// `laid` moved rigidly so that the midpoint of where its grippers let go is `release_mid_m`, its
// on-table flags recomputed for `table`.
LaidDown moved_to_release(LaidDown laid, const Eigen::Vector3d& release_mid_m,
                          const robot::OrientedBox& table);

// Intersection over union of the silhouette of `positions_m` seen by `camera` (with `exclude`
// cleared, as from the observed mask) and `observed_mask`; 0 when both are empty.
double silhouette_overlap(const vision::PinholeCamera& camera, const Eigen::Matrix3Xd& positions_m,
                          std::span<const std::array<int, 3>> triangles,
                          const cv::Mat1b& observed_mask,
                          std::span<const vision::MaskRegion> exclude = {});

// A state's two-point hang at the separation the grippers held (z up, grippers level), or
// nothing when it was not simulated or not optimal.
using HangOf = std::function<std::optional<Eigen::Matrix3Xd>(GraspState)>;

// `planned`: the estimate's laid configuration, as the robot laid it down (its way and where the
// grippers let go are the robot's). The candidates: nearby_states, each charged
// offset_penalty_per_m × offset_m, and `also` (out-of-range or one-vertex states ignored).
// Alternatives without a hang, or that lay_down refuses, are left out. `laid_one` (may be empty)
// is called after each state scored: a whole article's states take seconds (unfurld checks in
// with its watchdog). Errors: an empty observed mask, an estimate that is not a pair of the
// mesh's vertices.
Result<LaidStateMatch> match_laid_state(
    const vision::PinholeCamera& camera, const robot::OrientedBox& table,
    const LayDownPlacement& placement, const LaidDown& planned, GraspState estimate,
    const Eigen::MatrixXd& geodesic_m, std::span<const std::array<int, 3>> triangles,
    const cv::Mat1b& observed_mask, const HangOf& hang_of,
    const LaidStateMatchOptions& options = {}, std::span<const vision::MaskRegion> exclude = {},
    std::span<const PriorState> also = {}, const std::function<void()>& laid_one = {});

// Another article's states laid as the robot laid `planned` (its way, the grippers letting go
// where the robot's did), each scored overlap − its PriorState's penalty, best first (offset_m
// 0). unfurld's first lay-down asks this of the articles the belief holds beside the identified
// one: a garment's flat outline on the table tells a t-shirt from a skirt where its hang did not.
// States out of range, repeated, without a hang of `vertex_count` vertices or refused by
// lay_down are left out, so the list can be empty.
std::vector<LaidStateCandidate> lay_states_as_planned(
    const vision::PinholeCamera& camera, const robot::OrientedBox& table,
    const LayDownPlacement& placement, const LaidDown& planned, int vertex_count,
    std::span<const std::array<int, 3>> triangles, const cv::Mat1b& observed_mask,
    const HangOf& hang_of, std::span<const PriorState> states,
    std::span<const vision::MaskRegion> exclude = {});

}  // namespace unfurl::plan
