#include "unfurl/plan/planner_config.hpp"

#include <cmath>
#include <numbers>
#include <tuple>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/core/yaml_reader.hpp"

namespace unfurl::plan {

namespace {

class Reader : public YamlReader {
 public:
  using YamlReader::YamlReader;

  // node[key] as a number in [lo, hi] (`what` says the range in words).
  Status read(const YAML::Node& node, const std::string& section, const std::string& key, double lo,
              double hi, const char* what, double& out) const {
    auto value_node = child(node, section, key);
    if (!value_node) return value_node.error();
    const std::string field = section + "." + key;
    auto value = number(*value_node, field);
    if (!value) return value.error();
    if (*value < lo || *value > hi) {
      return error(*value_node, field, cat("must be ", what, ", got ", *value));
    }
    out = *value;
    return {};
  }

  Status read_bool(const YAML::Node& node, const std::string& section, const std::string& key,
                   bool& out) const {
    auto value_node = child(node, section, key);
    if (!value_node) return value_node.error();
    auto value = boolean(*value_node, section + "." + key);
    if (!value) return value.error();
    out = *value;
    return {};
  }

  Result<YAML::Node> section(const YAML::Node& root, const std::string& name,
                             std::initializer_list<std::string_view> keys) const {
    auto node = child(root, "", name);
    if (!node) return node.error();
    if (auto status = known_keys(*node, name, keys); !status) return status.error();
    return node;
  }
};

constexpr double kPi = std::numbers::pi;

}  // namespace

Result<PlannerConfig> parse_planner_config(const std::string& yaml_text,
                                           const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& error) {
    return Error{cat(source, ":", error.mark.line + 1, ": not valid YAML: ", error.msg)};
  }
  const Reader reader(source);
  if (!root.IsMap()) {
    return Error{cat(source, ": expected a mapping with format, graspable, lay_down, grasp, cost")};
  }
  if (auto status = reader.known_keys(
          root, "", {"format", "graspable", "lay_down", "grasp", "cost", "laid_match"});
      !status) {
    return status.error();
  }
  auto format = reader.child(root, "", "format");
  if (!format) return format.error();
  if (!format->IsScalar() || format->Scalar() != "unfurl-planner-1") {
    return reader.error(*format, "format",
                        cat("expected unfurl-planner-1, got ", YamlReader::shown(*format)));
  }

  PlannerConfig config;
  auto graspable =
      reader.section(root, "graspable", {"geodesic_threshold_m", "euclidean_threshold_m"});
  if (!graspable) return graspable.error();
  if (auto s = reader.read(*graspable, "graspable", "geodesic_threshold_m", 1e-3, 10,
                           "a distance in [0.001, 10] m", config.graspable.geodesic_m);
      !s) {
    return s.error();
  }
  if (auto s = reader.read(*graspable, "graspable", "euclidean_threshold_m", 1e-3, 10,
                           "a distance in [0.001, 10] m", config.graspable.euclidean_m);
      !s) {
    return s.error();
  }
  // On a flat sheet geodesic and Euclidean distances agree, so with d₂ > d₁ a vertex's own
  // neighbours between d₁ and d₂ away would make a flat garment ungraspable.
  if (config.graspable.euclidean_m > config.graspable.geodesic_m) {
    return reader.error(
        (*graspable)["euclidean_threshold_m"], "graspable.euclidean_threshold_m",
        cat("must not exceed geodesic_threshold_m ", config.graspable.geodesic_m,
            " (a flat garment would not be graspable), got ", config.graspable.euclidean_m));
  }

  auto lay = reader.section(root, "lay_down",
                            {"near_edge_margin_m", "lateral_offset_m", "side_drag_min_tautness"});
  if (!lay) return lay.error();
  if (auto s = reader.read(*lay, "lay_down", "near_edge_margin_m", 0, 1, "in [0, 1] m",
                           config.lay_down.near_edge_margin_m);
      !s) {
    return s.error();
  }
  if (auto s = reader.read(*lay, "lay_down", "lateral_offset_m", -1, 1, "in [-1, 1] m",
                           config.lay_down.lateral_offset_m);
      !s) {
    return s.error();
  }
  if ((*lay)["side_drag_min_tautness"]) {
    if (auto s = reader.read(*lay, "lay_down", "side_drag_min_tautness", 0, 1, "in [0, 1]",
                             config.lay_down.side_drag_min_tautness);
        !s) {
      return s.error();
    }
  }

