#include "unfurl/plan/grasp_targets_picture.hpp"

#include <opencv2/imgproc.hpp>

namespace unfurl::plan {
namespace {

cv::Point pixel(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

void polyline(cv::Mat3b& image, const vision::Contour& contour, const cv::Scalar& colour) {
  for (size_t k = 0; k + 1 < contour.size(); ++k) {
    cv::line(image, pixel(contour[k]), pixel(contour[k + 1]), colour, 2, cv::LINE_AA);
  }
}

}  // namespace

cv::Mat3b draw_located_grasps(const cv::Mat3b& frame, const LocatedGrasps& located) {
  cv::Mat3b image = frame.clone();
  const cv::Scalar green(0, 200, 0), magenta(255, 0, 255), grey(160, 160, 160);
  const auto& path = located.alignment.path;
  for (size_t k = 0; k < path.size(); k += 10) {
    const auto [i, j] = path[k];
    if (i < 0 || j < 0 || size_t(i) >= located.predicted.size() ||
        size_t(j) >= located.observed.size()) {
      continue;
    }
    cv::line(image, pixel(located.predicted[size_t(i)]), pixel(located.observed[size_t(j)]), grey,
             1, cv::LINE_AA);
  }
  polyline(image, located.observed, green);
  polyline(image, located.predicted, magenta);
  const cv::Scalar yellow(0, 255, 255), cyan(255, 255, 0);
  for (const auto& [grasp, colour] : {std::pair{&located.left, yellow}, {&located.right, cyan}}) {
    cv::circle(image, pixel(grasp->vertex_px), 7, magenta, 2, cv::LINE_AA);
    if (grasp->observed_index >= 0 && size_t(grasp->observed_index) < located.observed.size()) {
      cv::circle(image, pixel(located.observed[size_t(grasp->observed_index)]), 6, colour,
                 cv::FILLED, cv::LINE_AA);
    }
  }
  return image;
}

}  // namespace unfurl::plan
