// Where the holder brings the hang when the free arm could not reach a point of it (the lowest
// point of a lowest-point regrasp, the below-holder point): the point moves with the holder.
//  - Too far (beyond kFarFromShoulder of the free arm's reach bound from its shoulder: a long
//    hang's lowest point is ~1.06 m from the free shoulder, past its 1.0 m reach): a little nearer
//    the robot (more and the head camera, 0.43 m in front of the hang, loses a long hang's lowest
//    point), towards the free arm's side, higher; ~0.18 m nearer the free shoulder at the second.
//  - Behind the holder (nearer the robot by more than kBehindHolder_m): a hang turned with its
//    wide side towards the robot has its lowest point up to ~0.2 m behind the holder, where the
//    free arm's elbow cannot fold enough to approach it from behind (e2e t-shirt, seed 2: 0.17 m
//    behind, the elbow 0.06 rad past its limit three times); the holder takes the hang forward.
// The world has no collision with the arms, so the hang moves rigidly with the holder there; a
// real hang swings and settles, which the next attempt's look waits for.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "unfurl/robot/robot_model.hpp"

namespace unfurl::daemon {

inline constexpr double kFarFromShoulder = 0.85;
inline constexpr double kBehindHolder_m = 0.05;
inline constexpr int kHangAssists = 2;  // holder moves per hang-point grasp, at most

// The holder's new grasp point (world frame) for assist number `assist` (0, 1), or nullopt when
// the point is neither too far nor behind the holder, or the assists are used up. `hang_point_m`:
// the hang point in the base frame (unfurld.yaml hang.point_m); `point_m`: the point not reached,
// world frame; `free_arm`: the arm that is to grasp it.
std::optional<Eigen::Vector3d> hang_assist_point(const robot::RobotModel& robot,
                                                 robot::Side free_arm,
                                                 const Eigen::Vector3d& hang_point_m,
                                                 const Eigen::Vector3d& point_m, int assist);

}  // namespace unfurl::daemon
