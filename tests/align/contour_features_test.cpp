#include "unfurl/align/contour_features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "test_contours.hpp"

namespace unfurl::align {
namespace {

constexpr FeatureWeights kUnitWeights{1.0, 1.0, 1.0};

TEST(ContourFeatures, ArcHasUnitTangentAndCurvatureOneOverRadius) {
  // A half circle of radius 100 from (−100, 0) through (0, −100) to (100, 0).
  const double radius = 100;
  const auto arc = testing::resample(
      [&](double u) {
        const double t = M_PI * (1 + u);
        return Eigen::Vector2d(radius * std::cos(t), radius * std::sin(t));
      },
      201);
  const auto theta = compute_features(arc, kUnitWeights);
  ASSERT_EQ(theta.point_count, 201);
  for (int i = 0; i < theta.point_count; ++i) {
    const Eigen::Vector2d tangent(theta.at(i, 2), theta.at(i, 3));
    const Eigen::Vector2d curvature(theta.at(i, 4), theta.at(i, 5));
    EXPECT_NEAR(tangent.norm(), 1.0, 1e-3) << "point " << i;
    EXPECT_NEAR(curvature.norm(), 1.0 / radius, 1e-4) << "point " << i;
    // The curvature vector points to the centre, which is the origin (the grippers' midpoint).
    const Eigen::Vector2d position(theta.at(i, 0), theta.at(i, 1));
    EXPECT_GT(-position.normalized().dot(curvature.normalized()), 0.999) << "point " << i;
  }
  // Counter-clockwise from the left end: the tangent starts straight down and ends straight up.
  EXPECT_NEAR(theta.at(0, 3), -1.0, 1e-3);
  EXPECT_NEAR(theta.at(200, 3), 1.0, 1e-3);
}

TEST(ContourFeatures, PositionsAreRelativeToTheGrippersMidpoint) {
  std::vector<Eigen::Vector2d> line = {{10, 20}, {12, 20}, {14, 20}, {16, 20}};
  const auto theta = compute_features(line, kUnitWeights);
  EXPECT_FLOAT_EQ(theta.at(0, 0), -3.0f);
  EXPECT_FLOAT_EQ(theta.at(3, 0), 3.0f);
  EXPECT_FLOAT_EQ(theta.at(1, 1), 0.0f);
  // A straight line: exact unit tangent at both open ends and zero curvature.
  for (int i = 0; i < 4; ++i) {
    EXPECT_FLOAT_EQ(theta.at(i, 2), 1.0f);
    EXPECT_FLOAT_EQ(theta.at(i, 3), 0.0f);
    EXPECT_FLOAT_EQ(theta.at(i, 4), 0.0f);
  }
}

TEST(ContourFeatures, WeightsScaleTheirFeaturePairOnly) {
  const auto contour = testing::towel_contour(64);
  const auto unit = compute_features(contour, kUnitWeights);
  const auto weighted = compute_features(contour, {2.0, 3.0, 5.0});
  for (int i = 0; i < 64; ++i) {
    for (int f = 0; f < 6; ++f) {
      const double factor = f < 2 ? 2.0 : f < 4 ? 3.0 : 5.0;
      EXPECT_NEAR(weighted.at(i, f), factor * unit.at(i, f), 1e-4 * (1 + std::abs(unit.at(i, f))));
    }
  }
}

TEST(ContourFeatures, PaddingAfterEachFeatureIsZero) {
  const auto theta = compute_features(testing::towel_contour(37));
  EXPECT_GE(theta.stride, 37 + ContourFeatures::kPadding);
  for (int f = 0; f < 6; ++f) {
    for (int i = 37; i < 37 + ContourFeatures::kPadding; ++i) EXPECT_EQ(theta.feature(f)[i], 0.0f);
  }
}

TEST(ContourFeatures, DegenerateContoursHaveZeroDerivatives) {
  const std::vector<Eigen::Vector2d> one = {{5, 5}};
  const auto theta = compute_features(one, kUnitWeights);
  ASSERT_EQ(theta.point_count, 1);
  for (int f = 0; f < 6; ++f) EXPECT_EQ(theta.at(0, f), 0.0f);
  const std::vector<Eigen::Vector2d> two = {{0, 0}, {0, -4}};
  const auto chord = compute_features(two, kUnitWeights);
  EXPECT_FLOAT_EQ(chord.at(0, 3), -1.0f);
  EXPECT_FLOAT_EQ(chord.at(1, 4), 0.0f);
}

TEST(ContourFeatures, RefusesEmptyAndNonFiniteContours) {
  EXPECT_THROW(compute_features({}), std::invalid_argument);
  const std::vector<Eigen::Vector2d> bad = {{0, 0}, {NAN, 1}, {2, 2}};
  EXPECT_THROW(compute_features(bad), std::invalid_argument);
}

}  // namespace
}  // namespace unfurl::align