  auto grasp =
      reader.section(root, "grasp",
                     {"height_above_table_m", "left_yaw_rad", "right_yaw_rad", "check_reach",
                      "allow_crossed_arms", "min_separation_m", "reach_grid_m"});
  if (!grasp) return grasp.error();
  if (auto s = reader.read(*grasp, "grasp", "height_above_table_m", 0, 0.05, "in [0, 0.05] m",
                           config.grasp.height_above_table_m);
      !s) {
    return s.error();
  }
  for (auto [key, out] :
       {std::pair<const char*, double*>{"left_yaw_rad", &config.grasp.left_yaw_rad},
        {"right_yaw_rad", &config.grasp.right_yaw_rad}}) {
    if (auto s = reader.read(*grasp, "grasp", key, -kPi, kPi, "an angle in [-pi, pi]", *out); !s) {
      return s.error();
    }
  }
  if (auto s = reader.read_bool(*grasp, "grasp", "check_reach", config.grasp.check_reach); !s) {
    return s.error();
  }
  if (auto s =
          reader.read_bool(*grasp, "grasp", "allow_crossed_arms", config.grasp.allow_crossed_arms);
      !s) {
    return s.error();
  }
  if (auto s = reader.read(*grasp, "grasp", "min_separation_m", 0, 1, "in [0, 1] m",
                           config.grasp.min_separation_m);
      !s) {
    return s.error();
  }
  if (auto s = reader.read(*grasp, "grasp", "reach_grid_m", 0, 0.05, "in [0, 0.05] m",
                           config.grasp.reach_grid_m);
      !s) {
    return s.error();
  }

  auto cost = reader.section(root, "cost",
                             {"per_regrasp", "reach_margin_weight", "reach_margin_reference_rad"});
  if (!cost) return cost.error();
  if (auto s = reader.read(*cost, "cost", "per_regrasp", 1e-6, 1e6, "positive (at most 1e6)",
                           config.cost.per_regrasp);
      !s) {
    return s.error();
  }
  if (auto s = reader.read(*cost, "cost", "reach_margin_weight", 0, 1e6, "in [0, 1e6]",
                           config.cost.reach_margin_weight);
      !s) {
    return s.error();
  }
  if (auto s = reader.read(*cost, "cost", "reach_margin_reference_rad", 1e-3, kPi,
                           "an angle in [0.001, pi]", config.cost.reach_margin_reference_rad);
      !s) {
    return s.error();
  }

  // Optional: a file without it matches as the defaults say.
  if (root["laid_match"]) {
    auto match = reader.section(
        root, "laid_match",
        {"enabled", "neighbourhood_m", "max_neighbours", "offset_penalty_per_m", "belief_states",
         "belief_penalty_per_nat", "cached_states", "other_articles", "other_article_margin"});
    if (!match) return match.error();
    if (auto s = reader.read_bool(*match, "laid_match", "enabled", config.match_laid_state); !s) {
      return s.error();
    }
    if (auto s = reader.read(*match, "laid_match", "neighbourhood_m", 0, 0.5, "in [0, 0.5] m",
                             config.laid_match.neighbourhood_m);
        !s) {
      return s.error();
    }
    for (auto [key, most, out] : {std::tuple<const char*, int, int*>{
                                      "max_neighbours", 64, &config.laid_match.max_neighbours},
                                  {"belief_states", 1000, &config.laid_match.belief_states},
                                  {"other_articles", 20, &config.laid_match.other_articles}}) {
      double count = 0;
      const std::string range = cat("a whole number in [0, ", most, "]");
      if (auto s = reader.read(*match, "laid_match", key, 0, most, range.c_str(), count); !s) {
        return s.error();
      }
      if (count != std::floor(count)) {
        return reader.error((*match)[key], cat("laid_match.", key),
                            cat("must be ", range, ", got ", count));
      }
      *out = int(count);
    }
    if (auto s = reader.read(*match, "laid_match", "belief_penalty_per_nat", 0, 10,
                             "in [0, 10] per nat", config.laid_match.belief_penalty_per_nat);
        !s) {
      return s.error();
    }
    if (auto s = reader.read_bool(*match, "laid_match", "cached_states",
                                  config.laid_match.cached_states);
        !s) {
      return s.error();
    }
    if (auto s = reader.read(*match, "laid_match", "offset_penalty_per_m", 0, 100, "in [0, 100] /m",
                             config.laid_match.offset_penalty_per_m);
        !s) {
      return s.error();
    }
    if (auto s = reader.read(*match, "laid_match", "other_article_margin", 0, 1, "in [0, 1]",
                             config.laid_match.other_article_margin);
        !s) {
      return s.error();
    }
  }
  return config;
}

Result<PlannerConfig> load_planner_config(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  return parse_planner_config(*text, path);
}

}  // namespace unfurl::plan
