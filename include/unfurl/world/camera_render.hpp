// The world's camera: what the head's stereo pair would see — the cloth shaded against the green
// backdrop and green table cover (the paper's set-up, §VII), the grippers, and sensor noise, blur
// and a lighting change per frame. It is deliberately not the estimator's silhouette code: this
// renders a shaded colour image of the world's own mesh, which the daemon must segment.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "unfurl/vision/camera_model.hpp"
#include "unfurl/world/cloth_world.hpp"

namespace unfurl::world {

struct CameraNoise {
  double pixel_noise_sd = 3.0;       // Gaussian, in 8-bit grey levels
  double blur_sigma_px = 0.7;        // optics
  double lighting_variation = 0.15;  // a frame's brightness gain is uniform in 1 ± this
};

struct RenderScene {
  const Eigen::Matrix3Xd* positions_m = nullptr;
  const std::vector<std::array<int, 3>>* triangles = nullptr;
  std::array<Eigen::Isometry3d, 2> grippers{Eigen::Isometry3d::Identity(),
                                            Eigen::Isometry3d::Identity()};
  TableBox table;
  cv::Scalar cloth_bgr{40, 60, 170};  // a red-brown garment
};

// What `world` shows now: its cloth at `positions_m` (which must outlive the scene, e.g.
// world.positions_m() kept in a variable), its grippers and its table.
RenderScene scene_of(const ClothWorld& world, const Eigen::Matrix3Xd& positions_m);

// Renders one camera's frame (BGR8). `seed` drives the noise and lighting of this frame.
cv::Mat3b render_camera_frame(const vision::PinholeCamera& camera, const RenderScene& scene,
                              const CameraNoise& noise, std::uint64_t seed);

}  // namespace unfurl::world
