// Capsule/box contact queries against answers worked out by hand, and libccd's yes/no answer
// against the exact core distance on seeded random pairs.
#include "unfurl/robot/collision.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace unfurl::robot {
namespace {

Capsule capsule(Eigen::Vector3d a, Eigen::Vector3d b, double radius_m) {
  return {radius_m, a, b};
}

OrientedBox cube(double half_m, double yaw_rad = 0) {
  OrientedBox box;
  box.pose = Eigen::Isometry3d(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  box.half_extents_m = Eigen::Vector3d::Constant(half_m);
  return box;
}

TEST(CapsuleCapsule, ParallelAndSeparatedByAKnownDistance) {
  const Contact contact = capsule_capsule_contact(capsule({0, 0, 0}, {1, 0, 0}, 0.1),
                                                  capsule({0, 0.5, 0}, {1, 0.5, 0}, 0.15));
  EXPECT_FALSE(contact.colliding);
  EXPECT_NEAR(contact.clearance_m, 0.25, 1e-12);
}

TEST(CapsuleCapsule, CrossingAtRightAnglesOneAboveTheOther) {
  // Segments along x at z = 0 and along y at z = 0.3, crossing above the origin.
  const Contact contact = capsule_capsule_contact(capsule({-1, 0, 0}, {1, 0, 0}, 0.1),
                                                  capsule({0, -1, 0.3}, {0, 1, 0.3}, 0.1));
  EXPECT_FALSE(contact.colliding);
  EXPECT_NEAR(contact.clearance_m, 0.1, 1e-12);
}

TEST(CapsuleCapsule, EndToEndBeyondTheSegments) {
  // Collinear, the gap between the end points is 0.5; the caps eat 0.1 + 0.2 of it.
  const Contact contact = capsule_capsule_contact(capsule({0, 0, 0}, {1, 0, 0}, 0.1),
                                                  capsule({1.5, 0, 0}, {2, 0, 0}, 0.2));
  EXPECT_FALSE(contact.colliding);
  EXPECT_NEAR(contact.clearance_m, 0.2, 1e-12);
}

TEST(CapsuleCapsule, PenetratingByAKnownDepth) {
  const Contact contact = capsule_capsule_contact(capsule({0, 0, 0}, {1, 0, 0}, 0.1),
                                                  capsule({0, 0.15, 0}, {1, 0.15, 0}, 0.1));
  EXPECT_TRUE(contact.colliding);
  EXPECT_NEAR(contact.clearance_m, -0.05, 1e-9);
}

TEST(CapsuleCapsule, TouchingHasZeroClearance) {
  const Contact contact = capsule_capsule_contact(capsule({0, 0, 0}, {1, 0, 0}, 0.1),
                                                  capsule({0.5, 0.2, -1}, {0.5, 0.2, 1}, 0.1));
  EXPECT_NEAR(contact.clearance_m, 0.0, 1e-6);
}

TEST(CapsuleBox, AboveTheTopFace) {
  const Contact contact = capsule_box_contact(capsule({0, 0, 0.7}, {0, 0, 1.0}, 0.1), cube(0.5));
  EXPECT_FALSE(contact.colliding);
  EXPECT_NEAR(contact.clearance_m, 0.1, 1e-9);
}

TEST(CapsuleBox, NearACornerTheDistanceIsToTheCorner) {
  // A sphere (zero-length capsule) at (1, 1, 1): the nearest box point is the corner.
  const Contact contact = capsule_box_contact(capsule({1, 1, 1}, {1, 1, 1}, 0.1), cube(0.5));
  EXPECT_FALSE(contact.colliding);
  EXPECT_NEAR(contact.clearance_m, std::sqrt(3.0) * 0.5 - 0.1, 1e-9);
}

TEST(CapsuleBox, RotatedBoxPresentsAnEdge) {
  // Turned 45°, the cube's vertical edge sits at x = 0.5·√2.
  const Contact contact =
      capsule_box_contact(capsule({0.8, 0, -0.2}, {0.8, 0, 0.2}, 0.05), cube(0.5, M_PI / 4));
  EXPECT_FALSE(contact.colliding);
  EXPECT_NEAR(contact.clearance_m, 0.8 - 0.5 * std::sqrt(2.0) - 0.05, 1e-9);
}

TEST(CapsuleBox, SlantedSegmentPassingTheEdge) {
  // From (0.7, 0, 1) to (1, 0, 0.6) passes the top edge x = z = 0.5 at its end nearest
  // (0.7, 0, ...): the closest core point is found by the 1-D search, the answer by hand is the
  // distance from the edge point (0.5, ·, 0.5) to the segment's line, clipped to the segment.
  const Eigen::Vector3d p0(0.7, 0, 1), p1(1, 0, 0.6);
  const Eigen::Vector3d edge(0.5, 0, 0.5);
  const Eigen::Vector3d d = (p1 - p0).normalized();
  const double t = std::clamp((edge - p0).dot(d), 0.0, (p1 - p0).norm());
  const double by_hand = (p0 + t * d - edge).norm();
  EXPECT_NEAR(segment_box_distance_m(p0, p1, cube(0.5)), by_hand, 1e-9);
}

TEST(CapsuleBox, PenetratingTheTopByAKnownDepth) {
  const Contact contact = capsule_box_contact(capsule({0, 0, 0.55}, {0, 0, 1.0}, 0.1), cube(0.5));
  EXPECT_TRUE(contact.colliding);
  EXPECT_NEAR(contact.clearance_m, -0.05, 1e-9);
}

TEST(CapsuleBox, TouchingHasZeroClearance) {
  const Contact contact = capsule_box_contact(capsule({-1, 0, 0.6}, {1, 0, 0.6}, 0.1), cube(0.5));
  EXPECT_NEAR(contact.clearance_m, 0.0, 1e-6);
}

TEST(CapsuleBox, SegmentThroughTheBoxCollides) {
  const Contact contact = capsule_box_contact(capsule({-2, 0, 0}, {2, 0, 0}, 0.0), cube(0.5));
  EXPECT_TRUE(contact.colliding);
  EXPECT_NEAR(contact.clearance_m, -0.5, 1e-6);  // the shallowest way out is 0.5 sideways
}

TEST(CapsuleBox, CoreInsideTheBoxAddsTheRadiusToTheCoreDepth) {
  // A sphere whose centre is 0.2 below the top face: out through the top, 0.2 + its radius.
  const Contact contact = capsule_box_contact(capsule({0, 0, 0.3}, {0, 0, 0.3}, 0.1), cube(0.5));
  EXPECT_TRUE(contact.colliding);
  EXPECT_NEAR(contact.clearance_m, -0.3, 1e-6);
}

TEST(SegmentDistance, SkewAndDegenerateSegments) {
  EXPECT_NEAR(segment_segment_distance_m({0, 0, 0}, {0, 0, 0}, {3, 4, 0}, {3, 4, 0}), 5.0, 1e-12);
  EXPECT_NEAR(segment_segment_distance_m({0, 0, 0}, {0, 0, 0}, {-1, 1, 0}, {1, 1, 0}), 1.0, 1e-12);
  // Skew lines x-axis and the line through (0, 0, 2) along (0, 1, 1): distance 2/√2.
  EXPECT_NEAR(segment_segment_distance_m({-1, 0, 0}, {1, 0, 0}, {0, -2, 0}, {0, 2, 4}),
              std::sqrt(2.0), 1e-12);
}

// libccd's GJK answer agrees with the exact capsule geometry away from touching.
TEST(CapsuleCapsule, LibccdAgreesWithExactGeometryOnRandomPairs) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> coordinate(-0.5, 0.5), radius(0.01, 0.2);
  int colliding = 0, apart = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const auto point = [&] {
      return Eigen::Vector3d(coordinate(rng), coordinate(rng), coordinate(rng));
    };
    const Capsule a = capsule(point(), point(), radius(rng));
    const Capsule b = capsule(point(), point(), radius(rng));
    const double exact =
        segment_segment_distance_m(a.a_m, a.b_m, b.a_m, b.b_m) - a.radius_m - b.radius_m;
    if (std::abs(exact) < 1e-4) continue;
    const Contact contact = capsule_capsule_contact(a, b);
    SCOPED_TRACE(trial);
    ASSERT_EQ(contact.colliding, exact < 0);
    exact < 0 ? ++colliding : ++apart;
    EXPECT_NEAR(contact.clearance_m, exact, 1e-12);
  }
  EXPECT_GT(colliding, 50);
  EXPECT_GT(apart, 50);
}

}  // namespace
}  // namespace unfurl::robot
