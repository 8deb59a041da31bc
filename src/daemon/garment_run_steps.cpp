#include "unfurl/daemon/garment_run_steps.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "garment_run_support.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/candidate_catalogue.hpp"
#include "unfurl/daemon/hang_assist.hpp"
#include "unfurl/daemon/table_region.hpp"
#include "unfurl/estimate/belief_picture.hpp"
#include "unfurl/estimate/candidate_set.hpp"
#include "unfurl/estimate/observation.hpp"
#include "unfurl/estimate/taut_separation.hpp"
#include "unfurl/estimate/view_picture.hpp"
#include "unfurl/robot/reach.hpp"
#include "unfurl/robot/two_arm_motion.hpp"
#include "unfurl/sim/ipm_solver.hpp"
#include "unfurl/vision/contour.hpp"
#include "unfurl/vision/hang_point.hpp"
#include "unfurl/vision/measure.hpp"
#include "unfurl/vision/render.hpp"
#include "unfurl/vision/segmentation.hpp"

namespace unfurl::daemon {
namespace {

using namespace run_support;

// For messages.
const char* point_name(HangPoint point) {
  return point == HangPoint::lowest_point ? "lowest point" : "below-holder point";
}

constexpr double kAtTarget_rad = 1e-2;
constexpr double kBaseAtTarget_m = 2e-3;
constexpr int kBaseTimeout_ms = 30'000;
// A grasp closes only once the arm is this close to its target (1e-2 rad at the shoulder is
// ~1 cm at the jaws, as much as they tolerate).
constexpr double kAtGraspTarget_rad = 1e-3;
constexpr double kIntoJaws_m = 0.02;
constexpr double kHeapHeight_m = 0.04;             // where a heap's deepest pixel is looked for
constexpr double kBackOff_m = 0.12;                // behind an air grasp, along the approach
constexpr double kLiftZ_m[] = {1.15, 1.05, 0.95};  // above the heap, before the back-off
// A pick-up point moved into reach is at least this deep inside the heap's silhouette (~1.5 cm
// at the table's distance: the jaws close on cloth, not its edge).
constexpr float kMinHeapDepth_px = 8;
constexpr double kGraspForce_n = 30.0;
constexpr int kLowestPointAttempts = 3;
constexpr double kLowestPointPitches_rad[] = {0.0, 0.4, 0.8};
constexpr int kMotionTimeout_ms = 20'000;
constexpr int kGripperTimeout_ms = 3'000;

}  // namespace

GarmentRunSteps::GarmentRunSteps(HardwareRig& rig, const robot::RobotModel& robot,
                                 const DaemonConfig& config, vision::CameraCalibration calibration,
                                 const estimate::EstimatorParameters& parameters,
                                 const plan::PlannerConfig& planner)
    : rig_(rig),
      robot_(robot),
      config_(config),
      calibration_(std::move(calibration)),
      parameters_(parameters),
      planner_config_(planner) {
  // The planner's lay-down motions start where this daemon hangs the garment.
  planner_config_.motion.hang_base_travel_m = config_.hang.base_travel_m;
}

GarmentRunSteps::~GarmentRunSteps() = default;

Status GarmentRunSteps::begin(const RunRequest& request, StepContext& ctx) {
  const double travel_m = config_.hang.base_travel_m;
  if (travel_m < robot_.base_travel_limits_m[0] || travel_m > robot_.base_travel_limits_m[1]) {
    return Error{cat(config_.source, ": hang.base_travel_m: ", travel_m, " is outside ",
                     robot_.source, "'s base.travel_limits_m [", robot_.base_travel_limits_m[0],
                     ", ", robot_.base_travel_limits_m[1], "]")};
  }
  auto specs = load_candidates(request.garments_dir, request.articles);
  if (!specs) return specs.error();
  estimate::CandidateOptions options;
  options.table_cache_dir = config_.tables_dir;
  if (!options.table_cache_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.table_cache_dir, ec);
    if (ec) {
      return Error{cat("tables_dir ", options.table_cache_dir, ": cannot create: ", ec.message())};
    }
  }
  ctx.progress(cat("candidates: ", specs->size(), " articles from ", request.garments_dir,
                   " (hanging tables cached in ", config_.tables_dir, ")"));
  ctx.check_in();
  auto candidates = estimate::build_candidates(
      *specs, ctx.solver_pool(), options, [&](size_t done, size_t total, const std::string& id) {
        ctx.check_in();
        ctx.progress(cat("candidates: ", done, "/", total, " ", id));
      });
  if (!candidates) return Error{cat("candidates: ", candidates.error().message)};
  estimator_.reset();
  candidates_ = std::move(*candidates);
  cache_ = std::make_unique<estimate::PairSimulationCache>(0.01, config_.tables_dir);
  reset_belief(ctx);
  return {};
}

void GarmentRunSteps::reset_belief(StepContext& ctx) {
  // The pair simulations cached stay valid (they depend on the articles only).
  estimator_ =
      std::make_unique<estimate::Estimator>(candidates_, parameters_, *cache_, ctx.solver_pool());
  holder_.reset();
  garment_on_table_ = true;
  height_pending_ = false;
  last_height_m_.reset();
  last_lowest_view_.release();
  lowest_points_caught_ = 0;
  belief_pictures_ = 0;
  planning_.reset();
  plan_.reset();
  {
    std::lock_guard lock(mutex_);
    plan_snapshot_ = nullptr;
  }
  snapshot_belief();
}

Result<StartFrom> GarmentRunSteps::start_over(StepContext& ctx) {
  if (!estimator_) return Error{"start over: begin() did not run"};
  // Hung from a gripper that still holds it (the left where both do), as after a pick-up,
  // wherever it is: away from the table letting go would drop it on the floor (the demo's
  // t-shirt, laid down as the hand towel it was taken for, slipped out of the right gripper and
  // was lost), and so it would at the table when the garment has slid over its edge (the
  // 2026-12-24 demo: a table regrasp's first gripper held the t-shirt, the second closed on
  // nothing 60 cm above the rest of it, and letting go left it on the floor).
  std::optional<hw::Side> holder;
  for (hw::Side side : {hw::Side::left, hw::Side::right}) {
    auto state = rig_.gripper(side).state();
    if (!state) return Error{cat("start over: ", state.error().message)};
    if (state->holding && !holder) holder = side;
  }
  if (!holder && garment_on_table_) {
    for (hw::Side side : {hw::Side::left, hw::Side::right}) {
      if (auto s = open_gripper(side, ctx); !s)
        return Error{cat("start over: ", s.error().message)};
    }
    if (auto s = park(ctx); !s) return Error{cat("start over: ", s.error().message)};
    reset_belief(ctx);
    return StartFrom::pick_up;
  }
  if (!holder) {
    return Error{
        "the garment is neither on the table nor in a gripper (dropped: on the floor, or over "
        "the table's edge)"};
  }
  const hw::Side free = other(*holder);
  if (auto s = open_gripper(free, ctx); !s) return Error{cat("start over: ", s.error().message)};
  if (garment_on_table_) {
    // At the table both tools may be down at the cloth: the free one rises off it before it
    // parks, and the holder lifts as the pick-up does.
    auto free_tool = measured_tool(free);
    if (!free_tool) return Error{cat("start over: ", free_tool.error().message)};
    Eigen::Isometry3d above = *free_tool;
    above.translation().z() += kPreGraspHeight_m;
    if (auto above_q = reach(free, above, "start over (rising off the cloth)")) {
      if (auto s = move_arm(free, *above_q, kApproachSpeed_rad_s, ctx); !s)
        return Error{cat("start over: ", s.error().message)};
    }
    auto held_tool = measured_tool(*holder);
    if (!held_tool) return Error{cat("start over: ", held_tool.error().message)};
    if (auto s = lift_from_table(*holder, held_tool->translation(), "start over (lift)", ctx); !s)
      return s.error();
  }
  if (auto s = move_arm(free, park_q(free), kCarrySpeed_rad_s, ctx); !s)
    return Error{cat("start over: parking the ", name_of(free), " arm: ", s.error().message)};
  if (auto s = drive_base(config_.hang.base_travel_m, robot_.base_lateral_m, ctx); !s)
    return Error{cat("start over (backing off the table): ", s.error().message)};
  if (auto s = point_head(in_world(config_.hang.look_at_m), ctx); !s)
    return Error{cat("start over: ", s.error().message)};
  if (auto s =
          move_to(*holder, hang_pose(*holder), kCarrySpeed_rad_s, "start over (to the hang)", ctx);
      !s)
    return s.error();
  if (auto s = check_holding({*holder}, "at the hang"); !s) return s.error();
  reset_belief(ctx);
  holder_ = holder;
  garment_on_table_ = false;
  height_pending_ = true;
  ctx.progress(
      cat("start over: the ", name_of(*holder), " gripper still holds the garment; hung from it"));
  return StartFrom::lowest_point_regrasp;
}

// --- robot state and motion -------------------------------------------------------------------

Result<robot::ArmJoints> GarmentRunSteps::measured_joints(hw::Side side) const {
  auto state = rig_.arm(side).joint_states();
  if (!state) return state.error();
  robot::ArmJoints q;
  for (int j = 0; j < robot::kArmDof; ++j)
    q[j] = state->joints[static_cast<size_t>(j)].position_rad;
  return q;
}

