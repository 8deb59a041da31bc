// The garment against the green background of the paper's setup (§VII-A): a colour threshold,
// the grippers and arms masked out, morphology, and the largest connected component.
//
// Why HSV: a pixel is background when its hue is green, it is saturated enough to have a
// reliable hue, and bright enough not to be sensor noise. Brightness changes (the head's auto
// exposure, shadows of the arms) move only V, which the test ignores above a floor, so one
// threshold holds from dim to bright frames. A chroma key on G − max(R, B) scales with the
// brightness and needs re-tuning per exposure; that is why it was not chosen. Garments of any
// colour but green (white and grey included: no saturation) come out as foreground.
#pragma once

#include <opencv2/core.hpp>
#include <span>

#include "unfurl/vision/mask_region.hpp"

namespace unfurl::vision {

struct SegmentationOptions {
  // Background hue window, OpenCV's 8-bit hue scale (0–180, green = 60).
  int hue_min = 35, hue_max = 90;
  int saturation_min = 50;  // 0–255: below this the hue is unreliable (white, grey, black)
  int value_min = 25;       // 0–255: darker pixels are not called background
  // Gaussian pre-blur against sensor noise (odd kernel width in pixels, 1 = none).
  int blur_px = 5;
  // Morphology: opening removes specks, closing fills pinholes (elliptic kernels, pixels).
  int open_px = 5;
  int close_px = 7;
};

// 255 on the garment, 0 elsewhere; only the largest connected component of foreground is kept
// (all 0 when there is none). Pixels inside `exclude` never count as garment. An empty frame
// gives an empty mask.
cv::Mat1b segment_garment(const cv::Mat3b& bgr, const SegmentationOptions& options,
                          std::span<const MaskRegion> exclude);

// Keeps only the largest 8-connected component of a 0/255 mask.
cv::Mat1b largest_component(const cv::Mat1b& mask);

}  // namespace unfurl::vision
