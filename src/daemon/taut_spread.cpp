// GarmentRunSteps::spread_until_taut: the grippers move apart along the spread axis a step at a
// time while the arms' joint efforts say how hard the cloth between them pulls them together
// (robot/tool_force.hpp). Cloth is all but inextensible: slack, the pull is the hang's weight
// leaning on the grippers (a tenth of a newton for a towel held by two corners at 0.8 of the
// cloth between them); a few percent past taut it is newtons, and past the world's slip force the
// cloth pulls out of a gripper. The pair table's hang of the identified state spreads the
// grippers to 0.95·σ·D of that state's points; when the state is wrong the real pair can be
// nearer — the 2026-12-24 demo's MAP cuff-and-side pair was 0.38 m taut, the held cuff and
// armpit 0.26–0.31 m along the cloth, and the lay-down's first move pulled the cuff out of the
// left gripper. So the spread feels its way there and stops where the cloth goes taut.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "garment_run_support.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/garment_run_steps.hpp"
#include "unfurl/robot/tool_force.hpp"

namespace unfurl::daemon {
namespace {

using namespace run_support;

// Each reading of the pull is the mean of this many effort reports this far apart (the drives
// report at 100 Hz; their current noise is a few hundredths of a newton-metre).
constexpr int kPullSamples = 5;
constexpr auto kPullSamplePeriod = std::chrono::milliseconds(20);

}  // namespace

Result<Eigen::Vector3d> GarmentRunSteps::measured_tool_force_n(hw::Side side) const {
  auto state = rig_.arm(side).joint_states();
  if (!state) return state.error();
  robot::ArmJoints q, efforts;
  for (int j = 0; j < robot::kArmDof; ++j) {
    q[j] = state->joints[static_cast<size_t>(j)].position_rad;
    efforts[j] = state->joints[static_cast<size_t>(j)].effort_nm;
  }
  return robot::tool_force_from_efforts_n(robot_, robot_side(side), q, efforts);
}

Result<double> GarmentRunSteps::measured_pull_n(StepContext& ctx) {
  auto left_tool = measured_tool(hw::Side::left);
  if (!left_tool) return left_tool.error();
  auto right_tool = measured_tool(hw::Side::right);
  if (!right_tool) return right_tool.error();
  Eigen::Vector3d towards_right = right_tool->translation() - left_tool->translation();
  towards_right.z() = 0;
  if (towards_right.norm() < 1e-6)
    return Error{"the grippers are at one place: no pull between them"};
  towards_right.normalize();
  double sum_n = 0;
  for (int k = 0; k < kPullSamples; ++k) {
    if (k > 0) std::this_thread::sleep_for(kPullSamplePeriod);
    ctx.check_in();
    auto left = measured_tool_force_n(hw::Side::left);
    if (!left) return left.error();
    auto right = measured_tool_force_n(hw::Side::right);
    if (!right) return right.error();
    // The cloth pulls each gripper towards the other; both see the same tension.
    sum_n += 0.5 * (left->dot(towards_right) - right->dot(towards_right));
  }
  return sum_n / kPullSamples;
}

Result<GarmentRunSteps::TautSpread> GarmentRunSteps::spread_until_taut(double up_to_m,
                                                                       StepContext& ctx) {
  const HangConfig& hang = config_.hang;
  auto left_tool = measured_tool(hw::Side::left);
  if (!left_tool) return left_tool.error();
  auto right_tool = measured_tool(hw::Side::right);
  if (!right_tool) return right_tool.error();
  const double z_m = 0.5 * (left_tool->translation().z() + right_tool->translation().z());
  TautSpread out;
  out.separation_m = (left_tool->translation() - right_tool->translation()).head<2>().norm();
  const double start_m = out.separation_m;
  // Read once the hang has calmed after the move that brought it here. The pull is counted from
  // this reading: a deep hang leans on grippers close together with its weight — the t-shirt by
  // a hem corner and a cuff 0.30 m apart (0.88 m of cloth between them) pulled 2.2 N there in
  // the 2026-12-24 demo, more than a taut towel's 1 N.
  std::this_thread::sleep_for(std::chrono::milliseconds(hang.taut_settle_ms));
  auto pull = measured_pull_n(ctx);
  if (!pull) return pull.error();
  out.pull_n = out.start_pull_n = *pull;
  const auto taut_now = [&] { return out.pull_n - out.start_pull_n >= hang.taut_pull_n; };
  const auto move_to_separation = [&](double separation_m) -> Status {
    auto both = reach_both(hang_pose(hw::Side::left, separation_m / 2, z_m),
                           hang_pose(hw::Side::right, -separation_m / 2, z_m), "taut spread");
    if (!both) return both.error();
    return move_arms(both->first, both->second, kApproachSpeed_rad_s, ctx);
  };
  while (!taut_now() && out.separation_m + 1e-6 < up_to_m) {
    if (ctx.stop_requested()) return Error{"taut spread: stopped"};
    const double next_m = std::min(up_to_m, out.separation_m + hang.taut_step_m);
    if (auto s = move_to_separation(next_m); !s) {
      // As far as the arms go: a lowest pair's taut hang (a t-shirt's cuff to its hem, 0.86 m)
      // is wider than they spread at the hang.
      if (out.separation_m <= start_m + 1e-6) return Error{cat("taut spread: ", s.error().message)};
      ctx.progress(cat("taut spread: the arms spread no wider than ",
                       std::round(out.separation_m * 100) / 100, " m (", s.error().message, ")"));
      out.reach_limited = true;
      break;
    }
    // The hang swings after each step; the pull is read once it has calmed.
    std::this_thread::sleep_for(std::chrono::milliseconds(hang.taut_settle_ms));
    pull = measured_pull_n(ctx);
    if (!pull) return pull.error();
    out.separation_m = next_m;
    out.pull_n = *pull;
  }
  if (auto s = check_holding({hw::Side::left, hw::Side::right}, "during the taut spread"); !s) {
    return s.error();
  }
  out.taut = taut_now();
  if (out.taut) {
    // Back off: the pull is off the jaws again. More than a step: held one step short the cloth
    // was still all but taut (a centimetre more is newtons), and a gripper lost it in the
    // lay-down's lower in 3 of 6 lay-downs of 2026-12-24's demos.
    out.felt_m = out.separation_m;
    const double back_m = std::max(out.separation_m - hang.taut_backoff_m, 0.5 * out.felt_m);
    if (auto s = move_to_separation(back_m); s) {
      out.separation_m = back_m;
    } else if (back_m < start_m) {
      // Nearer than they started the wrists can collide (the 2026-12-24 demo's lift 0.15 m
      // apart): back to where they started, which they reached.
      ctx.progress(cat("taut spread: backing off to where the spread started, ",
                       std::round(start_m * 100) / 100, " m (", s.error().message, ")"));
      if (auto back = move_to_separation(start_m); !back) {
        return Error{cat("taut spread: backing off: ", back.error().message)};
      }
      out.separation_m = start_m;
    } else {
      return Error{cat("taut spread: backing off: ", s.error().message)};
    }
  }
  return out;
}

}  // namespace unfurl::daemon
