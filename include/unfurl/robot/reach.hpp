// Reach test for a grasp (issue #3 §2; the paper's main failure, §VII-C: 9 of 30 runs could not
// reach a planned grasp point): is there an IK solution for the grasp pose within the joint
// limits whose link capsules stay clear of the table and of the other arm? The answer says why
// not, with the link that collides.
#pragma once

#include <optional>
#include <string>

#include "unfurl/robot/ik.hpp"
#include "unfurl/robot/robot_model.hpp"

namespace unfurl::robot {

enum class ReachFailure {
  none,
  no_ik_solution,           // the pose is beyond the arm even with its limits ignored
  out_of_joint_limits,      // reachable only past a joint limit
  collides_with_table,      // every IK solution found puts a link into the table
  collides_with_other_arm,  // ... or into the other arm (at the configuration given)
};
const char* to_string(ReachFailure failure);

struct ReachAnswer {
  bool reachable = false;
  ReachFailure failure = ReachFailure::no_ik_solution;
  std::string reason;               // one sentence for logs and the planner's explanation
  ArmJoints q = ArmJoints::Zero();  // the solution (reachable) or the best attempt
  // Reach margins of q: the smallest distance of a revolute joint to its limit, and the smallest
  // clearance of the arm's capsules to the table and the other arm (negative: penetration).
  double joint_limit_margin_rad = 0;
  double clearance_m = 0;
  // The link that collides (collision failures) and the other arm's link it collides with
  // (collides_with_other_arm), by URDF link name, e.g. l_wrist_roll_link.
  std::string colliding_link;
  std::string other_link;
};

// A table grasp: the tool points straight down (tool z = -world z) at `point`, the closing
// direction (tool x) at `yaw_rad` in the world's xy plane.
Eigen::Isometry3d grasp_pose_from_above(const Eigen::Vector3d& point, double yaw_rad);
// A grasp in the air: the tool approaches `point` horizontally, forward and 20° inward (towards
// the robot's midline from the arm's side, so the two grippers approach a point between them
// from different directions), closing horizontally.
// `pitch_rad` > 0 tilts the approach downwards about the closing direction: a point far below
// the shoulder is reachable from above-behind it (the lowest point of a long hang).
Eigen::Isometry3d grasp_pose_sideways(const Eigen::Vector3d& point, Side side,
                                      double pitch_rad = 0.0);
double sideways_yaw_rad(Side side);  // the approach's yaw in grasp_pose_sideways
// The same with the approach at any yaw (0: forward along world x, positive: turned left).
Eigen::Isometry3d grasp_pose_horizontal(const Eigen::Vector3d& point, double yaw_rad,
                                        double pitch_rad = 0.0);

struct ReachOptions {
  IkOptions ik;
  // A collision-free solution with this clearance (or the table's, if that is less: a table grasp
  // comes within millimetres of it) and this distance to every joint limit ends the search;
  // otherwise every seed is tried and the best solution kept.
  double good_clearance_m = 0.02;
  double good_limit_margin_rad = 0.1;
  // Tried before the usual seeds, and taken when its solution is collision-free (however small
  // its margins): the previous waypoint's solution keeps a motion on one IK branch (a jump to
  // another would swing the arm through the cloth between two close poses).
  std::optional<ArmJoints> first_seed;
};

// `other_arm_q` may be null: then the other arm is not checked.
ReachAnswer check_reach(const RobotModel& model, Side side, const Eigen::Isometry3d& target,
                        const ArmJoints* other_arm_q, const ReachOptions& options = {});

// The clearance of one arm configuration against the table and (when given) the other arm.
struct ArmClearance {
  double table_m = 0;  // smallest clearance to the table (negative: penetration)
  int table_link = -1;
  double other_arm_m = std::numeric_limits<double>::infinity();
  int own_link = -1, other_link = -1;  // the closest pair to the other arm
};
ArmClearance arm_clearance(const RobotModel& model, Side side, const ArmJoints& q,
                           const ArmJoints* other_arm_q);

}  // namespace unfurl::robot
