#include "unfurl/robot/ik.hpp"

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "unfurl/core/strings.hpp"

namespace unfurl::robot {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Jacobian = Eigen::Matrix<double, 6, kArmDof>;

// World-frame error [position; orientation as a rotation vector] that moves q's tool to target.
Vector6d pose_error(const Eigen::Isometry3d& current, const Eigen::Isometry3d& target) {
  Vector6d error;
  error.head<3>() = target.translation() - current.translation();
  const Eigen::AngleAxisd rotation(target.linear() * current.linear().transpose());
  error.tail<3>() = rotation.angle() * rotation.axis();
  return error;
}

double weighted_cost(const Vector6d& error, double orientation_weight_m) {
  return error.head<3>().squaredNorm() +
         orientation_weight_m * orientation_weight_m * error.tail<3>().squaredNorm();
}

// A uniform double in [0, 1) from the top 53 bits: the same on every standard library, unlike
// std::uniform_real_distribution.
double unit_uniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1p-53;
}

}  // namespace

std::pair<double, double> tool_pose_error(const RobotModel& model, Side side, const ArmJoints& q,
                                          const Eigen::Isometry3d& target) {
  const Vector6d error = pose_error(model.tool_pose(side, q), target);
  return {error.head<3>().norm(), error.tail<3>().norm()};
}

IkAttempt solve_ik_from(const RobotModel& model, Side side, const Eigen::Isometry3d& target,
                        const ArmJoints& start, const IkOptions& options) {
  const ArmModel& arm = model.arm(side);
  const auto project = [&](const ArmJoints& q) {
    if (options.respect_limits) return model.project_to_limits(side, q);
    ArmJoints out = q;
    for (int i = 0; i < kArmDof; ++i) {
      if (!arm.joints[i].limited()) out[i] = std::remainder(q[i], 2 * std::numbers::pi);
    }
    return out;
  };
  const double w = options.orientation_weight_m;
  constexpr double kMaxStepRad = 0.5;  // keeps the linearisation honest far from the target
  constexpr double kMinDamping = 1e-4, kMaxDamping = 1e2;

  IkAttempt attempt;
  attempt.q = project(start);
  Vector6d error = pose_error(model.tool_pose(side, attempt.q), target);
  double cost = weighted_cost(error, w);
  double damping = 1e-2;
  // A descent that has stopped making progress (a local minimum, or a target out of reach) is
  // abandoned: less than 0.1% lower cost over the last 10 iterations.
  constexpr int kStallWindow = 10;
  std::array<double, kStallWindow> recent_costs;
  recent_costs.fill(std::numeric_limits<double>::infinity());
  for (; attempt.iterations < options.max_iterations; ++attempt.iterations) {
    if (error.head<3>().norm() <= options.position_tolerance_m &&
        error.tail<3>().norm() <= options.orientation_tolerance_rad) {
      attempt.converged = true;
      break;
    }
    double& cost_window_ago = recent_costs[attempt.iterations % kStallWindow];
    if (cost > 0.999 * cost_window_ago) break;
    cost_window_ago = cost;
    Jacobian jacobian = model.tool_jacobian(side, attempt.q);
    jacobian.bottomRows<3>() *= w;
    Vector6d weighted_error = error;
    weighted_error.tail<3>() *= w;

    // Joints resting on a limit whose step would push them further out are frozen for this
    // step (their column removed) so that the others do the work instead of the clamp undoing it.
    std::array<bool, kArmDof> frozen{};
    ArmJoints step = ArmJoints::Zero();
    for (int pass = 0; pass <= kArmDof; ++pass) {
      Jacobian active = jacobian;
      for (int i = 0; i < kArmDof; ++i) {
        if (frozen[i]) active.col(i).setZero();
      }
      const Eigen::Matrix<double, 6, 6> normal =
          active * active.transpose() + damping * damping * Eigen::Matrix<double, 6, 6>::Identity();
      step = active.transpose() * normal.ldlt().solve(weighted_error);
      bool changed = false;
      if (options.respect_limits) {
        for (int i = 0; i < kArmDof; ++i) {
          const Joint& joint = arm.joints[i];
          if (frozen[i] || !joint.limited()) continue;
          const bool at_lower = attempt.q[i] <= joint.lower_rad + 1e-12 && step[i] < 0;
          const bool at_upper = attempt.q[i] >= joint.upper_rad - 1e-12 && step[i] > 0;
          if (at_lower || at_upper) frozen[i] = changed = true;
        }
      }
      if (!changed) break;
    }
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > kMaxStepRad) step *= kMaxStepRad / largest;

    const ArmJoints candidate = project(attempt.q + step);
    const Vector6d candidate_error = pose_error(model.tool_pose(side, candidate), target);
    const double candidate_cost = weighted_cost(candidate_error, w);
    if (candidate_cost < cost) {
      attempt.q = candidate;
      error = candidate_error;
      cost = candidate_cost;
      damping = std::max(damping * 0.5, kMinDamping);
    } else {
      damping *= 4;
      if (damping > kMaxDamping) break;  // no descent direction left: a local minimum
    }
  }
  attempt.position_error_m = error.head<3>().norm();
  attempt.orientation_error_rad = error.tail<3>().norm();
  if (!attempt.converged) {
    attempt.converged = attempt.position_error_m <= options.position_tolerance_m &&
                        attempt.orientation_error_rad <= options.orientation_tolerance_rad;
  }
  return attempt;
}

