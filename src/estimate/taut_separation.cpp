#include "unfurl/estimate/taut_separation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace unfurl::estimate {

double taut_mismatch_sd(double cloth_between_m, double felt_m, double step_m,
                        const TautSeparationModel& model) {
  const double longer_m = cloth_between_m - (felt_m / model.onset_ratio - step_m / 2);
  const double sd_m =
      longer_m > 0 ? std::max(model.sd_m, model.longer_sd_fraction * cloth_between_m) : model.sd_m;
  return longer_m / sd_m;
}

StateProbability likeliest_state_given_taut(const Belief& belief, int article,
                                            const std::function<double(int, int)>& cloth_between_m,
                                            double felt_m, double step_m,
                                            const TautSeparationModel& model) {
  if (belief.phase() != GraspPhase::two_grippers) {
    throw std::invalid_argument("likeliest_state_given_taut: a two-gripper belief is needed");
  }
  StateProbability best;
  best.article = article;
  double best_log = -std::numeric_limits<double>::infinity();
  for (int s = 0; s < belief.state_count(article); ++s) {
    const double log_p = belief.log_probability(article, s);
    if (!std::isfinite(log_p)) continue;
    const GraspState g = belief.grasp_state(article, s);
    const double z =
        taut_mismatch_sd(cloth_between_m(g.first_vertex, g.second_vertex), felt_m, step_m, model);
    const double weighed = log_p - 0.5 * z * z;
    if (weighed > best_log) {
      best_log = weighed;
      best.state = s;
      best.grasp = g;
      best.probability = belief.probability(article, s);
    }
  }
  if (!std::isfinite(best_log)) {
    throw std::invalid_argument("likeliest_state_given_taut: the article has no live state");
  }
  return best;
}

}  // namespace unfurl::estimate
