// The shipped firmware-config/planner.yaml loads; bad documents are refused naming the field and
// the value.
#include "unfurl/plan/planner_config.hpp"

#include <gtest/gtest.h>

#include <string>

#include "test_meshes.hpp"
#include "unfurl/core/atomic_file.hpp"

namespace unfurl::plan {
namespace {

std::string shipped_text() {
  return testing::require(read_file(testing::source_dir() + "/firmware-config/planner.yaml"));
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

void expect_refused(const std::string& text, const std::string& needle1,
                    const std::string& needle2) {
  const auto config = parse_planner_config(text, "planner.yaml");
  ASSERT_FALSE(config.ok());
  EXPECT_NE(config.error().message.find("planner.yaml:"), std::string::npos)
      << config.error().message;
  EXPECT_NE(config.error().message.find(needle1), std::string::npos) << config.error().message;
  EXPECT_NE(config.error().message.find(needle2), std::string::npos) << config.error().message;
}

TEST(PlannerConfig, ShippedFileLoads) {
  const auto config = load_planner_config(testing::source_dir() + "/firmware-config/planner.yaml");
  ASSERT_TRUE(config.ok()) << config.error().message;
  EXPECT_DOUBLE_EQ(config->graspable.geodesic_m, 0.15);
  EXPECT_DOUBLE_EQ(config->graspable.euclidean_m, 0.04);
  EXPECT_DOUBLE_EQ(config->lay_down.near_edge_margin_m, 0.08);
  EXPECT_TRUE(config->grasp.check_reach);
  EXPECT_FALSE(config->grasp.allow_crossed_arms);
  EXPECT_DOUBLE_EQ(config->grasp.min_separation_m, 0.12);
  EXPECT_DOUBLE_EQ(config->cost.per_regrasp, 1.0);
}

TEST(PlannerConfig, NegativeThresholdNamesFieldAndValue) {
  expect_refused(
      replaced(shipped_text(), "euclidean_threshold_m: 0.04", "euclidean_threshold_m: -0.04"),
      "graspable.euclidean_threshold_m", "-0.04");
}

TEST(PlannerConfig, EuclideanAboveGeodesicIsRefused) {
  expect_refused(
      replaced(shipped_text(), "euclidean_threshold_m: 0.04", "euclidean_threshold_m: 0.2"),
      "graspable.euclidean_threshold_m", "geodesic_threshold_m");
}

TEST(PlannerConfig, SeparationBeyondAMetreIsRefused) {
  expect_refused(replaced(shipped_text(), "min_separation_m: 0.12", "min_separation_m: 1.5"),
                 "grasp.min_separation_m", "1.5");
}

TEST(PlannerConfig, SideDragTautnessIsAFraction) {
  EXPECT_DOUBLE_EQ(testing::require(parse_planner_config(shipped_text(), "planner.yaml"))
                       .lay_down.side_drag_min_tautness,
                   0.25);
  expect_refused(
      replaced(shipped_text(), "side_drag_min_tautness: 0.25", "side_drag_min_tautness: 1.5"),
      "lay_down.side_drag_min_tautness", "1.5");
}

TEST(PlannerConfig, TheLaidStateMatchIsOptionalAndChecked) {
  const PlannerConfig shipped =
      testing::require(parse_planner_config(shipped_text(), "planner.yaml"));
  EXPECT_TRUE(shipped.match_laid_state);
  EXPECT_DOUBLE_EQ(shipped.laid_match.neighbourhood_m, 0.15);
  EXPECT_EQ(shipped.laid_match.max_neighbours, 24);
  EXPECT_DOUBLE_EQ(shipped.laid_match.offset_penalty_per_m, 0.25);
  EXPECT_EQ(shipped.laid_match.belief_states, 60);
  EXPECT_DOUBLE_EQ(shipped.laid_match.belief_penalty_per_nat, 0.02);
  EXPECT_TRUE(shipped.laid_match.cached_states);
  EXPECT_EQ(shipped.laid_match.other_articles, 2);
  EXPECT_DOUBLE_EQ(shipped.laid_match.other_article_margin, 0.05);
  const std::string without = shipped_text().substr(0, shipped_text().find("\nlaid_match:"));
  const PlannerConfig older = testing::require(parse_planner_config(without, "planner.yaml"));
  EXPECT_TRUE(older.match_laid_state);
  EXPECT_EQ(older.laid_match.max_neighbours, LaidStateMatchOptions{}.max_neighbours);
  EXPECT_FALSE(testing::require(
                   parse_planner_config(replaced(shipped_text(), "enabled: true", "enabled: false"),
                                        "planner.yaml"))
                   .match_laid_state);
  expect_refused(replaced(shipped_text(), "max_neighbours: 24", "max_neighbours: 2.5"),
                 "laid_match.max_neighbours", "2.5");
  expect_refused(replaced(shipped_text(), "max_neighbours: 24", "max_neighbours: 100"),
                 "laid_match.max_neighbours", "100");
  expect_refused(replaced(shipped_text(), "belief_states: 60", "belief_states: 60.5"),
                 "laid_match.belief_states", "60.5");
  expect_refused(
      replaced(shipped_text(), "belief_penalty_per_nat: 0.02", "belief_penalty_per_nat: -0.1"),
      "laid_match.belief_penalty_per_nat", "-0.1");
  expect_refused(replaced(shipped_text(), "cached_states: true", "cached_states: all"),
                 "laid_match.cached_states", "all");
  EXPECT_FALSE(testing::require(parse_planner_config(replaced(shipped_text(), "cached_states: true",
                                                              "cached_states: false"),
                                                     "planner.yaml"))
                   .laid_match.cached_states);
  expect_refused(replaced(shipped_text(), "other_articles: 2", "other_articles: 21"),
                 "laid_match.other_articles", "21");
  expect_refused(
      replaced(shipped_text(), "other_article_margin: 0.05", "other_article_margin: 1.5"),
      "laid_match.other_article_margin", "1.5");
  expect_refused(replaced(shipped_text(), "neighbourhood_m: 0.15", "neighbourhood_m: -1"),
                 "laid_match.neighbourhood_m", "-1");
  expect_refused(replaced(shipped_text(), "offset_penalty_per_m:", "offset_penalty:"),
                 "laid_match.offset_penalty", "unknown field");
}

TEST(PlannerConfig, TextWhereANumberBelongsIsRefused) {
  expect_refused(replaced(shipped_text(), "near_edge_margin_m: 0.08", "near_edge_margin_m: wide"),
                 "lay_down.near_edge_margin_m", "'wide'");
}

TEST(PlannerConfig, MisspeltAndMissingFieldsAreRefused) {
  expect_refused(replaced(shipped_text(), "per_regrasp:", "per_regrsp:"), "cost.per_regrsp",
                 "unknown field");
  expect_refused(replaced(shipped_text(), "  check_reach: true\n", ""), "grasp.check_reach",
                 "missing");
  expect_refused(replaced(shipped_text(), "check_reach: true", "check_reach: maybe"),
                 "grasp.check_reach", "'maybe'");
}

TEST(PlannerConfig, WrongFormatAndBrokenYamlAreRefused) {
  expect_refused(replaced(shipped_text(), "unfurl-planner-1", "unfurl-planner-9"), "format",
                 "unfurl-planner-9");
  expect_refused("graspable: [1, 2\n", "not valid YAML", "");
}

}  // namespace
}  // namespace unfurl::plan
