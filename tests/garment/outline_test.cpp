#include "unfurl/garment/outline.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "unfurl/core/strings.hpp"

namespace unfurl::garment {
namespace {

GarmentSpec spec_of(GarmentType type, std::map<std::string, double> measurements) {
  GarmentSpec spec;
  spec.id = "test";
  spec.type = type;
  spec.measurements_m = std::move(measurements);
  spec.source = "test.yaml";
  return spec;
}

Outline outline_of(const GarmentSpec& spec) {
  auto outline = make_outline(spec);
  if (!outline) ADD_FAILURE() << outline.error().message;
  return outline ? *outline : Outline{};
}

Eigen::Vector2d at(const Outline& outline, const std::string& landmark) {
  return outline.polygon_m.at(outline.landmarks.at(landmark));
}

double max_x(const Outline& o) {
  double m = -1e9;
  for (const auto& p : o.polygon_m) m = std::max(m, p.x());
  return m;
}
double max_y(const Outline& o) {
  double m = -1e9;
  for (const auto& p : o.polygon_m) m = std::max(m, p.y());
  return m;
}
double min_y(const Outline& o) {
  double m = 1e9;
  for (const auto& p : o.polygon_m) m = std::min(m, p.y());
  return m;
}

void expect_mirror_symmetric(const Outline& o) {
  for (const auto& p : o.polygon_m) {
    const bool has_mirror = std::any_of(o.polygon_m.begin(), o.polygon_m.end(), [&](auto& q) {
      return (q - Eigen::Vector2d(-p.x(), p.y())).norm() < 1e-12;
    });
    EXPECT_TRUE(has_mirror) << p.transpose();
  }
  for (const auto& [name, index] : o.landmarks) {
    if (name.rfind("left_", 0) != 0) continue;
    const auto right = o.polygon_m.at(o.landmarks.at("right_" + name.substr(5)));
    EXPECT_LT(o.polygon_m[index].x(), 0) << name;
    EXPECT_NEAR(o.polygon_m[index].x(), -right.x(), 1e-12) << name;
    EXPECT_NEAR(o.polygon_m[index].y(), right.y(), 1e-12) << name;
  }
}

class ShirtOutline : public ::testing::TestWithParam<GarmentType> {};

TEST_P(ShirtOutline, LandmarksWhereTheyBelongAndMeasurementsReproduced) {
  const bool infant = GetParam() == GarmentType::infant_bodysuit;
  const bool long_sleeve = GetParam() == GarmentType::long_sleeve_shirt;
  const double w = infant ? 0.23 : 0.52, length = infant ? 0.40 : 0.72;
  const double sleeve = infant ? 0.08 : (long_sleeve ? 0.62 : 0.20);
  const auto spec = spec_of(
      GetParam(), {{"chest_width_m", w}, {"body_length_m", length}, {"sleeve_length_m", sleeve}});
  const Outline o = outline_of(spec);
  ASSERT_EQ(o.landmarks.size(), landmark_names(GetParam()).size());
  expect_mirror_symmetric(o);
  EXPECT_TRUE(check_simple_polygon(o.polygon_m, "shirt"));
  // Shoulders near the top, neck at the top centre, body_length from the top to the bottom.
  EXPECT_LT(at(o, "left_shoulder").x(), 0);
  EXPECT_GT(at(o, "left_shoulder").y(), max_y(o) - 0.1 * w);
  EXPECT_GT(at(o, "left_shoulder").y(), at(o, "left_armpit").y() + 0.2 * w);
  EXPECT_EQ(at(o, "neck").x(), 0);
  EXPECT_GT(at(o, "neck").y(), at(o, "left_shoulder").y());
  EXPECT_NEAR(max_y(o) - min_y(o), length, 1e-12);
  // Chest width between the armpits; the sleeve's top edge is sleeve_length_m.
  EXPECT_NEAR(at(o, "right_armpit").x() - at(o, "left_armpit").x(), w, 1e-12);
  EXPECT_NEAR((at(o, "right_cuff") - at(o, "right_shoulder")).norm(), sleeve, 1e-12);
  // Cuffs are the extreme points sideways.
  EXPECT_DOUBLE_EQ(at(o, "right_cuff").x(), max_x(o));
  EXPECT_GT(at(o, "right_cuff").x(), w / 2);
  // Hems at the bottom of the body's sides (the bodysuit's above the crotch flap).
  if (infant) {
    EXPECT_EQ(at(o, "crotch").x(), 0);
    EXPECT_EQ(at(o, "crotch").y(), min_y(o));
    EXPECT_GT(at(o, "left_hem").y(), 0.1 * length);
  } else {
    EXPECT_EQ(at(o, "left_hem").y(), 0);
  }
  EXPECT_NEAR(at(o, "left_hem").x(), -w / 2, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Types, ShirtOutline,
                         ::testing::Values(GarmentType::short_sleeve_shirt,
                                           GarmentType::long_sleeve_shirt,
                                           GarmentType::infant_bodysuit),
                         [](const auto& info) { return std::string(to_string(info.param)); });

class PantsOutline : public ::testing::TestWithParam<GarmentType> {};

TEST_P(PantsOutline, WaistOnTopCuffsAtTheBottomSeamsReproduced) {
  const bool infant = GetParam() == GarmentType::infant_pants;
  const double w = infant ? 0.21 : 0.41, outseam = infant ? 0.42 : 1.04,
               inseam = infant ? 0.24 : 0.81;
  const Outline o = outline_of(
      spec_of(GetParam(), {{"waist_width_m", w}, {"outseam_m", outseam}, {"inseam_m", inseam}}));
  expect_mirror_symmetric(o);
  EXPECT_EQ(at(o, "left_waist").y(), max_y(o));
  EXPECT_NEAR(at(o, "right_waist").x() - at(o, "left_waist").x(), w, 1e-12);
  EXPECT_EQ(at(o, "left_cuff").y(), 0);
  EXPECT_EQ(at(o, "crotch").x(), 0);
  EXPECT_GT(at(o, "crotch").y(), 0.5 * inseam);
  EXPECT_LT(at(o, "crotch").y(), at(o, "left_waist").y() - 0.3 * w);
  // The outer cuff corners are the outermost points of the leg openings.
  for (const auto& p : o.polygon_m) {
    if (p.y() == 0) {
      EXPECT_LE(p.x(), at(o, "right_cuff").x());
    }
  }
  // inseam_m: the inner leg from crotch to the inner cuff corner (next to the crotch).
  const int crotch = o.landmarks.at("crotch");
  const auto inner = o.polygon_m[(crotch + 1) % o.polygon_m.size()];
  EXPECT_EQ(inner.y(), 0);
  EXPECT_NEAR((inner - at(o, "crotch")).norm(), inseam, 1e-12);
  // outseam_m: waist corner down the side to the outer cuff corner.
  double side = 0;
  for (int k = o.landmarks.at("right_cuff"); k != o.landmarks.at("right_waist"); ++k) {
    side += (o.polygon_m[k + 1] - o.polygon_m[k]).norm();
  }
  EXPECT_NEAR(side, outseam, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Types, PantsOutline,
                         ::testing::Values(GarmentType::pants, GarmentType::infant_pants),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(Outline, SkirtAndTowel) {
  const Outline skirt = outline_of(spec_of(
      GarmentType::skirt, {{"waist_width_m", 0.36}, {"hem_width_m", 0.56}, {"length_m", 0.55}}));
  expect_mirror_symmetric(skirt);
  EXPECT_NEAR(at(skirt, "right_waist").x() * 2, 0.36, 1e-12);
  EXPECT_NEAR(at(skirt, "right_hem").x() * 2, 0.56, 1e-12);
  EXPECT_EQ(at(skirt, "left_waist").y(), 0.55);
  EXPECT_EQ(at(skirt, "left_hem").y(), 0);
  EXPECT_NEAR(skirt.area_m2(), 0.55 * (0.36 + 0.56) / 2, 1e-12);

  const Outline towel =
      outline_of(spec_of(GarmentType::towel, {{"width_m", 0.5}, {"length_m", 0.9}}));
  EXPECT_NEAR(towel.area_m2(), 0.45, 1e-12);
  EXPECT_EQ(at(towel, "top_left"), Eigen::Vector2d(-0.25, 0.9));
  EXPECT_EQ(at(towel, "bottom_right"), Eigen::Vector2d(0.25, 0));
}

TEST(Outline, SimplePolygonCheck) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_TRUE(check_simple_polygon(square, "square"));
  const std::vector<Eigen::Vector2d> clockwise(square.rbegin(), square.rend());
  EXPECT_FALSE(check_simple_polygon(clockwise, "cw"));
  const std::vector<Eigen::Vector2d> bowtie = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  auto status = check_simple_polygon(bowtie, "bowtie");
  ASSERT_FALSE(status);
  EXPECT_NE(status.error().message.find("intersect"), std::string::npos);
  const std::vector<Eigen::Vector2d> touching = {{0, 0}, {2, 0}, {2, 2}, {1, 0}, {0, 2}};
  EXPECT_FALSE(check_simple_polygon(touching, "touching"));
}

}  // namespace
}  // namespace unfurl::garment
