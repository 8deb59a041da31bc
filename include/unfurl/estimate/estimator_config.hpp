// firmware-config/estimator.yaml: the fitted EstimatorParameters and where they came from.
//
//   format: unfurl-estimator-1
//   training_set: [bodysuit_3m, chinos_30x30, ...]   # the garments the fit saw (never the test
//   set) fitted_by: "unfurl-fit --train garments/train --runs 36 --seed 1" lambda_per_m: 95.2 #
//   §IV-A softmax sharpness height: {mu_m: 0.004, sigma_h_m: 0.018}              # §IV-B contour:
//   {uniform_cost: 610, decay_per_cost: 0.004,  # §IV-C, f and d
//             points: 100, dtw_band: -1,
//             weights: {position: 1, first_derivative: 10, second_derivative: 50}}
//
// Every field is required; unknown fields, non-positive σ_h / d / λ, a negative f, fewer than 3
// points are refused with the file, line and field.
#pragma once

#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/estimate/estimator_parameters.hpp"

namespace unfurl::estimate {

struct EstimatorConfig {
  EstimatorParameters parameters;
  std::vector<std::string> training_set;
  std::string fitted_by;
};

Result<EstimatorConfig> parse_estimator_config(const std::string& yaml_text,
                                               const std::string& source);
Result<EstimatorConfig> load_estimator_config(const std::string& path);
std::string to_yaml(const EstimatorConfig& config, const std::string& header_comment = "");

}  // namespace unfurl::estimate
