// Contact queries between the convex shapes of the robot model: capsules (arm links) and oriented
// boxes (the table). Whether two shapes meet is libccd's GJK answer; distances and depths are
// those of the capsules' core segments minus the radii: segment-segment in closed form,
// segment-box by a 1-D convex minimisation, and the depth of a segment inside a box by libccd's
// EPA (exact on polytopes). libccd 2.1 has no distance query, and its EPA on the rounded shapes
// themselves falls short of the true depth.
#pragma once

#include "unfurl/robot/robot_model.hpp"

namespace unfurl::robot {

struct Contact {
  bool colliding = false;
  // Separation distance when apart (>= 0), minus the penetration depth when colliding (< 0 or,
  // for shapes just touching, 0).
  double clearance_m = 0;
};

Contact capsule_capsule_contact(const Capsule& a, const Capsule& b);
Contact capsule_box_contact(const Capsule& capsule, const OrientedBox& box);

// Exact distances between the shapes' cores, exposed for tests and callers that want them.
double segment_segment_distance_m(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                  const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);
double segment_box_distance_m(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const OrientedBox& box);

}  // namespace unfurl::robot
