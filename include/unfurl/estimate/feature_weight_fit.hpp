// The feature weights of θ (align/contour_features.hpp, §IV-C) fitted from labelled training
// views (issue #4 §3), for decisions like f and d (fit_contour_density_for_decisions): the
// weights that maximise Σ over the views of log P(a right state | the view), each weight setting
// with its own best f and d. The paper gives no weights and no way to choose them.
//
// Scaling all three weights scales every DTW cost by the same factor, which d absorbs (and f with
// it), so the position weight stays 1 and the two derivative weights are searched.
//
// A view's ~190 000 live states cannot be rescored for every setting, so a view brings the
// predicted contours of the states that carry most of its prior mass, and every right one
// (choose_states_to_keep; eval::label_view_decision fills them). The rest are lumped into one
// wrong state at the view's worst kept cost: they never win, and they hold no more than the
// mass left out.
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "unfurl/align/contour_features.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/parameter_fit.hpp"

namespace unfurl::estimate {

// The indices to keep of one view's states: the right ones, then the likeliest under `log_prior`
// until they hold ≥ `mass_fraction` of the mass or `max_states` are kept (whichever is first;
// the right ones are kept beyond the cap). In increasing order.
std::vector<int> choose_states_to_keep(std::span<const double> log_prior,
                                       std::span<const char> correct, double mass_fraction,
                                       size_t max_states);

// The view as the fit weighs it at `weights`: the kept states with their DTW costs (an unscored
// one gets the worst kept cost, as apply_contour_observation gives it), and one wrong state for
// the rest of the prior mass at the same worst cost (none when every state was kept). The view
// needs an observed contour and a predicted one or an empty one per kept state
// (std::invalid_argument otherwise).
LabelledView rescore_kept_states(const LabelledView& view, const align::FeatureWeights& weights,
                                 int dtw_band, ThreadPool& pool);

struct FeatureWeightFit {
  align::FeatureWeights weights;
  DecisionContourFit density;  // f and d fitted at `weights`, on the kept states
  DecisionContourFit start;    // the same at the start weights
  size_t settings = 0;         // weight settings tried
};

using WeightFitProgress = std::function<void(size_t done, size_t total)>;

// Grid over (first derivative, second derivative) ∈ {0, 2.5, 5, …, 80} × {0, 12.5, 25, …, 400}
// (×2 steps; it holds the defaults 10 and 50), then coordinate steps by a factor 2 shrinking to
// 2^(1/8) from the grid's best. Each setting's f and d start from (start_uniform_cost,
// start_decay_per_cost) scaled by the change of the right states' median cost. Needs a view with
// kept contours, a right state and a wrong one (std::invalid_argument otherwise).
FeatureWeightFit fit_feature_weights(std::span<const LabelledView> views,
                                     const align::FeatureWeights& start, double start_uniform_cost,
                                     double start_decay_per_cost, int dtw_band, ThreadPool& pool,
                                     const WeightFitProgress& progress = {});

}  // namespace unfurl::estimate
