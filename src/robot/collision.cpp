#include "unfurl/robot/collision.hpp"

#include <ccd/ccd.h>

#include <algorithm>
#include <cmath>

namespace unfurl::robot {

namespace {

// The shapes as libccd sees them: it calls back with `const void*` to these.
struct CcdCapsule {
  Eigen::Vector3d a, b;
  double radius;
};
struct CcdBox {
  Eigen::Isometry3d pose;
  Eigen::Vector3d half;
};

Eigen::Vector3d from_ccd(const ccd_vec3_t* v) {
  return {ccdVec3X(v), ccdVec3Y(v), ccdVec3Z(v)};
}
void to_ccd(const Eigen::Vector3d& p, ccd_vec3_t* out) {
  ccdVec3Set(out, p.x(), p.y(), p.z());
}

void capsule_support(const void* object, const ccd_vec3_t* direction, ccd_vec3_t* out) {
  const auto& capsule = *static_cast<const CcdCapsule*>(object);
  const Eigen::Vector3d d = from_ccd(direction);
  Eigen::Vector3d point = d.dot(capsule.b - capsule.a) > 0 ? capsule.b : capsule.a;
  const double length = d.norm();
  if (length > 0) point += capsule.radius * d / length;
  to_ccd(point, out);
}

void capsule_center(const void* object, ccd_vec3_t* out) {
  const auto& capsule = *static_cast<const CcdCapsule*>(object);
  to_ccd((capsule.a + capsule.b) / 2, out);
}

void box_support(const void* object, const ccd_vec3_t* direction, ccd_vec3_t* out) {
  const auto& box = *static_cast<const CcdBox*>(object);
  const Eigen::Vector3d local = box.pose.linear().transpose() * from_ccd(direction);
  Eigen::Vector3d corner;
  for (int k = 0; k < 3; ++k) corner[k] = local[k] >= 0 ? box.half[k] : -box.half[k];
  to_ccd(box.pose * corner, out);
}

void box_center(const void* object, ccd_vec3_t* out) {
  to_ccd(static_cast<const CcdBox*>(object)->pose.translation(), out);
}

ccd_t make_ccd(ccd_support_fn support_a, ccd_center_fn center_a, ccd_support_fn support_b,
               ccd_center_fn center_b) {
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = support_a;
  ccd.support2 = support_b;
  ccd.center1 = center_a;
  ccd.center2 = center_b;
  ccd.max_iterations = 200;
  ccd.epa_tolerance = 1e-9;
  return ccd;
}

}  // namespace

double segment_segment_distance_m(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                  const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  // Closest points of two segments (Ericson, Real-Time Collision Detection, §5.1.9).
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-18;
  double s = 0, t = 0;
  if (a <= kTiny && e <= kTiny) return r.norm();
  if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denominator = a * e - b * b;
      s = denominator > kTiny ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

double segment_box_distance_m(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const OrientedBox& box) {
  const Eigen::Isometry3d to_box = box.pose.inverse();
  const Eigen::Vector3d a = to_box * p0, b = to_box * p1;
  const Eigen::Vector3d& half = box.half_extents_m;
  const auto distance_at = [&](double t) {
    const Eigen::Vector3d p = a + t * (b - a);
    return (p - p.cwiseMax(-half).cwiseMin(half)).norm();
  };
  // The distance to a convex set is convex along a line: golden-section search on t in [0, 1]
  // shrinks the bracket by 0.618 per step, so 80 steps reach 1e-16 of the segment length.
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = 0, hi = 1;
  double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
  double f1 = distance_at(x1), f2 = distance_at(x2);
  for (int step = 0; step < 80; ++step) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = distance_at(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = distance_at(x2);
    }
  }
  return std::min({f1, f2, distance_at(0.0), distance_at(1.0)});
}

// A capsule is its core segment grown by the radius, so its depths and distances are the core's
// minus the radius — exact, where libccd's EPA on the rounded shape itself stays short of the
// true depth (0.3 mm of 50 mm in collision_test: its polytope only approximates the caps).
// EPA is exact on polytopes, so it measures only the segment's depth inside a box.
Contact capsule_capsule_contact(const Capsule& a, const Capsule& b) {
  const CcdCapsule first{a.a_m, a.b_m, a.radius_m};
  const CcdCapsule second{b.a_m, b.b_m, b.radius_m};
  const ccd_t ccd = make_ccd(capsule_support, capsule_center, capsule_support, capsule_center);
  const bool colliding = ccdGJKIntersect(&first, &second, &ccd);
  // Two segments that cross separate with any small translation: the depth is the radii's.
  const double core = segment_segment_distance_m(a.a_m, a.b_m, b.a_m, b.b_m);
  const double clearance = core - a.radius_m - b.radius_m;
  return {colliding, colliding ? std::min(clearance, 0.0) : std::max(clearance, 0.0)};
}

Contact capsule_box_contact(const Capsule& capsule, const OrientedBox& box) {
  const CcdCapsule first{capsule.a_m, capsule.b_m, capsule.radius_m};
  const CcdBox second{box.pose, box.half_extents_m};
  const ccd_t ccd = make_ccd(capsule_support, capsule_center, box_support, box_center);
  const bool colliding = ccdGJKIntersect(&first, &second, &ccd);
  const double core = segment_box_distance_m(capsule.a_m, capsule.b_m, box);
  double clearance = core - capsule.radius_m;
  if (core <= 0) {
    // The core itself is in the box: EPA on the bare segment (radius 0) against the box.
    const CcdCapsule segment{capsule.a_m, capsule.b_m, 0.0};
    ccd_real_t depth = 0;
    ccd_vec3_t direction, position;
    if (ccdGJKPenetration(&segment, &second, &ccd, &depth, &direction, &position) == 0) {
      clearance = -static_cast<double>(depth) - capsule.radius_m;
    }
  }
  return {colliding, colliding ? std::min(clearance, 0.0) : std::max(clearance, 0.0)};
}

}  // namespace unfurl::robot
