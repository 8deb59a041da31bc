// Statics of an arm holding a force at its tool point: the joint efforts a position-controlled
// arm spends against a force on its gripper, and the force read back from the efforts its drives
// report (the joint state frame's effort field, firmware-config/can-protocol.md). The world's
// drives report the first for the cloth's pull (world/served_world.cpp); unfurld reads the second
// to feel when the cloth between its grippers goes taut (daemon/taut_spread.hpp).
//
// A force alone, no moment: the jaws pin cloth a few millimetres from the tool point, and the
// pull of a hanging garment is newtons, so the moment's share of the efforts is small against a
// drive's resolution (0.02 N·m).
#pragma once

#include <Eigen/Core>

#include "unfurl/robot/robot_model.hpp"

namespace unfurl::robot {

// τ = −Jᵥᵀ F: what the joint motors exert to hold still against `force_n` (world frame, on the
// tool point).
ArmJoints holding_efforts_nm(const RobotModel& robot, Side side, const ArmJoints& q,
                             const Eigen::Vector3d& force_n);

// The force on the tool point that best explains `efforts_nm` (least squares through the
// translational Jacobian; the inverse of holding_efforts_nm away from singular poses). Near a
// singular pose the direction along which the arm cannot push is read as zero, not as noise
// blown up.
Eigen::Vector3d tool_force_from_efforts_n(const RobotModel& robot, Side side, const ArmJoints& q,
                                          const ArmJoints& efforts_nm);

}  // namespace unfurl::robot
