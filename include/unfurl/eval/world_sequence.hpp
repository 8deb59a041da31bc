// A disambiguation sequence played in the world (MuJoCo cloth, its own noisy garment and mesh):
// pick up the crumpled garment, regrasp the lowest point k times, take the lowest point with the
// free gripper and spread, with a rendered head-camera frame after each step and the world's
// ground truth beside it. What the estimator may see (frames, tool poses, which gripper holds)
// and what only the scorer may see (truth) are kept in separate fields.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/daemon/daemon_config.hpp"
#include "unfurl/estimate/transition.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/world/camera_render.hpp"
#include "unfurl/world/cloth_world.hpp"
#include "unfurl/world/ground_truth.hpp"
#include "unfurl/world/scene_script.hpp"
#include "unfurl/world/world_garment.hpp"

namespace unfurl::eval {

// unfurld's sequence (hang.second_grasp: below_holder after its lowest-pair view) goes on after
// the lowest-point spread: the right gripper lets go and the left one hangs the garment
// (release_and_hang, a height), then the right gripper takes the cloth depth_m below the left
// one and they spread (below_holder_grasp_and_spread, a two-gripper view).
enum class StepKind {
  pick_up,
  lowest_point_regrasp,
  second_grasp_and_spread,
  release_and_hang,
  below_holder_grasp_and_spread
};

// The steps after which both grippers hold and the view camera looks at them.
constexpr bool is_two_gripper_view(StepKind kind) {
  return kind == StepKind::second_grasp_and_spread ||
         kind == StepKind::below_holder_grasp_and_spread;
}

struct ObservedStep {
  StepKind kind = StepKind::pick_up;
  // Who holds after the step: for pick-up, regrasps and the release the one gripper; for a
  // spread the gripper that kept its grasp while the other took the cloth.
  estimate::Gripper holding = estimate::Gripper::left;
  cv::Mat3b frame;                              // the left head camera, after the step settled
  std::array<Eigen::Isometry3d, 2> tool_poses;  // [left, right], as forward kinematics gives them
  cv::Mat3b right_frame;  // the right head camera, for the heights (none for the two-gripper view)
  // below_holder_grasp_and_spread: how far below the holder the cloth was taken (the robot's
  // own choice, so the estimator may know it): BelowHolderSequence::depth_m under the holder,
  // else the straight line from the holder to the point taken (what the head's stereo pair
  // measures), the least length of cloth between them.
  double below_holder_depth_m = 0;
};

// Where the free gripper closes: on the cloth depth_m below the holder, on the point straight
// below it (unfurld's hang point: the cloth pixel nearest it on that image row) or at the
// cloth's edge on the free gripper's side at that height; or at the hang's extreme on the free
// gripper's side, wherever that is at least 0.1 m below the holder (depth_m unused).
enum class BelowHolderAim { under_holder, cloth_edge, side_extreme };

struct BelowHolderSequence {
  double depth_m = 0.30;  // unfurld's hang.second_grasp_depth_m
  BelowHolderAim aim = BelowHolderAim::under_holder;
};

struct WorldSequenceSettings {
  int lowest_point_regrasps = 2;
  // Unset: the paper's sequence, ending at the lowest-point spread. Set: unfurld's, going on
  // with the release and the below-holder spread (StepKind).
  std::optional<BelowHolderSequence> below_holder;
  // The two-point view's separation from the last measured height (unfurld's, the same rule):
  // here 0.8 of it, capped so that both grippers stay in the camera's view beside the table.
  daemon::ViewSeparation view_separation{
      .per_height = 0.8, .min_m = 0.15, .max_m = 0.45, .step_m = 0.05};
  // Where the garment hangs: beside the table (which spans y ±0.6 from x 0.6 on), about a metre
  // from the head, so that a garment hanging a metre below the grippers fits the camera's 70°
  // vertical view; in front of the table the head is ~0.3 m away and sees it foreshortened. The
  // head looks at `view_target_m`; the grippers spread across the camera's line of sight.
  world::SceneSettings scene{.hang_x_m = 0.55, .hang_y_m = 0.85, .hang_z_m = 1.35};
  Eigen::Vector3d view_target_m{0.55, 0.85, 0.9};
  // The two-gripper view: the grippers spread at this height with the head looking at
  // spread_view_target_m (unfurld's hang.view_z_m and hang.view_look_at_m); NaN: at the hang, the
  // head as for the heights.
  double spread_z_m = NAN;
  Eigen::Vector3d spread_view_target_m = Eigen::Vector3d::Constant(NAN);
  // The robot's base backed off along x by this much (unfurld's hang.base_travel_m): the head,
  // and with it the cameras, move with it.
  double base_travel_m = 0;
  world::CameraNoise noise;
  world::ClothParameters cloth;        // the world's cloth and its MuJoCo solver
  world::WorldGarmentOptions garment;  // the world's copy of the garment (noise, mesh size)
};

// Where unfurld hangs a garment and looks at it (unfurld.yaml's hang: section, in the base frame
// at hang.base_travel_m): the heights the estimator reads there, and its two-point view at
// hang.view_sep_* from the height, the paper's second grasp of the lowest point (unfurld's
// lowest_pair_view).
// The estimator must be fitted where it measures: the head looks down at this hang (~0.6 m in
// front of it), and the single camera's height reads longer than beside the table
// (bench/height_bench).
WorldSequenceSettings settings_at_daemon_hang(const daemon::HangConfig& hang,
                                              const robot::RobotModel& robot);

// The tools' --hang: "unfurld" (settings_at_daemon_hang from the daemon's config file and the
// robot model file) or "beside-table" (the defaults above, where the fits before 2026-12-22 were
// made). Errors name the file or the unknown value.
Result<WorldSequenceSettings> load_world_sequence_settings(const std::string& hang,
                                                           const std::string& daemon_config_path,
                                                           const std::string& robot_path);

// The head's left camera for the heights and for the two-gripper view of `settings`, and the
// right camera for the heights' stereo reading (estimate::HeightReading).
struct SequenceCameras {
  vision::PinholeCamera height, view;
  vision::PinholeCamera height_right;
};

struct WorldSequence {
  std::string garment_id;  // the catalogue id of what the world holds
  std::uint64_t seed = 0;
  vision::PinholeCamera camera;        // the heights' view
  vision::PinholeCamera right_camera;  // the heights' right eye
  vision::PinholeCamera view_camera;   // the two-gripper view's (the same unless the head turned)
  std::vector<ObservedStep> steps;
  // Ground truth after each step (same order), for the scorer only.
  std::vector<world::GroundTruth> truth;
  world::WorldGarment garment;
  double world_wall_s = 0;
  double separation_m = 0;  // what the spread used
};

// The head's cameras (intrinsics from `calibration`) with the head turned so that `target_m`
// lies on the left camera's optical axis: the hanging garment fills the view, rather than the
// table the calibration's default head pose looks at.
Result<vision::StereoRig> head_cameras_looking_at(const robot::RobotModel& robot,
                                                  const vision::StereoRig& calibration,
                                                  const Eigen::Vector3d& target_m);

// Both of `settings`' cameras, the robot's base where the settings put it.
Result<SequenceCameras> sequence_cameras(const robot::RobotModel& robot,
                                         const vision::StereoRig& calibration,
                                         const WorldSequenceSettings& settings);

// The same from the calibration file (its cameras' intrinsics) and the robot model file;
// errors name the file.
Result<SequenceCameras> load_sequence_cameras(const std::string& calibration_path,
                                              const std::string& robot_path,
                                              const WorldSequenceSettings& settings);

// The height the sequence needs for the separation comes from `measure_height` (the estimator's
// own measurement of the last frame; the world does not hand out heights). Errors name the step.
Result<WorldSequence> run_world_sequence(
    const garment::GarmentSpec& spec, std::uint64_t seed, const SequenceCameras& cameras,
    const WorldSequenceSettings& settings,
    const std::function<Result<double>(const ObservedStep&)>& measure_height);

// `runs` sequences, run r on specs[r mod |specs|] with seed base_seed·100000 + r, `jobs` worlds
// at a time (MuJoCo runs on one thread each). The heights for the spread come from the
// estimator's own measurement of the frame (estimate::observe_height). `progress(done, runs,
// line)` after each, from the worker that finished it (serialised).
std::vector<Result<WorldSequence>> run_world_sequences(
    std::span<const garment::GarmentSpec> specs, int runs, std::uint64_t base_seed,
    const SequenceCameras& cameras, const WorldSequenceSettings& settings, int jobs,
    const std::function<void(int, int, const std::string&)>& progress = {});

}  // namespace unfurl::eval
