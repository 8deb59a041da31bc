#include "check_candidates.hpp"

#include <stdexcept>

#include "unfurl/core/strings.hpp"

namespace unfurl::estimate::detail {

void check_one_gripper_belief(const Belief& belief, std::span<const CandidateArticle> candidates,
                              const char* caller) {
  if (belief.phase() != GraspPhase::one_gripper) {
    throw std::invalid_argument(cat(caller, ": the belief is not in the one-gripper phase"));
  }
  if (belief.article_count() != int(candidates.size())) {
    throw std::invalid_argument(cat(caller, ": belief over ", belief.article_count(), " articles, ",
                                    candidates.size(), " candidates"));
  }
  for (int a = 0; a < belief.article_count(); ++a) {
    if (belief.state_count(a) != candidates[a].vertex_count()) {
      throw std::invalid_argument(cat(caller, ": article ", a, " (", candidates[a].id,
                                      "): ", belief.state_count(a), " states, ",
                                      candidates[a].vertex_count(), " vertices"));
    }
  }
}

}  // namespace unfurl::estimate::detail
