// Numerical inverse kinematics of one arm's tool frame (position and orientation) by damped
// least squares: dq = Jᵀ(JJᵀ + λ²I)⁻¹e with Levenberg-Marquardt damping (λ shrinks after a step
// that lowers the error, grows after one that does not), revolute joints clamped to their limits
// with the clamped joints taken out of the step (an active set), continuous joints wrapped into
// (-pi, pi]. Several deterministic seeds: the caller's guess, the middle of the joint ranges,
// then a fixed pseudo-random sequence, so identical calls give identical answers.
#pragma once

#include <cstdint>
#include <string>

#include "unfurl/core/result.hpp"
#include "unfurl/robot/robot_model.hpp"

namespace unfurl::robot {

struct IkOptions {
  double position_tolerance_m = 1e-4;
  double orientation_tolerance_rad = 1e-3;
  int max_iterations = 150;  // per seed
  int seed_count = 16;       // including the guess and the mid-range configuration
  std::uint64_t seed = 0x5eedu;
  // Weighs orientation against position error in the least-squares objective: 1 rad of
  // orientation error costs as much as this many metres.
  double orientation_weight_m = 0.2;
  bool respect_limits = true;  // false: revolute limits ignored (reach diagnostics)
};

// One descent from one start.
struct IkAttempt {
  ArmJoints q = ArmJoints::Zero();
  double position_error_m = 0;
  double orientation_error_rad = 0;
  bool converged = false;
  int iterations = 0;
};

// Position and orientation error of q's tool pose against target.
std::pair<double, double> tool_pose_error(const RobotModel& model, Side side, const ArmJoints& q,
                                          const Eigen::Isometry3d& target);

IkAttempt solve_ik_from(const RobotModel& model, Side side, const Eigen::Isometry3d& target,
                        const ArmJoints& start, const IkOptions& options = {});

// The starts solve_ik tries, in order (`guess` first when given).
std::vector<ArmJoints> ik_seeds(const RobotModel& model, Side side, const ArmJoints* guess,
                                const IkOptions& options = {});

// The first converged attempt over ik_seeds; an Error saying how close the best attempt came
// when none converged.
Result<ArmJoints> solve_ik(const RobotModel& model, Side side, const Eigen::Isometry3d& target,
                           const ArmJoints* guess = nullptr, const IkOptions& options = {});

}  // namespace unfurl::robot
