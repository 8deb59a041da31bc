// Recorded observation sequences: what the estimator saw in a run (camera, and per step the kind,
// the holding gripper, the left head camera's frame and both tool poses), so a run can be
// replayed through the estimator later (`unfurl-identify`) with other candidates or parameters.
// Ground truth is never in this file.
//
// DIR/observations.json, frames beside it as PNG:
//   {"format": "unfurl-observations-1", "garment": "tshirt_m", "seed": 7,
//    "camera": {"width_px": 640, "height_px": 480, "fx_px": 340, "fy_px": 340, "cx_px": 319.5,
//               "cy_px": 239.5, "world_from_camera": [16 numbers, row-major 4×4]},
//    "view_camera": {the same fields}, "right_camera": {the same fields},
//    "steps": [{"kind": "pick_up" | "lowest_point_regrasp" | "second_grasp_and_spread" |
//                       "release_and_hang" | "below_holder_grasp_and_spread",
//               "holding": "left" | "right", "frame": "step-0.png",
//               "depth_m": 0.3 (below_holder_grasp_and_spread only: how far below the holder),
//               "right_frame": "step-0-right.png",
//               "left_tool": [16 numbers], "right_tool": [16 numbers]}, …]}
// ("garment" and "seed" say where it came from; the estimator does not read them. "camera" saw
// the heights, "view_camera" the two-gripper view; a file without "view_camera" saw both with
// "camera". "right_camera" is the heights' right eye, and a height step's "right_frame" its
// image, for the stereo reading; files written before 2026-12-22 have neither and replay with
// the single-camera heights.)
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/estimate/estimator.hpp"
#include "unfurl/eval/world_sequence.hpp"

namespace unfurl::eval {

struct ObservationSequence {
  std::string garment_id;                             // informational
  std::uint64_t seed = 0;                             // informational
  vision::PinholeCamera camera;                       // the heights'
  std::optional<vision::PinholeCamera> view_camera;   // the two-gripper view's, when another
  std::optional<vision::PinholeCamera> right_camera;  // the heights' right eye, when recorded
  std::vector<ObservedStep> steps;

  const vision::PinholeCamera& two_gripper_camera() const {
    return view_camera ? *view_camera : camera;
  }
  // A height step's frames (the right eye's where recorded).
  estimate::HeadFrames height_frames(const ObservedStep& step) const {
    return {camera, step.frame, right_camera, right_camera ? step.right_frame : cv::Mat3b()};
  }
};

ObservationSequence observable_part(const WorldSequence& sequence);

// Writes DIR/observations.json and the frames (atomically each). Creates DIR.
Status write_observations(const std::string& dir, const ObservationSequence& sequence);
// Reads `path` (…/observations.json) and the frames it names, relative to its directory. Errors
// name the file, the field and the value.
Result<ObservationSequence> read_observations(const std::string& path);

// Feeds the steps to `estimator` in order (height after the pick-up, each regrasp and a release,
// the second grasp and the contour before each view); with `stop_before_view`, all but the last
// view's contour (the belief that view would update). Errors name the step. `after_update`, where
// given, is called after every update of the belief with the step's index and which update it was.
struct ReplayOutcome {
  size_t states_before_view = 0;
  std::optional<estimate::ContourUpdateStats> contour;
};
enum class BeliefUpdate { lowest_point_regrasp, height, second_grasp, two_gripper_view, release };
const char* to_string(BeliefUpdate update);
using AfterUpdate =
    std::function<void(size_t step, BeliefUpdate update, const estimate::Estimator& estimator)>;
Result<ReplayOutcome> replay(const ObservationSequence& sequence, estimate::Estimator& estimator,
                             bool stop_before_view = false, const AfterUpdate& after_update = {});

}  // namespace unfurl::eval
