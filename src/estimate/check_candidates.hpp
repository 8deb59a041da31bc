// The belief ↔ candidates agreement every update needs (a mismatch is a programming error).
#pragma once

#include <span>

#include "unfurl/estimate/belief.hpp"
#include "unfurl/estimate/candidate.hpp"

namespace unfurl::estimate::detail {

void check_one_gripper_belief(const Belief& belief, std::span<const CandidateArticle> candidates,
                              const char* caller);

}  // namespace unfurl::estimate::detail
