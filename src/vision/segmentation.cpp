#include "unfurl/vision/segmentation.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace unfurl::vision {

namespace {

cv::Mat ellipse_kernel(int size_px) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(size_px, size_px));
}

int odd(int size_px) {
  return size_px % 2 == 1 ? size_px : size_px + 1;
}

}  // namespace

cv::Mat1b largest_component(const cv::Mat1b& mask) {
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = 0, best_area = 0;
  for (int label = 1; label < count; ++label) {  // 0 is the background
    const int area = stats.at<int>(label, cv::CC_STAT_AREA);
    if (area > best_area) best = label, best_area = area;
  }
  cv::Mat1b out = cv::Mat1b::zeros(mask.size());
  if (best > 0) out.setTo(255, labels == best);
  return out;
}

cv::Mat1b segment_garment(const cv::Mat3b& bgr, const SegmentationOptions& options,
                          std::span<const MaskRegion> exclude) {
  if (bgr.empty()) return {};
  // Blurred into a buffer of its own: a header sharing `bgr`'s pixels would be blurred in place,
  // the caller's frame with it (each segmentation of a kept frame then blurred it once more).
  cv::Mat3b smooth;
  if (options.blur_px > 1) {
    const int size = odd(options.blur_px);
    cv::GaussianBlur(bgr, smooth, cv::Size(size, size), 0);
  } else {
    smooth = bgr;
  }
  cv::Mat3b hsv;
  cv::cvtColor(smooth, hsv, cv::COLOR_BGR2HSV);
  cv::Mat1b background;
  cv::inRange(hsv, cv::Scalar(options.hue_min, options.saturation_min, options.value_min),
              cv::Scalar(options.hue_max, 255, 255), background);
  cv::Mat1b garment = 255 - background;
  // Grippers and arms are not green either: drop them before the morphology so that what is
  // left of an arm outside its region is thin enough for the opening to remove.
  paint_regions(garment, exclude, 0);
  if (options.open_px > 1) {
    cv::morphologyEx(garment, garment, cv::MORPH_OPEN, ellipse_kernel(options.open_px));
  }
  if (options.close_px > 1) {
    cv::morphologyEx(garment, garment, cv::MORPH_CLOSE, ellipse_kernel(options.close_px));
    // Closing can grow the garment back into an excluded region along its border.
    paint_regions(garment, exclude, 0);
  }
  return largest_component(garment);
}

}  // namespace unfurl::vision