Result<Eigen::Isometry3d> GarmentRunSteps::measured_tool(hw::Side side) const {
  auto q = measured_joints(side);
  if (!q) return q.error();
  return robot_.tool_pose(robot_side(side), *q);
}

Status GarmentRunSteps::move_arms(const robot::ArmJoints& left_q, const robot::ArmJoints& right_q,
                                  double speed_rad_s, StepContext& ctx) {
  if (ctx.estopped()) return Error{"e-stop: not moving"};
  auto left_now = measured_joints(hw::Side::left);
  if (!left_now) return left_now.error();
  auto right_now = measured_joints(hw::Side::right);
  if (!right_now) return right_now.error();
  // A continuous joint (the wrist roll) goes the short way round: the IK of a waypoint may wind
  // it a whole turn from where it is, the same pose, and turning the jaws a whole turn swings
  // what they hold (the last demo's lay-downs: 6.2 rad).
  const robot::TwoArmJoints from{*left_now, *right_now};
  const robot::TwoArmJoints to{robot_.nearest_turn(robot::Side::left, left_q, *left_now),
                               robot_.nearest_turn(robot::Side::right, right_q, *right_now)};
  // Carrying the garment between both grippers, a joint-space move that would part them (the
  // cloth between them is all it has: robot/two_arm_motion.hpp) goes the straight way instead.
  const double parting_m =
      both_holding() ? robot::joint_path_separation_excess_m(robot_, from, to) : 0.0;
  if (parting_m > kMaxCarryParting_m) {
    // Waypoints nearer together keep the descents on one branch where 5 cm did not.
    auto path = robot::straight_two_arm_path(robot_, from, to, kStraightStep_m);
    if (!path) path = robot::straight_two_arm_path(robot_, from, to, kStraightStep_m / 2.5);
    if (path) {
      ctx.progress(cat("carrying along straight lines in ", path->size(),
                       " moves (in joint space the grippers would part by ",
                       std::round(parting_m * 1000) / 10, " cm)"));
      for (const robot::TwoArmJoints& q : *path) {
        if (auto s = move_arms_along_joints(q.left, q.right, speed_rad_s, ctx); !s) return s;
      }
      return {};
    } else {
      ctx.progress(cat("carrying: the straight way fails (", path.error().message,
                       "); moving in joint space"));
    }
  }
  return move_arms_along_joints(to.left, to.right, speed_rad_s, ctx);
}

bool GarmentRunSteps::both_holding() const {
  for (hw::Side side : {hw::Side::left, hw::Side::right}) {
    auto state = rig_.gripper(side).state();
    if (!state || !state->holding) return false;
  }
  return true;
}

