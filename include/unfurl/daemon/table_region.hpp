// Where the table top lies in a camera image: the pick-up looks for the heap there only, so that
// cloth seen elsewhere (fallen off, or hanging over an edge) is not grasped for.
#pragma once

#include <opencv2/core.hpp>

#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"

namespace unfurl::daemon {

// The pixels whose ray meets the top face (+z) of `table` (robot::RobotModel::table), grown by
// `margin_px` so that a heap's rim over the border still counts. Empty (all zero) where the top
// is out of view.
cv::Mat1b table_top_mask(const vision::PinholeCamera& camera, const robot::OrientedBox& table,
                         int margin_px = 4);

}  // namespace unfurl::daemon
