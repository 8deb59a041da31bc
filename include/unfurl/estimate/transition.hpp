// §IV-A, the lowest-point regrasp: held by vertex i alone, the free gripper grasps the lowest
// point and the first gripper lets go. P(j is lowest | a, i held) = softmax_j(λ · d_ij), d_ij the
// simulated depth of j below i (HangingTable::depth). The article marginal does not change.
#pragma once

#include <span>
#include <vector>

#include "unfurl/estimate/belief.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/estimate/estimator_parameters.hpp"

namespace unfurl::estimate {

// Row i of the transition matrix T_a: probabilities over j, summing to 1 (computed with the
// largest depth subtracted, so no exponent overflows whatever λ).
std::vector<double> lowest_point_row(const sim::HangingTable& hanging, int held,
                                     double lambda_per_m);

// P'(a, j) = Σ_i P(a, i) · T_a(i → j), rows computed on demand for the held states with mass
// only: O(live states × N) per article, no N×N matrix kept. The belief must be in the
// one-gripper phase with one article per candidate, in order, of matching vertex counts
// (otherwise std::invalid_argument: a programming error). Afterwards the held vertex is the one
// just grasped.
void apply_lowest_point_transition(Belief& belief, std::span<const CandidateArticle> candidates,
                                   const EstimatorParameters& parameters);

}  // namespace unfurl::estimate
