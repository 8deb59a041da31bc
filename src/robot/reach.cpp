#include "unfurl/robot/reach.hpp"

#include <cassert>
#include <cmath>
#include <numbers>
#include <optional>

#include "unfurl/core/strings.hpp"
#include "unfurl/robot/collision.hpp"

namespace unfurl::robot {

namespace {

constexpr double kInwardYawRad = 20.0 * std::numbers::pi / 180.0;

struct Candidate {
  ArmJoints q;
  ArmClearance clearance;
  double worst_m() const { return std::min(clearance.table_m, clearance.other_arm_m); }
};

// The 2pi-equivalent of every revolute angle that lies in (or nearest to) its range: a
// limit-free solution may sit a full turn away from an admissible one.
ArmJoints wrap_towards_limits(const RobotModel& model, Side side, const ArmJoints& q) {
  ArmJoints out = q;
  for (int i = 0; i < kArmDof; ++i) {
    const Joint& joint = model.arm(side).joints[i];
    if (!joint.limited()) continue;
    const double mid = (joint.lower_rad + joint.upper_rad) / 2;
    out[i] = mid + std::remainder(q[i] - mid, 2 * std::numbers::pi);
  }
  return out;
}

// URDF names the child link of x_joint x_link.
std::string link_name(const Joint& joint) {
  const std::string suffix = "_joint";
  const std::string& name = joint.name;
  if (name.size() > suffix.size() &&
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
    return name.substr(0, name.size() - suffix.size()) + "_link";
  }
  return name + " link";
}

}  // namespace

const char* to_string(ReachFailure failure) {
  switch (failure) {
    case ReachFailure::none:
      return "reachable";
    case ReachFailure::no_ik_solution:
      return "no IK solution";
    case ReachFailure::out_of_joint_limits:
      return "out of joint limits";
    case ReachFailure::collides_with_table:
      return "collides with the table";
    case ReachFailure::collides_with_other_arm:
      return "collides with the other arm";
  }
  return "?";
}

Eigen::Isometry3d grasp_pose_from_above(const Eigen::Vector3d& point, double yaw_rad) {
  const Eigen::Vector3d z(0, 0, -1);
  const Eigen::Vector3d x(std::cos(yaw_rad), std::sin(yaw_rad), 0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = z.cross(x);
  pose.linear().col(2) = z;
  pose.translation() = point;
  return pose;
}

double sideways_yaw_rad(Side side) {
  // Inward: the left arm (y > 0) turns towards -y, the right arm towards +y.
  return side == Side::left ? -kInwardYawRad : kInwardYawRad;
}

Eigen::Isometry3d grasp_pose_sideways(const Eigen::Vector3d& point, Side side, double pitch_rad) {
  return grasp_pose_horizontal(point, sideways_yaw_rad(side), pitch_rad);
}

Eigen::Isometry3d grasp_pose_horizontal(const Eigen::Vector3d& point, double yaw_rad,
                                        double pitch_rad) {
  const double yaw = yaw_rad;
  const Eigen::Vector3d z(std::cos(yaw), std::sin(yaw), 0);
  const Eigen::Vector3d x(-std::sin(yaw), std::cos(yaw), 0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = z.cross(x);  // world up
  pose.linear().col(2) = z;
  pose.linear() = Eigen::AngleAxisd(pitch_rad, x).toRotationMatrix() * pose.linear();
  pose.translation() = point;
  return pose;
}

ArmClearance arm_clearance(const RobotModel& model, Side side, const ArmJoints& q,
                           const ArmJoints* other_arm_q) {
  ArmClearance out;
  out.table_m = std::numeric_limits<double>::infinity();
  const auto own = model.arm_capsules(side, q);
  for (const auto& piece : own) {
    const Contact contact = capsule_box_contact(piece.capsule, model.table);
    if (contact.clearance_m < out.table_m) {
      out.table_m = contact.clearance_m;
      out.table_link = piece.link;
    }
  }
  if (other_arm_q) {
    const auto other = model.arm_capsules(other_side(side), *other_arm_q);
    for (const auto& mine : own) {
      for (const auto& theirs : other) {
        const Contact contact = capsule_capsule_contact(mine.capsule, theirs.capsule);
        if (contact.clearance_m < out.other_arm_m) {
          out.other_arm_m = contact.clearance_m;
          out.own_link = mine.link;
          out.other_link = theirs.link;
        }
      }
    }
  }
  return out;
}

ReachAnswer check_reach(const RobotModel& model, Side side, const Eigen::Isometry3d& target,
                        const ArmJoints* other_arm_q, const ReachOptions& options) {
  // Joint values come from our own code (the planner, the drive states already checked by hw):
  // a non-finite one is a programmer error.
  assert(!other_arm_q || other_arm_q->allFinite());
  const ArmModel& arm = model.arm(side);
  ReachAnswer answer;
  const double distance_m = (target.translation() - model.shoulder_position(side)).norm();
  if (distance_m > model.reach_bound_m(side) + options.ik.position_tolerance_m) {
    answer.failure = ReachFailure::no_ik_solution;
    answer.q = model.mid_range(side);
    answer.joint_limit_margin_rad = model.joint_limit_margin_rad(side, answer.q);
    answer.reason =
        cat("no IK solution for the ", to_string(side), " arm: the target at (",
            target.translation().x(), ", ", target.translation().y(), ", ",
            target.translation().z(), ") is ", distance_m,
            " m from the shoulder, beyond the arm's reach of ", model.reach_bound_m(side), " m");
    return answer;
  }
  const auto seeds =
      ik_seeds(model, side, options.first_seed ? &*options.first_seed : nullptr, options.ik);
  std::optional<Candidate> best_free, best_colliding;
  IkAttempt closest;  // the attempt nearest the target, for the no-solution message
  closest.position_error_m = std::numeric_limits<double>::infinity();

  // Colliding solutions compete on depth. Free ones on clearance up to good_clearance_m (a table
  // grasp never has more than a few millimetres), then on their distance to the joint limits,
  // which is what lets an executed grasp absorb a little error.
  const auto better_free = [&](const Candidate& a, const Candidate& b) {
    const double capped_a = std::min(a.worst_m(), options.good_clearance_m);
    const double capped_b = std::min(b.worst_m(), options.good_clearance_m);
    if (std::abs(capped_a - capped_b) > 1e-3) return capped_a > capped_b;
    return model.joint_limit_margin_rad(side, a.q) > model.joint_limit_margin_rad(side, b.q);
  };
  const auto consider = [&](const ArmJoints& q) {
    Candidate candidate{q, arm_clearance(model, side, q, other_arm_q)};
    if (candidate.worst_m() > 0) {
      if (!best_free || better_free(candidate, *best_free)) best_free = candidate;
    } else if (!best_colliding || candidate.worst_m() > best_colliding->worst_m()) {
      best_colliding = candidate;
    }
  };
  const auto good_enough = [&](const Candidate& c) {
    return c.worst_m() >= std::min(options.good_clearance_m, c.clearance.table_m) &&
           model.joint_limit_margin_rad(side, c.q) >= options.good_limit_margin_rad;
  };
  for (size_t k = 0; k < seeds.size(); ++k) {
    const IkAttempt attempt = solve_ik_from(model, side, target, seeds[k], options.ik);
    if (!attempt.converged) {
      if (attempt.position_error_m < closest.position_error_m) closest = attempt;
      continue;
    }
    consider(attempt.q);
    if (best_free && good_enough(*best_free)) break;
    // A free solution from the first seed keeps the motion on its branch, good or not.
    if (k == 0 && options.first_seed && best_free) break;
  }

  // No admissible solution: is the pose reachable with the limits ignored?
  std::optional<ArmJoints> past_limits;
  if (!best_free && !best_colliding) {
    IkOptions relaxed = options.ik;
    relaxed.respect_limits = false;
    for (const ArmJoints& seed : seeds) {
      const IkAttempt attempt = solve_ik_from(model, side, target, seed, relaxed);
      if (!attempt.converged) continue;
      const ArmJoints wrapped = wrap_towards_limits(model, side, attempt.q);
      if (model.within_limits(side, wrapped)) {
        // An admissible solution a turn away that the constrained starts missed.
        const IkAttempt polished = solve_ik_from(model, side, target, wrapped, options.ik);
        if (polished.converged) {
          consider(polished.q);
          continue;
        }
      }
      if (!past_limits || model.joint_limit_margin_rad(side, wrapped) >
                              model.joint_limit_margin_rad(side, *past_limits)) {
        past_limits = wrapped;
      }
    }
  }

  const auto fill_margins = [&](const Candidate& candidate) {
    answer.q = candidate.q;
    answer.joint_limit_margin_rad = model.joint_limit_margin_rad(side, candidate.q);
    answer.clearance_m = candidate.worst_m();
  };
  if (best_free) {
    answer.reachable = true;
    answer.failure = ReachFailure::none;
    fill_margins(*best_free);
    answer.reason =
        cat(to_string(side), " arm reaches the pose with ", answer.clearance_m, " m clearance and ",
            answer.joint_limit_margin_rad, " rad to the nearest joint limit");
    return answer;
  }
  if (best_colliding) {
    fill_margins(*best_colliding);
    const ArmClearance& c = best_colliding->clearance;
    if (c.table_m <= c.other_arm_m) {
      answer.failure = ReachFailure::collides_with_table;
      answer.colliding_link = link_name(arm.joints[c.table_link]);
      answer.reason = cat(to_string(side), " arm: every IK solution found collides; the best ",
                          "puts ", answer.colliding_link, " ", -c.table_m, " m into the table");
    } else {
      answer.failure = ReachFailure::collides_with_other_arm;
      answer.colliding_link = link_name(arm.joints[c.own_link]);
      answer.other_link = link_name(model.arm(other_side(side)).joints[c.other_link]);
      answer.reason = cat(to_string(side), " arm: every IK solution found collides; the best ",
                          "puts ", answer.colliding_link, " ", -c.other_arm_m, " m into ",
                          answer.other_link, " of the other arm");
    }
    return answer;
  }
  if (past_limits) {
    answer.failure = ReachFailure::out_of_joint_limits;
    answer.q = *past_limits;
    answer.joint_limit_margin_rad = model.joint_limit_margin_rad(side, *past_limits);
    int worst = 0;
    double worst_excess = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < kArmDof; ++i) {
      const Joint& joint = arm.joints[i];
      if (!joint.limited()) continue;
      const double excess =
          std::max(joint.lower_rad - (*past_limits)[i], (*past_limits)[i] - joint.upper_rad);
      if (excess > worst_excess) {
        worst_excess = excess;
        worst = i;
      }
    }
    answer.reason =
        cat(to_string(side),
            " arm reaches the pose only past its joint limits: ", arm.joints[worst].name,
            " would need ", (*past_limits)[worst], " rad (limits [", arm.joints[worst].lower_rad,
            ", ", arm.joints[worst].upper_rad, "])");
    return answer;
  }
  answer.failure = ReachFailure::no_ik_solution;
  answer.q = closest.q;
  answer.joint_limit_margin_rad = model.joint_limit_margin_rad(side, closest.q);
  answer.clearance_m = 0;
  answer.reason =
      cat("no IK solution for the ", to_string(side), " arm: the best of ", seeds.size(),
          " starts ends ", closest.position_error_m, " m and ", closest.orientation_error_rad,
          " rad from the target at (", target.translation().x(), ", ", target.translation().y(),
          ", ", target.translation().z(), ")");
  return answer;
}

}  // namespace unfurl::robot
