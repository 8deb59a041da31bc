#include "unfurl/plan/held_state_match.hpp"

#include <algorithm>

#include "unfurl/core/strings.hpp"
#include "unfurl/plan/laid_state_match.hpp"

namespace unfurl::plan {

Result<HeldStateMatch> match_held_state(const vision::PinholeCamera& camera, GraspState intended,
                                        const Eigen::MatrixXd& geodesic_m,
                                        std::span<const std::array<int, 3>> triangles,
                                        const cv::Mat1b& observed_mask,
                                        const PlacedHangOf& placed_hang_of,
                                        const LaidStateMatchOptions& options,
                                        std::span<const vision::MaskRegion> exclude) {
  const int n = int(geodesic_m.rows());
  if (!intended.is_pair_of(n)) {
    return Error{cat("held state: the intended pair (", intended.left, ", ", intended.right,
                     ") is not a pair of distinct vertices of ", n)};
  }
  if (cv::countNonZero(observed_mask) == 0) return Error{"held state: no garment seen"};
  HeldStateMatch out;
  for (const GraspState& state : nearby_states(geodesic_m, intended, options)) {
    const std::optional<Eigen::Matrix3Xd> hang = placed_hang_of(state);
    if (!hang || hang->cols() != n) continue;
    HeldStateCandidate candidate;
    candidate.state = state;
    candidate.overlap = silhouette_overlap(camera, *hang, triangles, observed_mask, exclude);
    candidate.offset_m =
        geodesic_m(intended.left, state.left) + geodesic_m(intended.right, state.right);
    candidate.score = candidate.overlap - options.offset_penalty_per_m * candidate.offset_m;
    if (state == intended) out.intended_overlap = candidate.overlap;
    out.candidates.push_back(candidate);
  }
  if (out.candidates.empty()) {
    return Error{cat("held state: no state near (", intended.left, ", ", intended.right,
                     ") has a simulated hang")};
  }
  // nearby_states lists the intended pair first, so ties keep it.
  std::stable_sort(out.candidates.begin(), out.candidates.end(),
                   [](const auto& a, const auto& b) { return a.score > b.score; });
  return out;
}

}  // namespace unfurl::plan
