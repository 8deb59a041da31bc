// The predicted silhouette of a simulated configuration (§IV-C): the mesh projected with the
// same camera as the real frames, its triangles rasterised into a mask, and the contour taken
// by the same extract_contour as for an observed frame.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <span>

#include "unfurl/core/result.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/contour.hpp"

namespace unfurl::vision {

// A camera.width × camera.height mask, 255 where any triangle covers the pixel centre. The
// parts of triangles closer than `near_m` to the camera (or behind it) are clipped away, so a
// mesh that reaches behind the camera still rasterises correctly. Triangles with an index out
// of range are a programmer error (asserted).
cv::Mat1b render_silhouette(const PinholeCamera& camera, const Eigen::Matrix3Xd& positions_m,
                            std::span<const std::array<int, 3>> triangles, double near_m = 0.01);

// render_silhouette, then extract_contour.
Result<Contour> predict_contour(const PinholeCamera& camera, const Eigen::Matrix3Xd& positions_m,
                                std::span<const std::array<int, 3>> triangles,
                                const ContourOptions& options);

}  // namespace unfurl::vision
