// §IV-C, the contour likelihood: p(c | a, g) of the DTW cost c between the observed contour and
// the one predicted for (a, g). DESIGN.md's normalised form of the paper's density: uniform below
// f, exponential above,
//   p(c) = 1 / (f + 1/d)                  for 0 ≤ c < f,
//   p(c) = e^(−d (c − f)) / (f + 1/d)     for c ≥ f,
// which integrates to 1 over c ≥ 0 and is continuous at f (the paper prints e^(−dc), which is
// neither). A good match is not rewarded for being better than f: simulation and camera noise
// put the true state's cost anywhere below it.
#pragma once

#include "unfurl/estimate/estimator_parameters.hpp"

namespace unfurl::estimate {

// log p(c) in nats; −∞ for c = +∞ (a predicted contour that could not be made). Parameters with
// f < 0 or d ≤ 0, and NaN or negative costs, are programmer errors (std::invalid_argument).
double contour_log_likelihood(double dtw_cost, const EstimatorParameters& parameters);

}  // namespace unfurl::estimate
