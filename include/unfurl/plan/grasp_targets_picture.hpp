// The picture of Fig. 8 for a run's report: the table frame the grasp points were found in, the
// observed contour (green), the predicted one (magenta), every tenth correspondence of the DTW
// alignment (grey lines), and the next grasp points where predicted (magenta rings) and found
// (filled: yellow left, cyan right).
#pragma once

#include <opencv2/core.hpp>

#include "unfurl/plan/grasp_targets.hpp"

namespace unfurl::plan {

cv::Mat3b draw_located_grasps(const cv::Mat3b& frame, const LocatedGrasps& located);

}  // namespace unfurl::plan
