#include "unfurl/estimate/estimator_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iomanip>
#include <sstream>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/core/yaml_reader.hpp"

namespace unfurl::estimate {

namespace {

constexpr const char* kFormat = "unfurl-estimator-1";

Result<double> positive(const YamlReader& reader, const YAML::Node& parent,
                        const std::string& parent_field, const std::string& key, bool allow_zero) {
  auto node = reader.child(parent, parent_field, key);
  if (!node) return node.error();
  const std::string field = parent_field.empty() ? key : cat(parent_field, ".", key);
  auto value = reader.number(*node, field);
  if (!value) return value.error();
  if (!(allow_zero ? *value >= 0 : *value > 0) || !std::isfinite(*value)) {
    return reader.error(*node, field, allow_zero ? "must be zero or positive" : "must be positive");
  }
  return *value;
}

// An optional fraction in [0, 1) (absent: `absent`, the paper's model for the outlier fractions).
Result<double> optional_fraction(const YamlReader& reader, const YAML::Node& parent,
                                 const std::string& parent_field, const std::string& key,
                                 double absent) {
  if (!parent[key]) return absent;
  const std::string field = parent_field.empty() ? key : cat(parent_field, ".", key);
  auto value = reader.number(parent[key], field);
  if (!value) return value.error();
  if (!(*value >= 0 && *value < 1)) return reader.error(parent[key], field, "must be in [0, 1)");
  return *value;
}

Result<EstimatorConfig> read(const YamlReader& reader, const YAML::Node& root) {
  if (auto s = reader.known_keys(
          root, "",
          {"format", "training_set", "fitted_by", "lambda_per_m", "lowest_point_outlier_fraction",
           "lowest_point_fold", "height", "contour"});
      !s) {
    return s.error();
  }
  auto format = reader.child(root, "", "format");
  if (!format) return format.error();
  if (!format->IsScalar() || format->as<std::string>() != kFormat) {
    return reader.error(*format, "format", cat("must be ", kFormat));
  }
  EstimatorConfig config;
  auto training = reader.child(root, "", "training_set");
  if (!training) return training.error();
  if (!training->IsSequence() || training->size() == 0) {
    return reader.error(*training, "training_set", "must be a non-empty list of garment ids");
  }
  for (const auto& id : *training) {
    if (!id.IsScalar()) return reader.error(id, "training_set", "must list garment ids");
    config.training_set.push_back(id.as<std::string>());
  }
  auto fitted_by = reader.child(root, "", "fitted_by");
  if (!fitted_by) return fitted_by.error();
  if (!fitted_by->IsScalar()) return reader.error(*fitted_by, "fitted_by", "must be a string");
  config.fitted_by = fitted_by->as<std::string>();

  EstimatorParameters& p = config.parameters;
  auto lambda = positive(reader, root, "", "lambda_per_m", false);
  if (!lambda) return lambda.error();
  p.lambda_per_m = *lambda;
  auto transition_outliers =
      optional_fraction(reader, root, "", "lowest_point_outlier_fraction", 0.0);
  if (!transition_outliers) return transition_outliers.error();
  p.lowest_point_outlier_fraction = *transition_outliers;
  if (const YAML::Node fold = root["lowest_point_fold"]) {
    if (auto s = reader.known_keys(fold, "lowest_point_fold", {"shortfall_m", "softness_m"}); !s) {
      return s.error();
    }
    auto shortfall = positive(reader, fold, "lowest_point_fold", "shortfall_m", true);
    if (!shortfall) return shortfall.error();
    auto softness = positive(reader, fold, "lowest_point_fold", "softness_m", false);
    if (!softness) return softness.error();
    p.fold_shortfall_m = *shortfall;
    p.fold_softness_m = *softness;
  }

  auto height = reader.child(root, "", "height");
  if (!height) return height.error();
  if (auto s = reader.known_keys(*height, "height",
                                 {"mu_m", "sigma_h_m", "outlier_fraction", "outlier_range_m",
                                  "wide_fraction", "wide_sigma_m", "requires_stereo"});
      !s) {
    return s.error();
  }
  auto mu_node = reader.child(*height, "height", "mu_m");
  if (!mu_node) return mu_node.error();
  auto mu = reader.number(*mu_node, "height.mu_m");
  if (!mu) return mu.error();
  if (!std::isfinite(*mu) || std::abs(*mu) > 0.5) {
    return reader.error(*mu_node, "height.mu_m", "must be a bias in metres within ±0.5");
  }
  p.mu_m = *mu;
  auto sigma = positive(reader, *height, "height", "sigma_h_m", false);
  if (!sigma) return sigma.error();
  p.sigma_h_m = *sigma;
  auto height_outliers = optional_fraction(reader, *height, "height", "outlier_fraction", 0.0);
  if (!height_outliers) return height_outliers.error();
  p.height_outlier_fraction = *height_outliers;
  if ((*height)["outlier_range_m"]) {
    auto range = positive(reader, *height, "height", "outlier_range_m", false);
    if (!range) return range.error();
    p.height_outlier_range_m = *range;
  }
  auto wide = optional_fraction(reader, *height, "height", "wide_fraction", 0.0);
  if (!wide) return wide.error();
  p.height_wide_fraction = *wide;
  if (p.height_wide_fraction + p.height_outlier_fraction >= 1) {
    return reader.error((*height)["wide_fraction"], "height.wide_fraction",
                        "with outlier_fraction must be below 1");
  }
  if ((*height)["wide_sigma_m"]) {
    auto wide_sigma = positive(reader, *height, "height", "wide_sigma_m", false);
    if (!wide_sigma) return wide_sigma.error();
    p.height_wide_sigma_m = *wide_sigma;
  }
  if (const YAML::Node stereo = (*height)["requires_stereo"]) {
    auto requires_stereo = reader.boolean(stereo, "height.requires_stereo");
    if (!requires_stereo) return requires_stereo.error();
    p.height_requires_stereo = *requires_stereo;
  }

  auto contour = reader.child(root, "", "contour");
  if (!contour) return contour.error();
  if (auto s = reader.known_keys(
          *contour, "contour", {"uniform_cost", "decay_per_cost", "points", "dtw_band", "weights"});
      !s) {
    return s.error();
  }
  auto f = positive(reader, *contour, "contour", "uniform_cost", true);
  if (!f) return f.error();
  p.contour_uniform_cost = *f;
  auto d = positive(reader, *contour, "contour", "decay_per_cost", false);
  if (!d) return d.error();
  p.contour_decay_per_cost = *d;
  auto points_node = reader.child(*contour, "contour", "points");
  if (!points_node) return points_node.error();
  auto points = reader.number(*points_node, "contour.points");
  if (!points) return points.error();
  if (*points < 3 || *points > 4096 || std::floor(*points) != *points) {
    return reader.error(*points_node, "contour.points", "must be a whole number in [3, 4096]");
  }
  p.contour_points = int(*points);
  auto band_node = reader.child(*contour, "contour", "dtw_band");
  if (!band_node) return band_node.error();
  auto band = reader.number(*band_node, "contour.dtw_band");
  if (!band) return band.error();
  if (std::floor(*band) != *band || *band < -1) {
    return reader.error(*band_node, "contour.dtw_band", "must be a whole number ≥ −1 (−1: full)");
  }
  p.dtw_band = int(*band);
  auto weights = reader.child(*contour, "contour", "weights");
  if (!weights) return weights.error();
  if (auto s = reader.known_keys(*weights, "contour.weights",
                                 {"position", "first_derivative", "second_derivative"});
      !s) {
    return s.error();
  }
  double* targets[] = {&p.feature_weights.position, &p.feature_weights.first_derivative,
                       &p.feature_weights.second_derivative};
  const char* names[] = {"position", "first_derivative", "second_derivative"};
  for (int k = 0; k < 3; ++k) {
    auto w = positive(reader, *weights, "contour.weights", names[k], true);
    if (!w) return w.error();
    *targets[k] = *w;
  }
  return config;
}

}  // namespace

Result<EstimatorConfig> parse_estimator_config(const std::string& yaml_text,
                                               const std::string& source) {
  auto root = YamlReader::parse_mapping(
      yaml_text, source,
      "a mapping with format, training_set, fitted_by, lambda_per_m, height, contour");
  if (!root) return root.error();
  try {
    return read(YamlReader(source), *root);
  } catch (const YAML::Exception& e) {
    return Error{cat(source, ": malformed: ", e.msg)};
  }
}

Result<EstimatorConfig> load_estimator_config(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  return parse_estimator_config(*text, path);
}

std::string to_yaml(const EstimatorConfig& config, const std::string& header_comment) {
  std::ostringstream out;
  out << std::setprecision(6);
  if (!header_comment.empty()) {
    for (const auto& line : split(header_comment, '\n')) out << "# " << line << "\n";
  }
  const EstimatorParameters& p = config.parameters;
  out << "format: " << kFormat << "\n";
  out << "training_set: [";
  for (size_t k = 0; k < config.training_set.size(); ++k) {
    out << (k ? ", " : "") << config.training_set[k];
  }
  out << "]\n";
  out << "fitted_by: \"" << config.fitted_by << "\"\n";
  out << "lambda_per_m: " << p.lambda_per_m << "\n";
  out << "lowest_point_outlier_fraction: " << p.lowest_point_outlier_fraction << "\n";
  if (std::isfinite(p.fold_shortfall_m)) {
    out << "lowest_point_fold:\n  shortfall_m: " << p.fold_shortfall_m
        << "\n  softness_m: " << p.fold_softness_m << "\n";
  }
  out << "height:\n  mu_m: " << p.mu_m << "\n  sigma_h_m: " << p.sigma_h_m
      << "\n  outlier_fraction: " << p.height_outlier_fraction
      << "\n  outlier_range_m: " << p.height_outlier_range_m
      << "\n  wide_fraction: " << p.height_wide_fraction
      << "\n  wide_sigma_m: " << p.height_wide_sigma_m
      << "\n  requires_stereo: " << (p.height_requires_stereo ? "true" : "false") << "\n";
  out << "contour:\n  uniform_cost: " << p.contour_uniform_cost
      << "\n  decay_per_cost: " << p.contour_decay_per_cost << "\n  points: " << p.contour_points
      << "\n  dtw_band: " << p.dtw_band
      << "\n  weights:\n    position: " << p.feature_weights.position
      << "\n    first_derivative: " << p.feature_weights.first_derivative
      << "\n    second_derivative: " << p.feature_weights.second_derivative << "\n";
  return out.str();
}

}  // namespace unfurl::estimate