std::vector<ArmJoints> ik_seeds(const RobotModel& model, Side side, const ArmJoints* guess,
                                const IkOptions& options) {
  const ArmModel& arm = model.arm(side);
  std::vector<ArmJoints> seeds;
  if (guess) seeds.push_back(*guess);
  seeds.push_back(model.mid_range(side));
  std::mt19937_64 rng(options.seed);
  while (static_cast<int>(seeds.size()) < std::max(options.seed_count, 1)) {
    ArmJoints q;
    for (int i = 0; i < kArmDof; ++i) {
      const Joint& joint = arm.joints[i];
      const double u = unit_uniform(rng);
      q[i] = joint.limited() ? joint.lower_rad + u * (joint.upper_rad - joint.lower_rad)
                             : (2 * u - 1) * std::numbers::pi;
    }
    seeds.push_back(q);
  }
  if (static_cast<int>(seeds.size()) > std::max(options.seed_count, 1)) {
    seeds.resize(std::max(options.seed_count, 1));
  }
  return seeds;
}

Result<ArmJoints> solve_ik(const RobotModel& model, Side side, const Eigen::Isometry3d& target,
                           const ArmJoints* guess, const IkOptions& options) {
  const double distance_m = (target.translation() - model.shoulder_position(side)).norm();
  if (distance_m > model.reach_bound_m(side) + options.position_tolerance_m) {
    return Error{cat("no IK solution for the ", to_string(side), " arm: the target at (",
                     target.translation().x(), ", ", target.translation().y(), ", ",
                     target.translation().z(), ") is ", distance_m,
                     " m from the shoulder, beyond the arm's reach of ", model.reach_bound_m(side),
                     " m")};
  }
  IkAttempt best;
  bool have_best = false;
  const auto seeds = ik_seeds(model, side, guess, options);
  for (const ArmJoints& seed : seeds) {
    IkAttempt attempt = solve_ik_from(model, side, target, seed, options);
    if (attempt.converged) return attempt.q;
    if (!have_best || attempt.position_error_m < best.position_error_m) {
      best = attempt;
      have_best = true;
    }
  }
  return Error{cat("no IK solution for the ", to_string(side), " arm: the best of ", seeds.size(),
                   " starts ends ", best.position_error_m, " m and ", best.orientation_error_rad,
                   " rad from the target at (", target.translation().x(), ", ",
                   target.translation().y(), ", ", target.translation().z(), ")")};
}

}  // namespace unfurl::robot
