#include "unfurl/plan/laid_state_match.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <set>

#include "unfurl/core/strings.hpp"
#include "unfurl/vision/silhouette.hpp"

namespace unfurl::plan {

namespace {

// The vertex itself, then up to max_neighbours of the nearest within the neighbourhood.
std::vector<int> near_vertices(const Eigen::MatrixXd& geodesic_m, int vertex,
                               const LaidStateMatchOptions& options) {
  std::vector<int> near;
  for (int v = 0; v < int(geodesic_m.rows()); ++v) {
    if (v != vertex && geodesic_m(vertex, v) <= options.neighbourhood_m) near.push_back(v);
  }
  std::sort(near.begin(), near.end(), [&](int a, int b) {
    return std::pair(geodesic_m(vertex, a), a) < std::pair(geodesic_m(vertex, b), b);
  });
  if (int(near.size()) > options.max_neighbours) near.resize(size_t(options.max_neighbours));
  near.insert(near.begin(), vertex);
  return near;
}

LaidStateCandidate scored_candidate(PriorState prior, LaidDown laid,
                                    const vision::PinholeCamera& camera,
                                    std::span<const std::array<int, 3>> triangles,
                                    const cv::Mat1b& observed_mask,
                                    std::span<const vision::MaskRegion> exclude) {
  LaidStateCandidate candidate;
  candidate.state = prior.state;
  candidate.penalty = prior.penalty;
  candidate.laid = std::move(laid);
  candidate.overlap =
      silhouette_overlap(camera, candidate.laid.positions_m, triangles, observed_mask, exclude);
  candidate.score = candidate.overlap - candidate.penalty;
  return candidate;
}

// `prior`'s hang laid down the way `planned` was, its grippers letting go where the robot's did;
// nothing when it has no hang of `vertex_count` vertices or lay_down refuses it.
std::optional<LaidStateCandidate> laid_as_planned(
    PriorState prior, int vertex_count, const vision::PinholeCamera& camera,
    const robot::OrientedBox& table, const LayDownPlacement& placement, const LaidDown& planned,
    std::span<const std::array<int, 3>> triangles, const cv::Mat1b& observed_mask,
    const HangOf& hang_of, std::span<const vision::MaskRegion> exclude) {
  const GraspState state = prior.state;
  const std::optional<Eigen::Matrix3Xd> hang = hang_of(state);
  if (!hang || hang->cols() != vertex_count) return std::nullopt;
  auto laid = lay_down(*hang, state.left, state.right, table, placement, planned.way);
  if (!laid) return std::nullopt;
  const Eigen::Vector3d release_mid_m = (planned.left_gripper_m + planned.right_gripper_m) / 2;
  return scored_candidate(prior, moved_to_release(std::move(*laid), release_mid_m, table), camera,
                          triangles, observed_mask, exclude);
}

}  // namespace

std::vector<GraspState> nearby_states(const Eigen::MatrixXd& geodesic_m, GraspState estimate,
                                      const LaidStateMatchOptions& options) {
  std::vector<GraspState> states;
  const std::vector<int> lefts = near_vertices(geodesic_m, estimate.left, options);
  const std::vector<int> rights = near_vertices(geodesic_m, estimate.right, options);
  for (int l : lefts) {
    for (int r : rights) {
      if (l != r) states.push_back({l, r});
    }
  }
  return states;
}

LaidDown moved_to_release(LaidDown laid, const Eigen::Vector3d& release_mid_m,
                          const robot::OrientedBox& table) {
  const Eigen::Vector3d shift = release_mid_m - (laid.left_gripper_m + laid.right_gripper_m) / 2;
  laid.positions_m.colwise() += shift;
  laid.left_gripper_m += shift;
  laid.right_gripper_m += shift;
  laid.off_table_count = 0;
  laid.on_table.assign(size_t(laid.positions_m.cols()), 1);
  for (Eigen::Index v = 0; v < laid.positions_m.cols(); ++v) {
    if (!over_table_top(table, laid.positions_m.col(v))) {
      laid.on_table[size_t(v)] = 0;
      ++laid.off_table_count;
    }
  }
  return laid;
}

double silhouette_overlap(const vision::PinholeCamera& camera, const Eigen::Matrix3Xd& positions_m,
                          std::span<const std::array<int, 3>> triangles,
                          const cv::Mat1b& observed_mask,
                          std::span<const vision::MaskRegion> exclude) {
  const cv::Mat1b predicted = vision::render_silhouette(camera, positions_m, triangles, exclude);
  CV_Assert(predicted.size() == observed_mask.size());
  cv::Mat1b both, either;
  cv::bitwise_and(predicted, observed_mask, both);
  cv::bitwise_or(predicted, observed_mask, either);
  const int union_px = cv::countNonZero(either);
  return union_px == 0 ? 0.0 : double(cv::countNonZero(both)) / union_px;
}

Result<LaidStateMatch> match_laid_state(
    const vision::PinholeCamera& camera, const robot::OrientedBox& table,
    const LayDownPlacement& placement, const LaidDown& planned, GraspState estimate,
    const Eigen::MatrixXd& geodesic_m, std::span<const std::array<int, 3>> triangles,
    const cv::Mat1b& observed_mask, const HangOf& hang_of, const LaidStateMatchOptions& options,
    std::span<const vision::MaskRegion> exclude, std::span<const PriorState> also,
    const std::function<void()>& laid_one) {
  const int n = int(geodesic_m.rows());
  if (!estimate.is_pair_of(n)) {
    return Error{cat("laid state: the estimate (", estimate.left, ", ", estimate.right,
                     ") is not a pair of distinct vertices of ", n)};
  }
  if (planned.positions_m.cols() != n) {
    return Error{cat("laid state: the planned lay-down has ", planned.positions_m.cols(),
                     " vertices, the geodesics ", n)};
  }
  if (cv::countNonZero(observed_mask) == 0) return Error{"laid state: no garment seen"};
  // Each state once, at the smaller of its penalties; the estimate first.
  std::vector<PriorState> scored;
  std::map<std::pair<int, int>, size_t> index_of;
  const auto consider = [&](GraspState state, double penalty) {
    const auto [at, added] = index_of.try_emplace({state.left, state.right}, scored.size());
    if (added) {
      scored.push_back({state, penalty});
    } else {
      scored[at->second].penalty = std::min(scored[at->second].penalty, penalty);
    }
  };
  for (const GraspState& state : nearby_states(geodesic_m, estimate, options)) {
    consider(state, options.offset_penalty_per_m * (geodesic_m(estimate.left, state.left) +
                                                    geodesic_m(estimate.right, state.right)));
  }
  for (const PriorState& prior : also) {
    const GraspState s = prior.state;
    if (!s.is_pair_of(n)) continue;
    consider(s, prior.penalty);
  }
  LaidStateMatch out;
  for (const auto& [state, penalty] : scored) {
    std::optional<LaidStateCandidate> candidate;
    if (state == estimate) {
      candidate =
          scored_candidate({state, penalty}, planned, camera, triangles, observed_mask, exclude);
    } else {
      candidate = laid_as_planned({state, penalty}, n, camera, table, placement, planned, triangles,
                                  observed_mask, hang_of, exclude);
    }
    if (laid_one) laid_one();
    if (!candidate) continue;
    candidate->offset_m =
        geodesic_m(estimate.left, state.left) + geodesic_m(estimate.right, state.right);
    if (state == estimate) out.estimate_overlap = candidate->overlap;
    out.candidates.push_back(std::move(*candidate));
  }
  // The estimate is always a candidate, so the list is never empty; ties keep the estimate.
  std::stable_sort(out.candidates.begin(), out.candidates.end(),
                   [](const auto& a, const auto& b) { return a.score > b.score; });
  return out;
}

std::vector<LaidStateCandidate> lay_states_as_planned(
    const vision::PinholeCamera& camera, const robot::OrientedBox& table,
    const LayDownPlacement& placement, const LaidDown& planned, int vertex_count,
    std::span<const std::array<int, 3>> triangles, const cv::Mat1b& observed_mask,
    const HangOf& hang_of, std::span<const PriorState> states,
    std::span<const vision::MaskRegion> exclude) {
  std::vector<LaidStateCandidate> out;
  std::set<std::pair<int, int>> seen;
  for (const PriorState& prior : states) {
    if (!prior.state.is_pair_of(vertex_count)) continue;
    if (!seen.insert({prior.state.left, prior.state.right}).second) continue;
    auto candidate = laid_as_planned(prior, vertex_count, camera, table, placement, planned,
                                     triangles, observed_mask, hang_of, exclude);
    if (candidate) out.push_back(std::move(*candidate));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a.score > b.score; });
  return out;
}

}  // namespace unfurl::plan