Status GarmentRunSteps::move_arms_along_joints(const robot::ArmJoints& left_q,
                                               const robot::ArmJoints& right_q, double speed_rad_s,
                                               StepContext& ctx) {
  if (ctx.estopped()) return Error{"e-stop: not moving"};
  const robot::ArmJoints* targets[2] = {&left_q, &right_q};
  std::array<robot::ArmJoints, 2> now;
  double largest = 1e-6;
  for (hw::Side side : {hw::Side::left, hw::Side::right}) {
    auto q = measured_joints(side);
    if (!q) return q.error();
    now[static_cast<size_t>(side)] = *q;
    largest = std::max(largest, (*targets[static_cast<int>(side)] - *q).cwiseAbs().maxCoeff());
  }
  // A long joint-space move (a wrist roll wound round by IK) takes longer than the usual limit.
  const double expected_s = largest / speed_rad_s;
  for (hw::Side side : {hw::Side::left, hw::Side::right}) {
    const robot::ArmJoints& q = *targets[static_cast<int>(side)];
    const robot::ArmJoints& at = now[static_cast<size_t>(side)];
    std::vector<double> position(robot::kArmDof), velocity(robot::kArmDof);
    for (int j = 0; j < robot::kArmDof; ++j) {
      position[j] = q[j];
      // Every joint of both arms arrives together: the path is a straight line in joint space.
      velocity[j] = std::max(0.05, speed_rad_s * std::abs(q[j] - at[j]) / largest);
    }
    if (auto s = rig_.arm(side).set_joint_targets(position, velocity); !s) return s;
  }
  const int timeout_ms =
      std::max(kMotionTimeout_ms, static_cast<int>(std::ceil(2000 * expected_s)) + 5000);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    if (ctx.estopped()) return Error{"e-stop during a motion"};
    bool there = true;
    for (hw::Side side : {hw::Side::left, hw::Side::right}) {
      auto now = measured_joints(side);
      if (!now) return now.error();
      there =
          there && (*now - *targets[static_cast<int>(side)]).cwiseAbs().maxCoeff() < kAtTarget_rad;
    }
    if (there) return {};
    if (std::chrono::steady_clock::now() >= deadline) {
      return Error{cat("the arms did not reach their targets within ", timeout_ms, " ms")};
    }
    ctx.check_in();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

Status GarmentRunSteps::move_arm(hw::Side side, const robot::ArmJoints& q, double speed_rad_s,
                                 StepContext& ctx) {
  auto still = measured_joints(other(side));
  if (!still) return still.error();
  return side == hw::Side::left ? move_arms(q, *still, speed_rad_s, ctx)
                                : move_arms(*still, q, speed_rad_s, ctx);
}

Result<std::vector<Eigen::Isometry3d>> GarmentRunSteps::measured_tools() const {
  std::vector<Eigen::Isometry3d> tools;
  for (hw::Side side : {hw::Side::left, hw::Side::right}) {
    auto tool = measured_tool(side);
    if (!tool) return tool.error();
    tools.push_back(*tool);
  }
  return tools;
}

Result<robot::ArmJoints> GarmentRunSteps::reach(hw::Side side, const Eigen::Isometry3d& target,
                                                const char* what) const {
  auto other_q = measured_joints(other(side));
  if (!other_q) return other_q.error();
  const robot::ReachAnswer answer = robot::check_reach(robot_, robot_side(side), target, &*other_q);
  if (!answer.reachable) {
    const Eigen::Vector3d p = target.translation();
    return Error{cat(what, ": the ", name_of(side), " arm cannot reach (", p.x(), ", ", p.y(), ", ",
                     p.z(), "): ", answer.reason)};
  }
  return answer.q;
}

Status GarmentRunSteps::move_to(hw::Side side, const Eigen::Isometry3d& target, double speed_rad_s,
                                const char* what, StepContext& ctx) {
  auto q = reach(side, target, what);
  if (!q) return q.error();
  if (auto s = move_arm(side, *q, speed_rad_s, ctx); !s)
    return Error{cat(what, ": ", s.error().message)};
  return {};
}

Status GarmentRunSteps::sync_base() {
  auto state = rig_.base().joint_states();
  if (!state) return state.error();
  if (state->joints.size() < 2) return Error{"the base reports fewer than its two drives"};
  robot_.base_travel_m = state->joints[0].position_rad;
  robot_.base_lateral_m = state->joints[1].position_rad;
  return {};
}

Status GarmentRunSteps::drive_base(double travel_m, double lateral_m, StepContext& ctx) {
  if (ctx.estopped()) return Error{"e-stop: not driving"};
  const std::vector<double> position = {travel_m, lateral_m};
  const std::vector<double> velocity = {robot_.base_travel_speed_m_s, robot_.base_travel_speed_m_s};
  if (auto s = rig_.base().set_joint_targets(position, velocity); !s) return s;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(kBaseTimeout_ms);
  while (true) {
    if (ctx.estopped()) return Error{"e-stop while driving the base"};
    if (auto s = sync_base(); !s) return s;
    if (std::abs(robot_.base_travel_m - travel_m) < kBaseAtTarget_m &&
        std::abs(robot_.base_lateral_m - lateral_m) < kBaseAtTarget_m) {
      return {};
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      return Error{cat("the base did not reach (", travel_m, ", ", lateral_m, ") m within ",
                       kBaseTimeout_ms, " ms")};
    }
    ctx.check_in();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

Status GarmentRunSteps::point_head(const Eigen::Vector3d& target_m, StepContext& ctx) {
  auto angles = robot_.head_angles_to_look_at(target_m, robot::StereoEye::left);
  if (!angles) return Error{cat("head: ", angles.error().message)};
  const std::vector<double> position = {angles->pan_rad, angles->tilt_rad};
  const std::vector<double> velocity = {1.0, 1.0};
  if (auto s = rig_.head().set_joint_targets(position, velocity); !s) return s;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(kMotionTimeout_ms);
  while (true) {
    auto state = rig_.head().joint_states();
    if (!state) return state.error();
    if (std::abs(state->joints[0].position_rad - position[0]) < kAtTarget_rad &&
        std::abs(state->joints[1].position_rad - position[1]) < kAtTarget_rad) {
      return {};
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      return Error{cat("head: not at its target within ", kMotionTimeout_ms, " ms")};
    }
    ctx.check_in();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

Result<GarmentRunSteps::Frame> GarmentRunSteps::settled_frame(StepContext& ctx, int frames) {
  auto first = rig_.camera().latest_frame();
  if (!first) return Error{cat("camera: ", first.error().message)};
  const uint64_t wanted = first->sequence + static_cast<uint64_t>(std::max(frames, 1));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (true) {
    auto frame = rig_.camera().latest_frame();
    if (!frame) return Error{cat("camera: ", frame.error().message)};
    if (frame->sequence >= wanted) {
      auto head = rig_.head().joint_states();
      if (!head) return head.error();
      Frame out{std::move(*frame), calibration_.stereo};
      const double pan = head->joints[0].position_rad, tilt = head->joints[1].position_rad;
      out.cameras.left.world_from_camera =
          robot_.head_camera_pose(pan, tilt, robot::StereoEye::left);
      out.cameras.right.world_from_camera =
          robot_.head_camera_pose(pan, tilt, robot::StereoEye::right);
      return out;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      return Error{cat("camera: no new frame for 30 s (waiting for ", frames, " frames)")};
    }
    ctx.check_in();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

Result<GarmentRunSteps::Frame> GarmentRunSteps::still_frame(StepContext& ctx) {
  constexpr double kStillPx = 3.0, kStillArea = 0.02;
  constexpr size_t kStillFrames = 5;
  constexpr int kStillTimeout_ms = 8'000;
  auto frame = settled_frame(ctx, config_.settle_frames);
  if (!frame) return frame.error();
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(kStillTimeout_ms);
  std::vector<std::pair<Eigen::Vector2d, double>> seen;  // lowest pixel, area
  while (true) {
    const cv::Mat1b mask = vision::segment_garment(to_mat(frame->frame.left), {}, {});
    const auto lowest = vision::lowest_mask_point(mask);
    seen.emplace_back(lowest.value_or(Eigen::Vector2d(-1, -1)), double(cv::countNonZero(mask)));
    if (seen.size() >= kStillFrames) {
      const auto& last = seen.back();
      bool still = last.second > 0;
      for (size_t k = seen.size() - kStillFrames; still && k + 1 < seen.size(); ++k) {
        still = (seen[k].first - last.first).norm() <= kStillPx &&
                std::abs(seen[k].second - last.second) <= kStillArea * last.second;
      }
      if (still) return frame;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      ctx.progress(cat("the garment still moves after ", kStillTimeout_ms / 1000,
                       " s more; using the latest frame"));
      return frame;
    }
    frame = settled_frame(ctx, 1);
    if (!frame) return frame.error();
  }
}

Status GarmentRunSteps::close_gripper(hw::Side side, bool& holding, StepContext& ctx) {
  if (ctx.estopped()) return Error{"e-stop: not closing"};
  if (auto s = rig_.gripper(side).close(kGraspForce_n); !s) return s;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(kGripperTimeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    auto state = rig_.gripper(side).state();
    if (!state) return state.error();
    if (state->closing && (state->holding || state->opening_m < 0.02)) {
      holding = state->holding;
      return {};
    }
    ctx.check_in();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return Error{cat("the ", name_of(side), " gripper did not report closed within ",
                   kGripperTimeout_ms, " ms")};
}

Status GarmentRunSteps::open_gripper(hw::Side side, StepContext& ctx) {
  if (ctx.estopped()) return Error{"e-stop: not opening"};
  if (auto s = rig_.gripper(side).open(); !s) return s;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(kGripperTimeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    auto state = rig_.gripper(side).state();
    if (!state) return state.error();
    if (!state->closing && !state->holding) return {};
    ctx.check_in();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return Error{cat("the ", name_of(side), " gripper did not report open within ",
                   kGripperTimeout_ms, " ms")};
}

Status GarmentRunSteps::check_holding(std::initializer_list<hw::Side> sides,
                                      const std::string& when) {
  for (hw::Side side : sides) {
    auto state = rig_.gripper(side).state();
    if (!state) return state.error();
    if (!state->holding) {
      return Error{cat("the ", name_of(side), " gripper no longer holds the garment ", when,
                       " (its jaws closed on nothing)")};
    }
  }
  return {};
}

Eigen::Vector3d GarmentRunSteps::in_world(const Eigen::Vector3d& in_base_m) const {
  return robot_.base_footprint_in_world() * in_base_m;
}

Eigen::Isometry3d GarmentRunSteps::hang_pose(hw::Side side, double offset_m,
                                             std::optional<double> z_m) const {
  Eigen::Vector3d at = in_world(config_.hang.point_m);
  at.head<2>() += offset_m * spread_axis_;
  if (z_m) at.z() = *z_m;
  return robot::grasp_pose_sideways(at, robot_side(side));
}

// --- perception -------------------------------------------------------------------------------

Result<Eigen::Vector3d> GarmentRunSteps::hang_point(const Frame& frame, HangPoint target) {
  auto tools = measured_tools();
  if (!tools) return tools.error();
  const char* what = point_name(target);
  if (!holder_) return Error{cat(what, ": nothing is held")};
  const vision::PinholeCamera& left_camera = frame.cameras.left;
  const vision::PinholeCamera& right_camera = frame.cameras.right;
  const auto masks = [&](const hw::RawImage& image, const vision::PinholeCamera& camera) {
    return estimate::hang_point_masks(camera, to_mat(image), *tools);
  };
  const vision::EyeMasks left = masks(frame.frame.left, left_camera);
  const vision::EyeMasks right = masks(frame.frame.right, right_camera);
  const Eigen::Vector3d gripper = (*tools)[static_cast<size_t>(*holder_)].translation();
  Result<vision::HangPointReading> reading = Error{""};
  if (target == HangPoint::lowest_point) {
    reading = vision::locate_lowest_point(frame.cameras, left, right, gripper);
  } else {
    // On the image row of the point second_grasp_depth_m below the holder, the garment pixel
    // nearest to it, 6 px (~1 cm at the hang's distance) inside the cloth's edge.
    const Eigen::Vector3d below =
        gripper - Eigen::Vector3d(0, 0, config_.hang.second_grasp_depth_m);
    const auto projected = left_camera.project(below);
    if (!projected) return Error{"below-holder point: the point below the holder is out of view"};
    const auto on_row = vision::nearest_on_row(left.unshaved, *projected, 6);
    if (!on_row) {
      return Error{cat("below-holder point: no garment on the left image's row ",
                       std::lround(projected->y()), " (", config_.hang.second_grasp_depth_m,
                       " m below the holder)")};
    }
    // Where across its run the point lies (0 its left end, 1 its right end), for the right image.
    const double across_run = on_row->run.width() > 1 ? (on_row->px.x() - on_row->run.first) /
                                                            (on_row->run.last - on_row->run.first)
                                                      : 0.5;
    reading = vision::locate_hang_point(frame.cameras, right.unshaved, on_row->px, across_run,
                                        std::nullopt, gripper);
  }
  if (!reading) return Error{cat(what, ": ", reading.error().message)};
  // Both eyes side by side, the pixels read marked: the run's picture of this reading, saved
  // when the point is caught.
  {
    cv::Mat3b eyes[2];
    for (int eye = 0; eye < 2; ++eye) {
      eyes[eye] = to_mat(eye == 0 ? frame.frame.left : frame.frame.right);
      const Eigen::Vector2d& px = eye == 0 ? reading->left_px : reading->right_px;
      if (px.x() >= 0)
        cv::circle(eyes[eye], cv::Point(int(px.x()), int(px.y())), 6, {0, 0, 255}, 2);
    }
    cv::hconcat(eyes[0], eyes[1], last_lowest_view_);
  }
  const Eigen::Vector2d& left_px = reading->left_px;
  if (reading->triangulated) {
    last_lowest_ = cat("stereo, left px (", left_px.x(), ", ", left_px.y(), "), right px (",
                       reading->right_px.x(), ", ", reading->right_px.y(), ")");
  } else {
    last_lowest_ = cat("gripper plane, left px (", left_px.x(), ", ", left_px.y(), "), camera at (",
                       left_camera.centre_m().x(), ", ", left_camera.centre_m().y(), ", ",
                       left_camera.centre_m().z(), "), gripper (", gripper.x(), ", ", gripper.y(),
                       ", ", gripper.z(), ")");
  }
  return reading->point_m;
}

Result<nlohmann::json> GarmentRunSteps::observe_pending_height(StepContext& ctx) {
  if (!holder_) return Error{"height: nothing is held"};
  auto frame = still_frame(ctx);
  if (!frame) return frame.error();
  if (auto s = check_holding({*holder_}, "at the hang"); !s) return s.error();
  auto holding = measured_tool(*holder_);
  if (!holding) return holding.error();
  auto free_tool = measured_tool(other(*holder_));
  if (!free_tool) return free_tool.error();
  const std::vector<Eigen::Isometry3d> others = {*free_tool};
  height_pending_ = false;
  const estimate::HeadFrames frames{frame->cameras.left, to_mat(frame->frame.left),
                                    frame->cameras.right, to_mat(frame->frame.right)};
  auto reading = estimator_->measure_height(frames, *holding, others);
  if (!reading) return Error{cat("height: ", reading.error().message)};
  // The mean of the single-camera and the stereo readings (estimate::HeightReading), the one
  // the height model is fitted on (unfurl-fit --hang unfurld); without the stereo tip not at all
  // (EstimatorParameters::height_requires_stereo).
  const double height_m = reading->height_m();
  // The robot's world frame stands on the floor (robot_model.hpp): a garment hanging farther than
  // the gripper is high lies on it.
  if (auto s = estimator_->set_holder_above_floor_m(holding->translation().z()); !s) {
    return Error{cat("height: ", s.error().message)};
  }
  const bool applies = estimate::height_reading_applies(*reading, parameters_);
  last_height_m_ = height_m;
  if (applies) {
    const Status applied = estimator_->observe_height_m(height_m);
    snapshot_belief();
    if (!applied) return Error{cat("height: ", applied.error().message)};
  } else {
    ctx.progress(
        cat("height ", height_m, " m from the single camera alone (no stereo tip): not applied"));
  }
  return nlohmann::json{
      {"kind", "height"},
      {"applied", applies},
      {"holding", name_of(*holder_)},
      {"height_m", std::round(height_m * 1e4) / 1e4},
      {"single_height_m", std::round(reading->single.height_m * 1e4) / 1e4},
      {"stereo_height_m", reading->stereo_height_m
                              ? nlohmann::json(std::round(*reading->stereo_height_m * 1e4) / 1e4)
                              : nullptr},
      {"lowest_point_m", vec(reading->single.lowest_point_m)},
      {"frame", frame->frame.sequence}};
}

// --- the steps --------------------------------------------------------------------------------

Result<GarmentRunSteps::HeapSighting> GarmentRunSteps::heap_point(StepContext& ctx) {
  // The heap lies where the world lays garments out: behind the table's front edge.
  const double front_x = robot_.table.pose.translation().x() - robot_.table.half_extents_m.x();
  const double top_z = robot_.table_top_z_m();
  if (auto s = point_head({front_x + 0.25, robot_.table.pose.translation().y(), top_z}, ctx); !s)
    return s.error();
  auto frame = settled_frame(ctx, 3);
  if (!frame) return frame.error();
  // The parked grippers hang over the table's near half, as dark as cloth against the green: a
  // heap partly out of view was smaller than they and they were grasped at (the demo's t-shirt,
  // seed 1: six closings on nothing). They are masked out, as in every other view.
  auto tools = measured_tools();
  if (!tools) return tools.error();
  const cv::Mat1b left_seen = vision::segment_garment(
      to_mat(frame->frame.left), {}, estimate::gripper_regions(frame->cameras.left, *tools));
  const cv::Mat1b right_seen = vision::segment_garment(
      to_mat(frame->frame.right), {}, estimate::gripper_regions(frame->cameras.right, *tools));
  // Only cloth over the table top is on it: the demo's restart after a lay-down had left the
  // t-shirt off the near edge grasped for the cloth seen below that edge, at x = 0.17 m, out of
  // both arms' reach.
  const cv::Mat1b left = left_seen & table_top_mask(frame->cameras.left, robot_.table);
  const cv::Mat1b right = right_seen & table_top_mask(frame->cameras.right, robot_.table);
  const auto left_centre = centroid(left), right_centre = centroid(right);
  if (!left_centre || !right_centre) {
    // Not on the table nor in a gripper: start_over says so rather than look again (the
    // 2026-12-24 demo's third attempt found the t-shirt gone just as the second had).
    garment_on_table_ = false;
    const int off_table_px = cv::countNonZero(left_seen);
    return Error{off_table_px > 0
                     ? cat("no garment on the table in the head camera (", off_table_px,
                           " px of cloth seen, none over the table top: fallen off or hanging "
                           "over an edge)")
                     : std::string("no garment on the table in the head camera")};
  }
  // The grasp goes where the heap is deepest in the image (farthest from its outline: a
  // crumpled heap's centroid may lie on the table between folds); the right image's point is on
  // the same row (rectified pair), shifted by the silhouettes' disparity.
  cv::Mat1f distance;
  cv::distanceTransform(left, distance, cv::DIST_L2, 5);
  cv::Point deepest;
  cv::minMaxLoc(distance, nullptr, nullptr, nullptr, &deepest);
  // A garment laid flat far across the table is deepest where neither arm reaches from above
  // (e2e towel seed 72, after a failed table regrasp: (0.85, 0.10), 4.8 cm beyond the left arm,
  // twice): then the deepest pixel of the rest, on a 4 px grid, that one of them reaches.
  if (!heap_reachable(frame->cameras.left, Eigen::Vector2d(deepest.x, deepest.y))) {
    struct Candidate {
      float depth_px;
      cv::Point px;
    };
    std::vector<Candidate> candidates;
    for (int y = 0; y < distance.rows; y += 4) {
      for (int x = 0; x < distance.cols; x += 4) {
        if (distance(y, x) >= kMinHeapDepth_px) candidates.push_back({distance(y, x), {x, y}});
      }
    }
    std::stable_sort(
        candidates.begin(), candidates.end(),
        [](const Candidate& a, const Candidate& b) { return a.depth_px > b.depth_px; });
    for (const Candidate& c : candidates) {
      if (!heap_reachable(frame->cameras.left, Eigen::Vector2d(c.px.x, c.px.y))) continue;
      ctx.progress(cat("pick up: the heap's deepest point is out of reach; grasping ", c.depth_px,
                       " px deep instead of ", distance(deepest.y, deepest.x)));
      deepest = c.px;
      break;
    }
  }
  const Eigen::Vector2d left_px(deepest.x, deepest.y);
  {
    // The heap as the pick-up saw it: its deepest pixel (red), the silhouette's centre (blue).
    cv::Mat3b shown = to_mat(frame->frame.left);
    cv::circle(shown, deepest, 5, {0, 0, 255}, 2);
    cv::circle(shown, cv::Point(int(left_centre->x()), int(left_centre->y())), 5, {255, 0, 0}, 2);
    save_picture(ctx, "pick-up", shown);
  }
  const Eigen::Vector2d right_px(deepest.x - (left_centre->x() - right_centre->x()), deepest.y);
  Eigen::Vector3d heap;
  if (auto stereo = vision::triangulate(frame->cameras, left_px, right_px);
      stereo && stereo->point_m.z() > top_z - 0.02) {
    heap = stereo->point_m;
  } else {
    auto on_table = vision::table_point(frame->cameras.left, left_px, calibration_.table);
    if (!on_table) return on_table.error();
    heap = *on_table;
  }
  return HeapSighting{heap, frame->cameras.left.ray(left_px)};
}

bool GarmentRunSteps::heap_reachable(const vision::PinholeCamera& camera,
                                     const Eigen::Vector2d& px) const {
  const auto on_table = vision::table_point(camera, px, calibration_.table);
  if (!on_table) return false;
  const Eigen::Vector3d grasp(on_table->x(), on_table->y(), robot_.table_top_z_m() + 0.005);
  for (const double yaw_rad : kTableGraspYaws_rad) {
    for (const hw::Side side : {hw::Side::left, hw::Side::right}) {
      if (reaches_grasp_and_approach(robot_, robot_side(side),
                                     robot::grasp_pose_from_above(grasp, yaw_rad),
                                     kPreGraspHeight_m)) {
        return true;
      }
    }
  }
  return false;
}

Result<StepReport> GarmentRunSteps::pick_up(StepContext& ctx) {
  if (!estimator_) return Error{"pick up: begin() did not run"};
  if (auto s = park(ctx); !s) return Error{cat("pick up: ", s.error().message)};
  // To the table (where the base starts), the arms parked.
  if (auto s = drive_base(0.0, 0.0, ctx); !s) return Error{cat("pick up: ", s.error().message)};
  for (hw::Side side : {hw::Side::left, hw::Side::right}) {
    if (auto s = open_gripper(side, ctx); !s) return Error{cat("pick up: ", s.error().message)};
  }
  const double top_z = robot_.table_top_z_m();
  // The stereo point of the heap's deepest pixel is uncertain along that pixel's ray (the
  // silhouettes' disparity is a few pixels off: ~5 cm at this range), so a closing on nothing
  // is followed by grasps further down the ray, as a robot feeling for the cloth would.
  auto sighting = heap_point(ctx);
  if (!sighting) return Error{cat("pick up: ", sighting.error().message)};
  const Eigen::Vector3d heap = sighting->point_m;
  std::vector<Eigen::Vector3d> tries = {
      {heap.x(), heap.y(), std::max(top_z + 0.005, heap.z() - 0.03)}};
  for (double height_m : {0.10, 0.075, 0.05, 0.03, 0.015}) {
    const vision::Ray& ray = sighting->ray;
    const double z = top_z + height_m;
    if (z >= tries.front().z() + 0.03 || ray.direction.z() > -1e-3) continue;
    // The cloth's surface where the ray is 2 cm above this height; the jaws 2 cm into it.
    const double t = (z + 0.02 - ray.origin.z()) / ray.direction.z();
    const Eigen::Vector3d on_ray = ray.origin + t * ray.direction;
    tries.push_back({on_ray.x(), on_ray.y(), std::max(top_z + 0.005, z)});
  }
  std::optional<hw::Side> holding_side;
  Eigen::Vector3d grasp = tries.front();
  // The arm on the heap's side first. Near the table's centre line its wrist can meet the parked
  // other arm's (the e2e seed 63 heap at y = −0.009 m: 2.9 cm into it), so the other arm is tried
  // before the attempt is given up.
  const hw::Side nearer = heap.y() >= 0 ? hw::Side::left : hw::Side::right;
  for (size_t attempt = 0; attempt < tries.size() && !holding_side; ++attempt) {
    grasp = tries[attempt];
    Eigen::Isometry3d above =
        robot::grasp_pose_from_above(grasp + Eigen::Vector3d(0, 0, kPreGraspHeight_m), 0.0);
    Eigen::Isometry3d at = robot::grasp_pose_from_above(grasp, 0.0);
    std::optional<hw::Side> chosen;
    std::optional<Error> why_not;
    // The jaws closed along the table's depth first, then the wrist turned (kTableGraspYaws_rad).
    for (const double yaw_rad : kTableGraspYaws_rad) {
      for (const hw::Side candidate : {nearer, other(nearer)}) {
        const Eigen::Isometry3d turned_above =
            robot::grasp_pose_from_above(grasp + Eigen::Vector3d(0, 0, kPreGraspHeight_m), yaw_rad);
        const Eigen::Isometry3d turned_at = robot::grasp_pose_from_above(grasp, yaw_rad);
        auto q = reach(candidate, turned_above, "pick up (above the heap)");
        if (q) q = reach(candidate, turned_at, "pick up (grasp)");
        if (q) {
          chosen = candidate;
          above = turned_above;
          at = turned_at;
          break;
        }
        if (!why_not) why_not = q.error();
      }
      if (chosen) break;
    }
    // Both wrists can meet the other, parked arm's over a heap near the centre line (the e2e
    // towel, seed 72: y = −0.027 m): the heap side's arm goes once the other is swung out.
    if (!chosen) {
      if (auto s = swing_other_arm_out(nearer, {above, at}, ctx); !s) {
        ctx.progress(cat("pick up: ", s.error().message));
      } else if (*s) {
        chosen = nearer;
      }
    }
    if (!chosen) {
      if (attempt + 1 < tries.size()) continue;
      return *why_not;
    }
    const hw::Side side = *chosen;
    ctx.progress(cat("pick up: heap at (", grasp.x(), ", ", grasp.y(), ", ", grasp.z(), "), the ",
                     name_of(side), " arm grasps from above (attempt ", attempt + 1, " of ",
                     tries.size(), ")"));
    if (auto s = move_to(side, above, kCarrySpeed_rad_s, "pick up (above the heap)", ctx); !s)
      return s.error();
    if (auto s = move_to(side, at, kApproachSpeed_rad_s, "pick up (grasp)", ctx); !s)
      return s.error();
    bool holding = false;
    if (auto s = close_gripper(side, holding, ctx); !s)
      return Error{cat("pick up: ", s.error().message)};
    if (holding) {
      holding_side = side;
      break;
    }
    if (auto s = open_gripper(side, ctx); !s) return Error{cat("pick up: ", s.error().message)};
    if (auto s = move_to(side, above, kApproachSpeed_rad_s, "pick up (back off)", ctx); !s)
      return s.error();
    if (ctx.stop_requested()) return Error{"pick up: stopped"};
  }
  if (!holding_side) {
    return Error{cat("pick up: the gripper closed on nothing (", tries.size(), " attempts)")};
  }
  const hw::Side side = *holding_side;
  holder_ = side;
  if (auto s = lift_from_table(side, grasp, "pick up (lift)", ctx); !s) return s.error();
  // Back off the table so that the garment hangs clear of it, in front of the robot, dragged
  // off the table's edge on the way.
  garment_on_table_ = false;
  if (auto s = drive_base(config_.hang.base_travel_m, robot_.base_lateral_m, ctx); !s)
    return Error{cat("pick up (backing off the table): ", s.error().message)};
  if (auto s = point_head(in_world(config_.hang.look_at_m), ctx); !s)
    return Error{cat("pick up: ", s.error().message)};
  if (auto s = move_to(side, hang_pose(side), kCarrySpeed_rad_s, "pick up (to the hang)", ctx); !s)
    return s.error();
  if (auto s = shake_hang(side, ctx); !s) return Error{cat("pick up: ", s.error().message)};
  height_pending_ = true;
  StepReport report;
  report.summary = cat("picked up with the ", name_of(side), " gripper, hanging at the hang pose");
  report.observation = {{"kind", "pick_up"},
                        {"gripper", name_of(side)},
                        {"heap_m", vec(heap)},
                        {"grasp_m", vec(grasp)}};
  return report;
}

Status GarmentRunSteps::lift_from_table(hw::Side side, const Eigen::Vector3d& grasp_m,
                                        const char* what, StepContext& ctx) {
  // As high above the grasp as the arm reaches there (a far one allows less): the rest of the
  // garment is dragged off the table as the base backs off.
  Result<robot::ArmJoints> lift_q = Error{"no lift tried"};
  for (double lift_z : kLiftZ_m) {
    lift_q =
        reach(side, robot::grasp_pose_from_above({grasp_m.x(), grasp_m.y(), lift_z}, 0.0), what);
    if (lift_q) break;
  }
  if (!lift_q) return lift_q.error();
  if (auto s = move_arm(side, *lift_q, kCarrySpeed_rad_s, ctx); !s)
    return Error{cat(what, ": ", s.error().message)};
  return {};
}

Status GarmentRunSteps::grasp_hang_point(hw::Side free, HangPoint target, StepContext& ctx) {
  const hw::Side holder = other(free);
  const char* what = point_name(target);
  std::string last_refusal;
  // A point too far for the free arm, or behind the holder: the holder brings the hang nearer
  // or forward before the next attempt (hang_assist.hpp).
  int assist = 0;
  const auto bring_nearer = [&](const Eigen::Vector3d& low) {
    const auto at = hang_assist_point(robot_, robot_side(free), config_.hang.point_m, low, assist);
    if (!at) return;
    ++assist;
    const Eigen::Isometry3d nearer = robot::grasp_pose_sideways(*at, robot_side(holder));
    if (auto s = move_to(holder, nearer, kApproachSpeed_rad_s,
                         cat(what, " (the hang nearer the free arm)").c_str(), ctx);
        !s) {
      ctx.progress(s.error().message);
    }
  };
  for (int attempt = 0; attempt < kLowestPointAttempts; ++attempt) {
    auto frame = still_frame(ctx);
    if (!frame) return frame.error();
    auto low = hang_point(*frame, target);
    if (!low) return low.error();
    ctx.progress(
        cat(what, " at (", low->x(), ", ", low->y(), ", ", low->z(), ") by ", last_lowest_));
    // Behind the point along the approach; nearer when the arm cannot get that far back (a low
    // point close to the robot); approaching from above-behind when a point is too low for a
    // level approach (a long hang's lowest point).
    Eigen::Isometry3d pose = robot::grasp_pose_sideways(*low, robot_side(free));
    double pitch_rad = 0;
    Result<robot::ArmJoints> back_q = Error{"no back-off tried"};
    for (double pitch : kLowestPointPitches_rad) {
      pose = robot::grasp_pose_sideways(*low, robot_side(free), pitch);
      for (double back_off_m : {kBackOff_m, 0.08, 0.04}) {
        Eigen::Isometry3d back = pose;
        back.translation() -= back_off_m * pose.linear().col(2);
        back_q = reach(free, back, cat(what, " (behind it)").c_str());
        if (back_q) break;
      }
      if (back_q) {
        pitch_rad = pitch;
        break;
      }
    }
    if (!back_q) {
      // A crumpled garment may not have unfolded yet (its lowest point is then high and close
      // to the holder): the next attempt looks again once it has settled further. A point too
      // far for the free arm is brought nearer by the holder.
      last_refusal = back_q.error().message;
      ctx.progress(cat(last_refusal, " (attempt ", attempt + 1, ")"));
      if (ctx.stop_requested()) return Error{cat(what, ": stopped")};
      bring_nearer(*low);
      continue;
    }
    if (auto s = move_arm(free, *back_q, kCarrySpeed_rad_s, ctx); !s) {
      return Error{cat(what, " (behind it): ", s.error().message)};
    }
    // The cloth swings as the gripper comes near: the lowest point again before the last
    // approach, as the world's own sequence does.
    auto again = settled_frame(ctx, std::max(3, config_.settle_frames / 2));
    if (!again) return again.error();
    auto low_again = hang_point(*again, target);
    if (!low_again) return low_again.error();
    // The jaws close over the 5 cm behind the finger tips: the point goes 2 cm between them.
    // The point may have moved out of this approach's reach: the steeper ones are tried too.
    Result<robot::ArmJoints> grasp_q = Error{"no grasp tried"};
    for (double pitch : kLowestPointPitches_rad) {
      if (pitch < pitch_rad) continue;
      pose = robot::grasp_pose_sideways(*low_again + Eigen::Vector3d(0, 0, 0.005), robot_side(free),
                                        pitch);
      pose.translation() += kIntoJaws_m * pose.linear().col(2);
      grasp_q = reach(free, pose, cat(what, " (grasp)").c_str());
      if (grasp_q) break;
    }
    if (!grasp_q) {
      last_refusal = grasp_q.error().message;
      ctx.progress(cat(last_refusal, " (attempt ", attempt + 1, ")"));
      if (ctx.stop_requested()) return Error{cat(what, ": stopped")};
      bring_nearer(*low_again);
      continue;
    }
    if (auto s = move_arm(free, *grasp_q, kApproachSpeed_rad_s, ctx); !s)
      return Error{cat(what, " (grasp): ", s.error().message)};
    bool holding = false;
    if (auto s = close_gripper(free, holding, ctx); !s) return s;
    if (holding) {
      ctx.progress(
          cat(what, ": the ", name_of(free), " gripper holds it (attempt ", attempt + 1, ")"));
      if (!last_lowest_view_.empty()) {
        save_picture(ctx,
                     target == HangPoint::lowest_point
                         ? cat("lowest-point-", ++lowest_points_caught_)
                         : std::string("below-holder-point"),
                     last_lowest_view_);
      }
      return {};
    }
    if (auto s = open_gripper(free, ctx); !s) return s;
    // Back to where the approach started (reached once already, so reachable).
    if (auto s = move_arm(free, *back_q, kApproachSpeed_rad_s, ctx); !s)
      return Error{cat(what, " (back off): ", s.error().message)};
    if (ctx.stop_requested()) return Error{cat(what, ": stopped")};
  }
  if (!last_refusal.empty()) {
    return Error{cat(last_refusal, " (", kLowestPointAttempts, " attempts)")};
  }
  return Error{cat(what, ": the ", name_of(free), " gripper closed on nothing (",
                   kLowestPointAttempts, " attempts)")};
}

Result<StepReport> GarmentRunSteps::lowest_point_regrasp(StepContext& ctx, int index) {
  if (!holder_) return Error{"lowest-point regrasp: nothing is held"};
  StepReport report;
  nlohmann::json observations = nlohmann::json::array();
  if (height_pending_) {
    auto height = observe_pending_height(ctx);
    if (!height)
      return Error{cat("lowest-point regrasp ", index + 1, ": ", height.error().message)};
    observations.push_back(*height);
  }
  if (ctx.stop_requested()) return Error{"lowest-point regrasp: stopped"};
  const hw::Side holder = *holder_, free = other(holder);
  if (auto s = grasp_hang_point(free, HangPoint::lowest_point, ctx); !s) {
    return Error{cat("lowest-point regrasp ", index + 1, ": ", s.error().message)};
  }
  if (auto s = open_gripper(holder, ctx); !s) return s.error();
  holder_ = free;
  if (auto s = estimator_->lowest_point_regrasp(); !s) return s.error();
  snapshot_belief();
  if (auto s = move_arm(holder, park_q(holder), kCarrySpeed_rad_s, ctx); !s)
    return Error{
        cat("lowest-point regrasp: parking the ", name_of(holder), " arm: ", s.error().message)};
  if (auto s = move_to(free, hang_pose(free), kCarrySpeed_rad_s,
                       "lowest-point regrasp (to the hang)", ctx);
      !s)
    return s.error();
  if (auto s = shake_hang(free, ctx); !s)
    return Error{cat("lowest-point regrasp ", index + 1, ": ", s.error().message)};
  height_pending_ = true;
  report.summary = cat("lowest point regrasped: the ", name_of(free), " gripper holds");
  observations.push_back({{"kind", "lowest_point_regrasp"}, {"holding", name_of(free)}});
  report.observation = observations;
  report.belief = belief(5);
  save_belief_picture(ctx, cat("after lowest-point regrasp ", index));
  // The regrasps decide the article; the grasp state is the two-point view's to decide.
  const auto marginal = estimator_->belief().article_marginal();
  report.confident = !marginal.empty() && *std::max_element(marginal.begin(), marginal.end()) >=
                                              config_.identify_min_probability;
  return report;
}

Result<StepReport> GarmentRunSteps::measure_height(StepContext& ctx) {
  if (!holder_) return Error{"measure height: nothing is held"};
  auto height = observe_pending_height(ctx);
  if (!height) return Error{cat("measure height: ", height.error().message)};
  StepReport report;
  report.summary = cat("height ", (*height)["height_m"].get<double>(), " m");
  report.observation = *height;
  report.belief = belief(5);
  save_belief_picture(ctx, "after the height");
  return report;
}

Result<GarmentRunSteps::ViewDone> GarmentRunSteps::spread_and_view(double half_m,
                                                                   const std::string& name,
                                                                   StepContext& ctx) {
  // Spread across the camera's line of sight, the left gripper on the image's left.
  auto first = settled_frame(ctx, 1);
  if (!first) return first.error();
  const Eigen::Vector3d eye = first->cameras.left.centre_m();
  const Eigen::Vector2d sight = in_world(config_.hang.point_m).head<2>() - eye.head<2>();
  if (sight.norm() > 1e-6) spread_axis_ = Eigen::Vector2d(-sight.y(), sight.x()).normalized();
  if (auto s = point_head(in_world(config_.hang.view_look_at_m), ctx); !s) {
    return Error{cat(name, ": ", s.error().message)};
  }
  for (double fraction : {0.3, 1.0}) {
    // The base does not travel vertically: the heights are the same in both frames.
    const double z_m =
        config_.hang.point_m.z() + fraction * (config_.hang.view_z_m - config_.hang.point_m.z());
    auto left_q =
        reach(hw::Side::left, hang_pose(hw::Side::left, half_m * fraction, z_m), "spread");
    auto right_q = left_q ? reach(hw::Side::right,
                                  hang_pose(hw::Side::right, -half_m * fraction, z_m), "spread")
                          : left_q;
    // The first pose is a waypoint only: with the grippers 9 cm apart a wrist can meet the other
    // forearm there (the world's infant pants, seed 14), and the spread goes straight on.
    if (!right_q && fraction < 1) {
      ctx.progress(cat("spread: skipping the first waypoint: ", right_q.error().message));
      continue;
    }
    if (!right_q) return right_q.error();
    if (auto s = move_arms(*left_q, *right_q,
                           fraction < 1 ? kCarrySpeed_rad_s : kApproachSpeed_rad_s, ctx);
        !s)
      return Error{cat("spread: ", s.error().message)};
  }
  auto frame = still_frame(ctx);
  if (!frame) return frame.error();
  if (auto s =
          check_holding({hw::Side::left, hw::Side::right}, cat("after the ", name, "'s spread"));
      !s) {
    return s.error();
  }
  auto left_tool = measured_tool(hw::Side::left);
  if (!left_tool) return left_tool.error();
  auto right_tool = measured_tool(hw::Side::right);
  if (!right_tool) return right_tool.error();
  // Every live state is simulated on the pool (minutes when cold): the workers' progress calls
  // keep the run thread's watchdog heartbeat alive (Heartbeat is an atomic) and report tenths.
  std::mutex progress_mutex;
  size_t reported_tenths = 0;
  estimator_->set_progress([&](size_t done, size_t total) {
    ctx.check_in();
    const size_t tenths = total ? 10 * done / total : 10;
    std::lock_guard lock(progress_mutex);
    if (tenths > reported_tenths) {
      reported_tenths = tenths;
      ctx.progress(cat(name, ": ", done, "/", total, " states simulated and scored"));
    }
  });
  auto stats = estimator_->observe_two_gripper_view(frame->cameras.left, to_mat(frame->frame.left),
                                                    *left_tool, *right_tool);
  estimator_->set_progress({});
  snapshot_belief();
  if (!stats) return Error{cat(name, ": ", stats.error().message)};
  // The view as the estimator saw it, with the predicted contour of the state the run acts on
  // (the paper's Figs. 5–6), for the run's pictures.
  ViewDone done;
  done.stats = *stats;
  std::string picture;
  if (const auto& view = estimator_->last_view()) {
    const auto best = estimator_->belief().map_of_likeliest_article();
    const auto predicted =
        estimate::cached_state_contour(candidates_.at(static_cast<size_t>(best.article)),
                                       best.grasp, *view, estimator_->cache(), parameters_);
    std::string file = name;
    std::replace(file.begin(), file.end(), ' ', '-');
    picture =
        save_picture(ctx, file,
                     estimate::draw_view_alignment(to_mat(frame->frame.left), view->observed_px,
                                                   predicted ? *predicted : vision::Contour{},
                                                   parameters_.feature_weights));
  }
  done.observation = {{"separation_m", stats->separation_m},
                      {"states", stats->states},
                      {"pairs", stats->pairs},
                      {"simulated", stats->simulated},
                      {"infeasible", stats->infeasible},
                      {"solver_failures", stats->solver_failures},
                      {"contour_failures", stats->contour_failures},
                      {"frame", frame->frame.sequence}};
  if (!picture.empty()) done.observation["picture"] = picture;
  return done;
}

double GarmentRunSteps::view_separation_m() const {
  // Without a height (none was read) the narrowest: the cloth between the two ends is at least
  // that long for every garment the view is configured for.
  return last_height_m_ ? config_.hang.view_sep.at_height_m(*last_height_m_)
                        : config_.hang.view_sep.min_m;
}

std::vector<double> GarmentRunSteps::lay_down_separations(double held_m) const {
  std::vector<double> separations{held_m};
  if (config_.hang.lay_down_sep_m < held_m - 0.01)
    separations.push_back(config_.hang.lay_down_sep_m);
  return separations;
}

Result<nlohmann::json> GarmentRunSteps::lowest_pair_view(StepContext& ctx) {
  const hw::Side holder = *holder_, free = other(holder);
  if (auto s = grasp_hang_point(free, HangPoint::lowest_point, ctx); !s) {
    return Error{cat("lowest-pair view: ", s.error().message)};
  }
  if (auto s = estimator_->second_grasp(estimator_side(holder)); !s) return s.error();
  snapshot_belief();
  auto viewed = spread_and_view(view_separation_m() / 2, "lowest-pair view", ctx);
  if (!viewed) return viewed.error();
  save_belief_picture(ctx, "after the lowest-pair view");
  // The left gripper keeps its end, whichever it is (the below-holder pair is laid with the
  // holder on the left, see two_point_view); the right one lets go and parks.
  if (auto s = open_gripper(hw::Side::right, ctx); !s) return s.error();
  holder_ = hw::Side::left;
  if (auto s = estimator_->release(estimate::Gripper::right); !s) return s.error();
  snapshot_belief();
  if (auto s = move_arm(hw::Side::right, park_q(hw::Side::right), kCarrySpeed_rad_s, ctx); !s)
    return Error{cat("lowest-pair view: parking the right arm: ", s.error().message)};
  if (auto s = point_head(in_world(config_.hang.look_at_m), ctx); !s)
    return Error{cat("lowest-pair view: ", s.error().message)};
  if (auto s = move_to(hw::Side::left, hang_pose(hw::Side::left), kCarrySpeed_rad_s,
                       "lowest-pair view (to the hang)", ctx);
      !s)
    return s.error();
  height_pending_ = true;
  auto height = observe_pending_height(ctx);
  if (!height) return Error{cat("lowest-pair view: ", height.error().message)};
  save_belief_picture(ctx, "after letting the right gripper go");
  viewed->observation["height"] = *height;
  return viewed->observation;
}

Result<StepReport> GarmentRunSteps::two_point_view(StepContext& ctx) {
  if (!holder_) return Error{"two-point view: nothing is held"};
  const auto observe_height = [&]() -> Status {
    if (!height_pending_) return {};
    if (auto height = observe_pending_height(ctx); !height) {
      return Error{cat("two-point view: ", height.error().message)};
    }
    return {};
  };
  if (auto s = observe_height(); !s) return s.error();
  const HangPoint second = config_.hang.second_grasp;
  // A below-holder pair is laid by the side drag with the left gripper nearer the robot, and the
  // rest of the garment lies beyond the point below the holder: taken by the right gripper, that
  // is over the table's far side; taken by the left one, it hung over the near edge and slid off
  // (tests/plan/side_drag_world_test.cpp). After the lowest-pair view the left gripper keeps its
  // end; without it, a right-hand holder first makes one more lowest-point regrasp, which hands
  // the garment to the left gripper.
  nlohmann::json handed_over, pair_view;
  if (second == HangPoint::below_holder && config_.hang.lowest_pair_view) {
    auto viewed = lowest_pair_view(ctx);
    if (!viewed) return viewed.error();
    pair_view = *viewed;
  } else if (second == HangPoint::below_holder && *holder_ == hw::Side::right) {
    ctx.progress("two-point view: one more lowest-point regrasp, to hold the garment on the left");
    auto regrasp = lowest_point_regrasp(ctx, lowest_points_caught_);
    if (!regrasp) return Error{cat("two-point view: ", regrasp.error().message)};
    handed_over = regrasp->observation;
    if (auto s = observe_height(); !s) return s.error();
  }
  const hw::Side holder = *holder_, free = other(holder);
  if (auto s = grasp_hang_point(free, second, ctx); !s) {
    return Error{cat("two-point view: ", s.error().message)};
  }
  if (auto s = second == HangPoint::lowest_point
                   ? estimator_->second_grasp(estimator_side(holder))
                   : estimator_->second_grasp_below(
                         estimator_side(holder),
                         estimate::BelowHolderGrasp{.depth_m = config_.hang.second_grasp_depth_m});
      !s)
    return s.error();
  snapshot_belief();
  // The cloth between a below-holder pair is about the grasp depth long (at least that: no path
  // is shorter than the straight line): spread no wider than 0.9 of it.
  const double half_m =
      (second == HangPoint::lowest_point
           ? view_separation_m()
           : std::min(view_separation_m(), 0.9 * config_.hang.second_grasp_depth_m)) /
      2;
  auto viewed = spread_and_view(half_m, "two-point view", ctx);
  if (!viewed) return viewed.error();
  const estimate::ContourUpdateStats& stats = viewed->stats;
  StepReport report;
  report.summary = cat("two-point view at ", std::round(stats.separation_m * 100) / 100,
                       " m: ", stats.states, " states scored, ", stats.simulated, " simulated",
                       pair_view.is_null() ? "" : " (after the lowest-pair view)");
  report.observation = viewed->observation;
  report.observation["kind"] = "two_point_view";
  report.observation["second_grasp"] = to_string(second);
  report.observation["handed_over"] = handed_over;
  if (!pair_view.is_null()) report.observation["lowest_pair_view"] = pair_view;
  report.belief = belief(5);
  save_belief_picture(ctx, "after the two-point view");
  return report;
}

nlohmann::json GarmentRunSteps::map_summary() const {
  const auto best = estimator_->belief().map_of_likeliest_article();
  return {{"article", candidates_.at(static_cast<size_t>(best.article)).id},
          {"probability", best.probability},
          {"left_vertex", best.grasp.first_vertex},
          {"right_vertex", best.grasp.second_vertex}};
}

Result<StepReport> GarmentRunSteps::identify(StepContext&) {
  if (!estimator_) return Error{"identify: begin() did not run"};
  nlohmann::json best = map_summary();
  const auto marginal = estimator_->belief().article_marginal();
  const double article_p =
      marginal.at(static_cast<size_t>(estimator_->belief().map_of_likeliest_article().article));
  best["article_probability"] = article_p;
  StepReport report;
  report.confident = article_p >= config_.identify_min_probability;
  report.summary = cat("identified ", best["article"].get<std::string>(),
                       " with p = ", std::round(article_p * 1000) / 1000, " (grasp state (",
                       best["left_vertex"].get<int>(), ", ", best["right_vertex"].get<int>(),
                       ") p = ", std::round(best["probability"].get<double>() * 1000) / 1000, ")",
                       report.confident ? "" : ": below the threshold, not sure");
  report.observation = {
      {"kind", "identify"}, {"map", best}, {"min_probability", config_.identify_min_probability}};
  report.belief = belief(5);
  return report;
}

Result<StepReport> GarmentRunSteps::plan(StepContext& ctx) {
  if (!estimator_) return Error{"plan: begin() did not run"};
  const estimate::Belief& belief_now = estimator_->belief();
  if (belief_now.phase() != estimate::GraspPhase::two_grippers) {
    return Error{"plan: the garment is not held by both grippers"};
  }
  const auto best = belief_now.map_of_likeliest_article();
  const estimate::CandidateArticle& article = candidates_.at(static_cast<size_t>(best.article));
  ctx.progress(cat("plan: ", article.id, " held by vertices (", best.grasp.first_vertex, ", ",
                   best.grasp.second_vertex, "); its pair table from ", config_.tables_dir));
  ctx.check_in();
  auto planning = prepare_article_planning(
      article, robot_, planner_config_, config_.tables_dir, ctx.solver_pool(),
      [&](size_t done, size_t total) {
        ctx.check_in();
        ctx.progress(cat("plan: pair table of ", article.id, ": ", done, "/", total, " pairs"));
      });
  if (!planning) return Error{cat("plan: ", planning.error().message)};
  planning_ = std::move(*planning);
  plan::GraspState start{best.grasp.first_vertex, best.grasp.second_vertex};
  // The start spread taut, at the pair table's clip 0.95·σ·D (the lay-down's first move spreads
  // the grippers so) or backed off from where the real cloth went taut before that
  // (spread_until_taut: a wrong state's taut hang can be wider than the pair held), or, when the
  // arms cannot lay it down so, as it was held for the two-point view, or else
  // hang.lay_down_sep_m apart (the view can be wider than the side drag lays): its hang
  // simulated at that separation (plan::RegraspPlanner::use_held_hang).
  auto left_tool = measured_tool(hw::Side::left);
  if (!left_tool) return left_tool.error();
  auto right_tool = measured_tool(hw::Side::right);
  if (!right_tool) return right_tool.error();
  const double held_separation_m =
      (left_tool->translation() - right_tool->translation()).head<2>().norm();
  nlohmann::json taut_record;
  if (article.model) {
    // The pair table's clip, 0.95·σ·D (sim/tables.hpp).
    const auto table_taut_m = [&](plan::GraspState g) {
      return 0.95 * article.model->sigma() * planning_->geodesic_m(g.left, g.right);
    };
    const double planned_taut_m = table_taut_m(start);
    double taut_separation_m = planned_taut_m;
    auto spread = spread_until_taut(planned_taut_m, ctx);
    if (!spread) return Error{cat("plan: ", spread.error().message)};
    if (spread->taut) {
      ctx.progress(cat("plan: the cloth went taut ", std::round(spread->felt_m * 100) / 100,
                       " m apart (pull ", std::round(spread->pull_n * 10) / 10, " N, ",
                       std::round(spread->start_pull_n * 10) / 10, " N before), short of (",
                       start.left, ", ", start.right, ")'s taut hang ",
                       std::round(planned_taut_m * 100) / 100, " m apart; held ",
                       std::round(spread->separation_m * 100) / 100, " m apart"));
      // The cloth between the held points is about as long as that: the likeliest state of
      // this article that agrees (estimate/taut_separation.hpp).
      const estimate::StateProbability agreeing = estimate::likeliest_state_given_taut(
          belief_now, best.article, [&](int i, int j) { return planning_->geodesic_m(i, j); },
          spread->felt_m, config_.hang.taut_step_m);
      if (agreeing.grasp != best.grasp) {
        start = {agreeing.grasp.first_vertex, agreeing.grasp.second_vertex};
        ctx.progress(cat(
            "plan: taut ", std::round(spread->felt_m * 100) / 100,
            " m apart, the cloth between the grippers is that of (", start.left, ", ", start.right,
            "): ", std::round(planning_->geodesic_m(start.left, start.right) * 100) / 100,
            " m (p = ", agreeing.probability, ")"));
      }
      taut_separation_m = std::min(table_taut_m(start), spread->separation_m);
    }
    taut_record = {{"up_to_m", std::round(planned_taut_m * 1e4) / 1e4},
                   {"taut", spread->taut},
                   {"pull_n", std::round(spread->pull_n * 1e3) / 1e3},
                   {"start_pull_n", std::round(spread->start_pull_n * 1e3) / 1e3},
                   {"reach_limited", spread->reach_limited},
                   {"held_m", std::round(spread->separation_m * 1e4) / 1e4}};
    if (spread->taut) {
      taut_record["felt_m"] = std::round(spread->felt_m * 1e4) / 1e4;
      taut_record["state"] = {start.left, start.right};
    }
    sim::IpmSolver solver(*article.model);
    std::vector<double> separations = lay_down_separations(held_separation_m);
    separations.insert(separations.begin(), taut_separation_m);
    for (const double separation_m : separations) {
      sim::PairRecord held = sim::simulate_pair(solver, start.left, start.right, separation_m);
      if (held.status != sim::SolveStatus::optimal) {
        ctx.progress(cat("plan: the start's hang ", separation_m,
                         " m apart: ", sim::to_string(held.status)));
        continue;
      }
      if (auto s = planning_->planner->use_held_hang(std::move(held)); !s) return s.error();
      const bool layable = planning_->planner->lay_down_motion(start).ok();
      ctx.progress(cat("plan: the start's hang simulated ", std::round(separation_m * 100) / 100,
                       " m apart",
                       separation_m == taut_separation_m   ? " (taut)"
                       : separation_m == held_separation_m ? " (as held)"
                                                           : " (hang.lay_down_sep_m)",
                       layable ? "" : ": the arms cannot lay it down so"));
      if (layable) break;
    }
  }
  plan::PlanOutcome outcome = planning_->planner->plan(start, planning_->garment->desired);
  if (!outcome.ok()) {
    return Error{cat("plan: no reachable plan for ", article.id, " (",
                     plan::to_string(outcome.reason), "): ", outcome.explanation)};
  }
  plan_ = *outcome.plan;
  goal_retakes_ = 0;
  nlohmann::json summary = plan_to_json(*planning_, start, *plan_);
  summary["states_expanded"] = outcome.states_expanded;
  summary["searches"] = outcome.searches;
  if (!taut_record.is_null()) summary["taut_spread"] = taut_record;
  {
    std::lock_guard lock(mutex_);
    plan_snapshot_ = summary;
  }
  StepReport report;
  report.summary = cat(
      "plan for ", article.id, ": ", plan_->steps.size(), " regrasp",
      plan_->steps.size() == 1 ? "" : "s", " to ", summary["desired"][0].get<std::string>(), " + ",
      summary["desired"][1].get<std::string>(), " (", outcome.states_expanded, " states expanded)");
  report.observation = summary;
  return report;
}

nlohmann::json GarmentRunSteps::plan_summary() const {
  std::lock_guard lock(mutex_);
  return plan_snapshot_;
}

robot::ArmJoints GarmentRunSteps::park_q(hw::Side side) const {
  const auto& park = config_.park_rad[static_cast<int>(side)];
  robot::ArmJoints q;
  for (int j = 0; j < robot::kArmDof; ++j) q[j] = park[static_cast<size_t>(j)];
  return q;
}

robot::ArmJoints GarmentRunSteps::swung_out_park_q(hw::Side side) const {
  robot::ArmJoints q = park_q(side);
  // The shoulder pan turns the arm outwards: +q for the left arm, −q for the right one.
  const robot::Joint& pan = robot_.arm(robot_side(side)).joints[0];
  q[0] = std::clamp(q[0] + (side == hw::Side::left ? kSwingOut_rad : -kSwingOut_rad), pan.lower_rad,
                    pan.upper_rad);
  return q;
}

Result<bool> GarmentRunSteps::swing_other_arm_out(hw::Side side,
                                                  std::initializer_list<Eigen::Isometry3d> targets,
                                                  StepContext& ctx) {
  const hw::Side swung = other(side);
  const robot::ArmJoints out_q = swung_out_park_q(swung);
  for (const Eigen::Isometry3d& target : targets) {
    if (!robot::check_reach(robot_, robot_side(side), target, &out_q).reachable) return false;
  }
  ctx.progress(cat("the ", name_of(swung), " arm swings out of the ", name_of(side), " arm's way"));
  if (auto s = move_arm(swung, out_q, kCarrySpeed_rad_s, ctx); !s) return s.error();
  return true;
}

void GarmentRunSteps::save_belief_picture(StepContext& ctx, const std::string& after) {
  const estimate::Belief& now = estimator_->belief();
  const auto best = now.map_of_likeliest_article();
  const auto& article = candidates_.at(static_cast<size_t>(best.article));
  const double p = now.article_marginal().at(static_cast<size_t>(best.article));
  save_picture(
      ctx, cat("held-probability-", ++belief_pictures_),
      estimate::draw_held_probability(
          now, article, best.article,
          cat("P(held | ", article.id, ", p = ", std::round(p * 1000) / 1000, ") ", after)));
}

Status GarmentRunSteps::park(StepContext& ctx) {
  // Continuous joints (forearm and wrist roll) park at the whole turn of their park angle
  // nearest where they are: every move turns them the short way (move_arms), so over a run they
  // can wind up, and three turns unwound at the park's 0.5 rad/s would take 38 s, past park_ms.
  std::array<std::array<double, 7>, 2> park_rad = config_.park_rad;
  for (hw::Side side : {hw::Side::left, hw::Side::right}) {
    auto now = measured_joints(side);
    if (!now) return now.error();
    const robot::ArmJoints q = robot_.nearest_turn(robot_side(side), park_q(side), *now);
    for (int j = 0; j < robot::kArmDof; ++j) park_rad[size_t(side)][size_t(j)] = q[j];
  }
  return rig_.park(park_rad, config_.park_timeout_ms, [&] { ctx.check_in(); });
}

void GarmentRunSteps::snapshot_belief() {
  nlohmann::json snapshot = nullptr;
  if (estimator_) {
    const estimate::Belief& b = estimator_->belief();
    snapshot = nlohmann::json::object();
    snapshot["phase"] =
        b.phase() == estimate::GraspPhase::one_gripper ? "one_gripper" : "two_grippers";
    snapshot["entropy_nats"] = b.entropy_nats();
    nlohmann::json articles = nlohmann::json::object();
    const auto marginal = b.article_marginal();
    for (size_t a = 0; a < marginal.size() && a < candidates_.size(); ++a) {
      articles[candidates_[a].id] = marginal[a];
    }
    snapshot["articles"] = articles;
    nlohmann::json top = nlohmann::json::array();
    for (const auto& s : b.top_k(20)) {
      top.push_back({{"article", candidates_.at(static_cast<size_t>(s.article)).id},
                     {"probability", s.probability},
                     {"first_vertex", s.grasp.first_vertex},
                     {"second_vertex", s.grasp.second_vertex}});
    }
    snapshot["top"] = top;
  }
  std::lock_guard lock(mutex_);
  belief_snapshot_ = std::move(snapshot);
}

nlohmann::json GarmentRunSteps::belief(int top) const {
  std::lock_guard lock(mutex_);
  if (belief_snapshot_.is_null()) return nullptr;
  nlohmann::json out = belief_snapshot_;
  auto& states = out["top"];
  if (static_cast<int>(states.size()) > std::max(top, 0)) {
    states.erase(states.begin() + std::max(top, 0), states.end());
  }
  return out;
}

}  // namespace unfurl::daemon
