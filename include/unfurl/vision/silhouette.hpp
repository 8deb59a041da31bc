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
#include "unfurl/vision/mask_region.hpp"

namespace unfurl::vision {

// Nearest depth rasterised (camera z): nearer parts of triangles are cut off.
inline constexpr double kSilhouetteNearM = 0.01;

// A camera.width × camera.height mask, 255 where any triangle covers the pixel centre. The
// parts of triangles closer than `near_m` to the camera (or behind it) are clipped away, so a
// mesh that reaches behind the camera still rasterises correctly. Triangles with an index out
// of range are a programmer error (asserted). Pixels in `exclude` are cleared afterwards: pass
// the same gripper and arm regions as to segment_garment, so that a predicted contour has the
// same notches where the grippers hide the cloth as the observed one.
cv::Mat1b render_silhouette(const PinholeCamera& camera, const Eigen::Matrix3Xd& positions_m,
                            std::span<const std::array<int, 3>> triangles,
                            std::span<const MaskRegion> exclude = {},
                            double near_m = kSilhouetteNearM);

// extract_contour(render_silhouette(camera, positions_m, triangles, exclude), options), computed
// on the mesh's bounding box only (the same contour, about twice as fast; the §IV-C update calls
// this for every live grasp state).
Result<Contour> predict_contour(const PinholeCamera& camera, const Eigen::Matrix3Xd& positions_m,
                                std::span<const std::array<int, 3>> triangles,
                                const ContourOptions& options,
                                std::span<const MaskRegion> exclude = {});

}  // namespace unfurl::vision
