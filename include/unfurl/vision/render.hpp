// Pictures of simulated cloth for reports and the demo: a flat-shaded orthographic view of a
// triangle mesh in a given configuration against the green background of the paper's setup,
// with markers for the grippers. (The head camera's view and the §IV-C silhouettes are in
// camera_model.hpp and silhouette.hpp.)
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"

namespace unfurl::vision {

struct Marker {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  cv::Scalar colour_bgr{0, 0, 255};
  std::string label;
};

struct ViewOptions {
  // The camera looks along `view_direction` (world frame, z up); the image's up is world +z.
  Eigen::Vector3d view_direction = -Eigen::Vector3d::UnitX();
  int width_px = 640;
  int height_px = 480;
  double margin = 0.08;  // fraction of the image left around the cloth
  std::string caption;
};

// Renders positions (one column per vertex) and triangles; far triangles are painted first.
cv::Mat render_view(const Eigen::Matrix3Xd& positions_m,
                    const std::vector<std::array<int, 3>>& triangles,
                    const std::vector<Marker>& markers, const ViewOptions& options);

// The flat rest shape (x, y of `rest_m`) coloured by a per-vertex value (e.g. the depth of each
// point when hanging from one grasp, §IV-A), with a colour bar labelled in `unit`. For the
// one-grasp optimum, which is a vertical line (§V) and has nothing to show front-on.
cv::Mat render_value_map(const Eigen::Matrix3Xd& rest_m,
                         const std::vector<std::array<int, 3>>& triangles,
                         const Eigen::VectorXd& value, const std::vector<Marker>& markers,
                         const std::string& caption, const std::string& unit, int width_px = 640,
                         int height_px = 480);

// Encodes as PNG and writes it atomically.
Status write_png(const std::string& path, const cv::Mat& image);

}  // namespace unfurl::vision
