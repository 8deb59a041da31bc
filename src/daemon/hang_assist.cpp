#include "unfurl/daemon/hang_assist.hpp"

#include <Eigen/Geometry>

namespace unfurl::daemon {

namespace {

// Offsets from the hang point in the base frame, y towards the free arm's side.
constexpr double kTowardsFreeArm_m[kHangAssists][3] = {{-0.04, 0.10, 0.06}, {-0.08, 0.20, 0.12}};
// Forward, and a little lower at the second so that the holder stays within its reach.
constexpr double kForward_m[kHangAssists][3] = {{0.10, 0.0, 0.0}, {0.18, 0.0, -0.04}};

}  // namespace

std::optional<Eigen::Vector3d> hang_assist_point(const robot::RobotModel& robot,
                                                 robot::Side free_arm,
                                                 const Eigen::Vector3d& hang_point_m,
                                                 const Eigen::Vector3d& point_m, int assist) {
  if (assist < 0 || assist >= kHangAssists) return std::nullopt;
  const Eigen::Isometry3d base_in_world = robot.base_footprint_in_world();
  const bool far = (point_m - robot.shoulder_position(free_arm)).norm() >
                   kFarFromShoulder * robot.reach_bound_m(free_arm);
  const Eigen::Vector3d point_in_base = base_in_world.inverse() * point_m;
  const bool behind = point_in_base.x() < hang_point_m.x() - kBehindHolder_m;
  if (!far && !behind) return std::nullopt;
  const double* offset = far ? kTowardsFreeArm_m[assist] : kForward_m[assist];
  const double towards_free = free_arm == robot::Side::right ? -1.0 : 1.0;
  return base_in_world *
         (hang_point_m + Eigen::Vector3d(offset[0], towards_free * offset[1], offset[2]));
}

}  // namespace unfurl::daemon
