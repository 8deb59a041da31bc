// The picture of a two-gripper view, like the paper's Figs. 5–6: the camera's frame with the
// observed contour (green), a state's predicted contour (magenta) and every 4th DTW
// correspondence between them (yellow). unfurld saves it for the view's MAP state; the
// evaluation reports and unfurl-identify draw the same.
#pragma once

#include <opencv2/core.hpp>

#include "unfurl/align/contour_features.hpp"
#include "unfurl/core/result.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/estimate/contour_update.hpp"
#include "unfurl/estimate/estimator_parameters.hpp"
#include "unfurl/estimate/pair_simulation_cache.hpp"
#include "unfurl/vision/contour.hpp"

namespace unfurl::estimate {

// `frame` (not changed) with the contours and the alignment drawn; only the observed contour when
// `predicted` is empty.
cv::Mat3b draw_view_alignment(const cv::Mat3b& frame, const vision::Contour& observed,
                              const vision::Contour& predicted,
                              const align::FeatureWeights& weights);

// The predicted contour of `state` in `view` from the simulation the contour update cached for
// it (at the view's separation bucket); an Error when there is none or it did not solve.
Result<vision::Contour> cached_state_contour(const CandidateArticle& article,
                                             const GraspState& state, const TwoGripperView& view,
                                             PairSimulationCache& cache,
                                             const EstimatorParameters& parameters);

}  // namespace unfurl::estimate
