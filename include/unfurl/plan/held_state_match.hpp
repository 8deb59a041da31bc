// Which state is held? (beyond the paper) After a table regrasp the grippers hang the garment by
// the pair they meant to take — or by what the jaws really closed on, a few centimetres or a
// fold away (the towel at e2e seed 71 ended a plan held by a corner and a point 17 cm down the
// other side, where its top corners were meant). The hang is a look at it, as the laid garment
// is (laid_state_match.hpp): the states near the intended pair, each hung at the real grippers,
// are scored by how well their silhouettes cover the seen one (intersection over union), less the
// same penalty per metre of geodesic offset from the intended pair.
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/plan/planner_config.hpp"
#include "unfurl/plan/regrasp_planner.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/mask_region.hpp"

namespace unfurl::plan {

// A state's two-point hang placed at the real grippers (the camera's world frame), or nothing
// when it was not simulated or not optimal.
using PlacedHangOf = std::function<std::optional<Eigen::Matrix3Xd>(GraspState)>;

struct HeldStateCandidate {
  GraspState state;
  double overlap = 0;   // intersection over union of its silhouette with the seen garment
  double offset_m = 0;  // geodesic distance from the intended pair, summed over both grippers
  double score = 0;     // overlap − offset_penalty_per_m × offset_m
};

struct HeldStateMatch {
  std::vector<HeldStateCandidate> candidates;  // best first
  double intended_overlap = 0;                 // the intended pair's own (0 without a hang)
  const HeldStateCandidate& best() const { return candidates.front(); }
};

// The candidates: nearby_states(geodesic_m, intended, options) (laid_state_match.hpp), those
// without a hang left out. Errors: an empty observed mask, an intended pair that is not two
// distinct vertices of the mesh, no candidate with a hang.
Result<HeldStateMatch> match_held_state(const vision::PinholeCamera& camera, GraspState intended,
                                        const Eigen::MatrixXd& geodesic_m,
                                        std::span<const std::array<int, 3>> triangles,
                                        const cv::Mat1b& observed_mask,
                                        const PlacedHangOf& placed_hang_of,
                                        const LaidStateMatchOptions& options = {},
                                        std::span<const vision::MaskRegion> exclude = {});

}  // namespace unfurl::plan
