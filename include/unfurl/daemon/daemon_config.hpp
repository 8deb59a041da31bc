// unfurld's configuration (firmware-config/unfurld.yaml; the file documents every field). Relative
// paths in it are relative to the file's directory, so the same file works from the repository
// and from the installed tree. A bad file is refused naming file:line, field and value.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/daemon/run_state_machine.hpp"

namespace unfurl::daemon {

enum class CanTransportKind { loopback, socketcan };

// Where a held garment hangs for the observations and where the head looks (docs/ARCHITECTURE.md,
// "The hang geometry"): the base backs off the table by base_travel_m (negative: backwards) and
// the garment hangs in front of it, reachable by both arms with the tool horizontal (a from-above
// grasp is out of reach this high). point_m and look_at_m are in the base frame at that travel.
// Where on a hanging garment the free gripper takes it.
enum class HangPoint { lowest_point, below_holder };
const char* to_string(HangPoint point);

// The two-point view's separation. The paper's §IV-C holds the grippers "separated by a distance
// of roughly h_{t-1}", the height of the last one-gripper hang, so that the cloth between the
// two ends hangs nearly straight and its shape tells the garments apart; held closer, the slack
// folds in between the grippers, as the world's cloth does and the simulation's does not
// (README, "The view's separation"). per_height·h clamped to [min_m, max_m] (0.60 m apart the
// grippers are near the head camera's image corners) and floored to a multiple of step_m, so
// that runs share the pair simulation cache's buckets; per_height 0: min_m whatever the height.
struct ViewSeparation {
  double per_height = 0.8;
  double min_m = 0.30;
  double max_m = 0.60;
  double step_m = 0.05;
  double at_height_m(double height_m) const;
};

struct HangConfig {
  double base_travel_m = -0.5;
  Eigen::Vector3d point_m{0.60, 0.0, 1.50};
  Eigen::Vector3d look_at_m{0.60, 0.0, 0.95};
  // The two-point view: the grippers view_sep apart at view_z_m, the head looking at
  // view_look_at_m (higher than look_at_m: the grippers must be in the image).
  ViewSeparation view_sep;
  double view_z_m = 1.40;
  Eigen::Vector3d view_look_at_m{0.60, 0.0, 1.15};
  // What the free gripper takes for the two-point view: the lowest point (§IV-C), or the hang
  // second_grasp_depth_m below the holding gripper (estimate::below_holder_transition). The
  // lowest pair is the one the estimator identifies: in the world (unfurl-eval disambiguation
  // --second-grasp) the grasp state was right in 7 of 12 towel and t-shirt runs at the lowest
  // pair and in none after the below-holder grasp; held 0.30 m apart the side drag lays it.
  HangPoint second_grasp = HangPoint::lowest_point;
  double second_grasp_depth_m = 0.30;
  // With a below-holder second grasp: first the paper's view of the holder and its lowest point,
  // then the right gripper lets go and the left's end is held for the below-holder grasp
  // (estimate::release_transition). The lowest-point chain alternates between a t-shirt's cuffs
  // and hem corners (a towel's corners), and which one ends in the holder depends on the random
  // first grasp: the below-holder view alone took a hem for a cuff in both e2e t-shirt runs of
  // 2026-12-22, while the lowest pair is the same two ends whichever holds which (its effect on
  // identification not measured yet).
  bool lowest_pair_view = true;
  // Before the first lay-down the grippers spread towards the identified state's taut hang
  // taut_step_m at a time, reading the cloth's pull from the arms' joint efforts, and move back
  // taut_backoff_m from where it reaches taut_pull_n (daemon/taut_spread.cpp): a wrong grasp
  // state's taut hang can be wider than the cloth really held.
  double taut_pull_n = 1.0;
  // A hang whose taut one the arms cannot lay down is laid down from this separation (the side
  // drag lays at most 0.44 m apart, planner.yaml): its hang simulated so, the lay-down's first
  // move brings the grippers to it.
  double lay_down_sep_m = 0.30;
  // Beyond the paper: after the pick-up and each lowest-point regrasp the holder shakes the hang
  // shake_cycles times up and down by ±shake_amplitude_m at shake_frequency_hz before it is looked
  // at (daemon/hang_shake.cpp), so that cloth bunched by friction falls open; 0 cycles: the
  // paper's hang.
  int shake_cycles = 0;
  double shake_amplitude_m = 0.04;
  double shake_frequency_hz = 3.0;
  double taut_step_m = 0.01;
  double taut_backoff_m = 0.03;
  int taut_settle_ms = 400;
};

struct DaemonConfig {
  std::string source;  // the file, for messages
  // control:
  std::string socket_path = "/run/unfurld/control.sock";
  std::string socket_group;               // "" = the daemon's own group
  std::vector<std::string> admin_groups;  // may send control commands besides owner and root
  bool root_allowed = true;
  // state_dir: run records live in <state_dir>/runs
  std::string state_dir = "/var/lib/unfurld";
  // can:
  CanTransportKind can_transport = CanTransportKind::loopback;
  std::string can_loopback_socket;  // transport: loopback
  std::string can_interface;        // transport: socketcan
  int can_state_deadline_ms = 500;
  // camera:
  std::string camera_socket;
  int camera_stale_after_ms = 2000;
  // the rest
  int solver_threads = 2;
  std::string robot_model;   // pr2.yaml
  std::string garments_dir;  // the catalogue `start` and `garments.*` use by default
  std::string tables_dir;    // where unfurl-tables writes <id>.hanging.tbl, <id>.pairs.K-of-N.tbl
  std::array<std::array<double, 7>, 2> park_rad{};  // [left, right] arm joints at park
  int bring_up_timeout_ms = 20'000;  // CAN reports and a first camera frame within this
  int park_timeout_ms = 20'000;
  int solver_silence_ms = 60'000;  // a pool that runs no probe task this long trips the watchdog
  int run_silence_ms = 30'000;     // a run thread that does not check in this long trips it
  RunPolicy run;
  HangConfig hang;
  std::string camera_calibration;  // camera.yaml: the head cameras' intrinsics and the table
  // estimator.yaml (estimate/estimator_config.hpp); the defaults when the file does not exist.
  std::string estimator_config;
  std::string planner_config;  // planner.yaml (plan/planner_config.hpp), required
  // The MAP article's marginal probability for a confident identify. The grasp state is the
  // MAP's within that article: its own probability is spread over the garment's symmetric and
  // neighbouring vertices (a towel's four corners alike), so it is reported, not thresholded.
  double identify_min_probability = 0.5;
  int settle_frames = 15;  // camera frames waited after a motion (10 Hz)
};

Result<DaemonConfig> load_daemon_config(const std::string& path);
// `base_dir` resolves relative paths.
Result<DaemonConfig> parse_daemon_config(const std::string& yaml_text, const std::string& source,
                                         const std::string& base_dir);

}  // namespace unfurl::daemon
