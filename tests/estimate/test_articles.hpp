// Candidate articles with real simulated hanging tables, small enough (~100 triangles) that the
// tables compute in well under a second: the hand towel of garments/test and size variants of it.
#pragma once

#include <vector>

#include "unfurl/estimate/candidate.hpp"

namespace unfurl::estimate::testing {

// [0] garments/test/hand_towel.yaml (0.50 × 0.90 m), [1] a small towel (0.25 × 0.40 m),
// [2] a large towel (0.70 × 1.20 m). Computed once per test binary.
const std::vector<CandidateArticle>& towels();

// The paper's experiment-2 kind of ambiguity: [0] the hand towel, [1] it 10 cm longer.
const std::vector<CandidateArticle>& close_towels();

// A table built by hand (no simulation): depth(i, j) = depths_m[i][j], height = row maximum.
CandidateArticle hand_built(const std::vector<std::vector<float>>& depths_m);

}  // namespace unfurl::estimate::testing
