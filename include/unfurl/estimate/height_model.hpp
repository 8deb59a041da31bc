// §IV-B, the height observation: held by one gripper, the garment's measured height h (gripper to
// lowest point) ~ N(h_sim(a, i) + μ, σ_h²), h_sim(a, i) the length of the simulated hanging line
// (HangingTable::height_m). Applied as a Bayesian update in log space, so an observation far from
// every state still leaves a normalisable belief.
#pragma once

#include <limits>
#include <span>

#include "unfurl/core/result.hpp"
#include "unfurl/estimate/belief.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/estimate/estimator_parameters.hpp"

namespace unfurl::estimate {

// log N(observed; simulated + μ, σ_h²), the full normalised density (nats); with an outlier
// fraction ε_h and a wide fraction w_h, log((1 − ε_h − w_h) N(…, σ_h²) + w_h N(…, s_h²) + ε_h / H)
// (EstimatorParameters).
double height_log_likelihood(double observed_height_m, double simulated_height_m,
                             const EstimatorParameters& parameters);

// P(a, i) ∝ P(a, i) · N(h; min(h_sim(a, i), floor_below_m) + μ, σ_h²): a garment the simulation
// hangs deeper than the floor lies below the gripper (HangingHold). Fails, leaving the belief
// unchanged, when the height is not finite and positive, σ_h is not positive, or the mixture's
// fractions or s_h are out of range. The belief must match the candidates as for
// apply_lowest_point_transition (std::invalid_argument otherwise).
Status apply_height_observation(Belief& belief, std::span<const CandidateArticle> candidates,
                                double observed_height_m, const EstimatorParameters& parameters,
                                double floor_below_m = std::numeric_limits<double>::infinity());

}  // namespace unfurl::estimate
