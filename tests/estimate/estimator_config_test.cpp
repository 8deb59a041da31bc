#include "unfurl/estimate/estimator_config.hpp"

#include "unfurl/estimate/observation.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace unfurl::estimate {
namespace {

const char* kValid = R"(format: unfurl-estimator-1
training_set: [tshirt_xl, tea_towel]
fitted_by: "unfurl-fit --train garments/train"
lambda_per_m: 95.5
lowest_point_outlier_fraction: 0.08
height:
  mu_m: -0.004
  sigma_h_m: 0.018
  outlier_fraction: 0.12
  outlier_range_m: 1.5
  wide_fraction: 0.3
  wide_sigma_m: 0.21
  requires_stereo: true
contour:
  uniform_cost: 610
  decay_per_cost: 0.004
  points: 120
  dtw_band: 12
  weights:
    position: 1
    first_derivative: 8
    second_derivative: 40
lowest_point_fold:
  shortfall_m: 0.12
  softness_m: 0.02
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(EstimatorConfig, ParsesEveryField) {
  const auto config = parse_estimator_config(kValid, "estimator.yaml");
  ASSERT_TRUE(config) << config.error().message;
  EXPECT_EQ(config->training_set, (std::vector<std::string>{"tshirt_xl", "tea_towel"}));
  EXPECT_EQ(config->fitted_by, "unfurl-fit --train garments/train");
  const auto& p = config->parameters;
  EXPECT_DOUBLE_EQ(p.lambda_per_m, 95.5);
  EXPECT_DOUBLE_EQ(p.mu_m, -0.004);
  EXPECT_DOUBLE_EQ(p.sigma_h_m, 0.018);
  EXPECT_DOUBLE_EQ(p.lowest_point_outlier_fraction, 0.08);
  EXPECT_DOUBLE_EQ(p.height_outlier_fraction, 0.12);
  EXPECT_DOUBLE_EQ(p.height_outlier_range_m, 1.5);
  EXPECT_DOUBLE_EQ(p.height_wide_fraction, 0.3);
  EXPECT_DOUBLE_EQ(p.height_wide_sigma_m, 0.21);
  EXPECT_TRUE(p.height_requires_stereo);
  EXPECT_DOUBLE_EQ(p.contour_uniform_cost, 610);
  EXPECT_DOUBLE_EQ(p.contour_decay_per_cost, 0.004);
  EXPECT_EQ(p.contour_points, 120);
  EXPECT_EQ(p.dtw_band, 12);
  EXPECT_DOUBLE_EQ(p.feature_weights.first_derivative, 8);
  EXPECT_DOUBLE_EQ(p.feature_weights.second_derivative, 40);
  EXPECT_DOUBLE_EQ(p.fold_shortfall_m, 0.12);
  EXPECT_DOUBLE_EQ(p.fold_softness_m, 0.02);
}

TEST(EstimatorConfig, WithoutOutlierFractionsItIsThePapersModel) {
  std::string text = replaced(kValid, "lowest_point_outlier_fraction: 0.08\n", "");
  text = replaced(text, "  outlier_fraction: 0.12\n  outlier_range_m: 1.5\n", "");
  text = replaced(text, "  wide_fraction: 0.3\n  wide_sigma_m: 0.21\n", "");
  text = replaced(text, "  requires_stereo: true\n", "");
  text = replaced(text, "lowest_point_fold:\n  shortfall_m: 0.12\n  softness_m: 0.02\n", "");
  const auto config = parse_estimator_config(text, "estimator.yaml");
  ASSERT_TRUE(config) << config.error().message;
  EXPECT_EQ(config->parameters.lowest_point_outlier_fraction, 0.0);
  EXPECT_EQ(config->parameters.height_outlier_fraction, 0.0);
  EXPECT_EQ(config->parameters.height_wide_fraction, 0.0);
  EXPECT_FALSE(config->parameters.height_requires_stereo) << "every reading applied";
  EXPECT_EQ(config->parameters.fold_shortfall_m, std::numeric_limits<double>::infinity())
      << "no fold part";
}

TEST(EstimatorConfig, AHeightWithoutTheStereoTipAppliesOnlyWhereStereoIsNotRequired) {
  EstimatorParameters parameters;
  HeightReading single_only;
  single_only.single.height_m = 1.16;
  HeightReading both = single_only;
  both.stereo_height_m = 0.78;
  EXPECT_TRUE(height_reading_applies(single_only, parameters));
  parameters.height_requires_stereo = true;
  EXPECT_FALSE(height_reading_applies(single_only, parameters));
  EXPECT_TRUE(height_reading_applies(both, parameters));
  EXPECT_DOUBLE_EQ(both.height_m(), 0.97);
}

TEST(EstimatorConfig, WritesWhatItReads) {
  const auto config = parse_estimator_config(kValid, "estimator.yaml");
  ASSERT_TRUE(config);
  const std::string text = to_yaml(*config, "fitted\non two lines");
  EXPECT_EQ(text.rfind("# fitted\n# on two lines\n", 0), 0u);
  const auto again = parse_estimator_config(text, "again.yaml");
  ASSERT_TRUE(again) << again.error().message << "\n" << text;
  EXPECT_EQ(to_yaml(*again), to_yaml(*config));
}

TEST(EstimatorConfig, BadFilesNameTheLineFieldAndProblem) {
  const struct {
    std::string text, expected;
  } cases[] = {
      {replaced(kValid, "sigma_h_m: 0.018", "sigma_h_m: -0.018"),
       "estimator.yaml:8: height.sigma_h_m: must be positive"},
      {replaced(kValid, "outlier_fraction: 0.12", "outlier_fraction: 1"),
       "estimator.yaml:9: height.outlier_fraction: must be in [0, 1)"},
      {replaced(kValid, "lowest_point_outlier_fraction: 0.08",
                "lowest_point_outlier_fraction: -0.1"),
       "lowest_point_outlier_fraction: must be in [0, 1)"},
      {replaced(kValid, "outlier_range_m: 1.5", "outlier_range_m: 0"), "height.outlier_range_m"},
      {replaced(kValid, "wide_fraction: 0.3", "wide_fraction: 0.9"),
       "estimator.yaml:11: height.wide_fraction: with outlier_fraction must be below 1"},
      {replaced(kValid, "wide_sigma_m: 0.21", "wide_sigma_m: 0"),
       "estimator.yaml:12: height.wide_sigma_m: must be positive"},
      {replaced(kValid, "requires_stereo: true", "requires_stereo: maybe"),
       "estimator.yaml:13: height.requires_stereo: expected true or false, got 'maybe'"},
      {replaced(kValid, "lambda_per_m: 95.5", "lambda_per_m: fast"), "lambda_per_m"},
      {replaced(kValid, "points: 120", "points: 2"), "contour.points"},
      {replaced(kValid, "dtw_band: 12", "dtw_band: 1.5"), "contour.dtw_band"},
      {replaced(kValid, "  mu_m: -0.004\n", ""), "mu_m"},
      {replaced(kValid, "format: unfurl-estimator-1", "format: unfurl-estimator-0"), "format"},
      {replaced(kValid, "    position: 1\n", "    position: 1\n    curvature: 3\n"), "curvature"},
      {replaced(kValid, "training_set: [tshirt_xl, tea_towel]", "training_set: []"),
       "training_set"},
      {replaced(kValid, "shortfall_m: 0.12", "shortfall_m: -0.1"),
       "estimator.yaml:24: lowest_point_fold.shortfall_m: must be zero or positive"},
      {replaced(kValid, "softness_m: 0.02", "softness_m: 0"),
       "estimator.yaml:25: lowest_point_fold.softness_m: must be positive"},
      {replaced(kValid, "  softness_m: 0.02\n", "  softness_m: 0.02\n  depth_m: 1\n"), "depth_m"},
      {"format: [unclosed", "not valid YAML"},
      {"- a list", "expected a mapping"},
  };
  for (const auto& c : cases) {
    const auto config = parse_estimator_config(c.text, "estimator.yaml");
    ASSERT_FALSE(config) << c.expected;
    EXPECT_NE(config.error().message.find(c.expected), std::string::npos) << config.error().message;
  }
  EXPECT_FALSE(load_estimator_config("/nonexistent/estimator.yaml"));
}

}  // namespace
}  // namespace unfurl::estimate
