// A grasp state conditioned on where the cloth between the grippers went taut. The grippers
// spread until the cloth's pull on them rises (daemon/taut_spread.cpp); cloth is all but
// inextensible, so that separation is a measure of the cloth between the two held points — the
// pair's geodesic distance on the rest shape — which the contour update sees only through the
// hang's silhouette. Beyond the paper: it picks, within the identified article, the state the
// belief and this measurement agree on.
//
// Model: the pull reaches the threshold at onset_ratio × D (the world's cloth: 0.4 N at 1.04 of
// the cloth between the grippers, 1.7 N at 1.06;
// ClothWorld.SpreadTautTheClothPullsTheGrippersTogether), somewhere in the last step; D is Gaussian
// about felt_m / onset_ratio − step_m / 2 with sd_m, which covers the step, the ratio's spread and
// the world garment's measurement noise against the catalogue (±1.5 cm). That holds for cloth
// shorter than the onset says (it would have torn). Longer cloth can pull earlier: across a
// wide sheet the weight hanging below a long pair pulls the grippers together as the hang between
// them flattens, before the pair's own line is straight — the t-shirt by a hem corner and the
// other cuff (0.88 m) pulled 1 N more at 0.67 m in the 2026-12-24 demo, the towel by two corners
// 0.82 m apart at 0.83 m, by its top corners (0.5 m) at 1.04–1.06 of it. So on the longer side
// the sd is longer_sd_fraction of D (at least sd_m).
#pragma once

#include <functional>

#include "unfurl/estimate/belief.hpp"

namespace unfurl::estimate {

struct TautSeparationModel {
  double onset_ratio = 1.05;
  double sd_m = 0.02;
  double longer_sd_fraction = 0.15;
};

// How many standard deviations the cloth between two held points, `cloth_between_m`, lies from
// what a taut onset at `felt_m`, reached in a step of `step_m`, measures (signed: negative when
// the cloth is shorter; the sd of each side as the model says).
double taut_mismatch_sd(double cloth_between_m, double felt_m, double step_m,
                        const TautSeparationModel& model = {});

// The most probable state of `article` (two-gripper belief) after weighing each state's
// probability by the likelihood of a taut onset at `felt_m` reached in a step of `step_m`;
// `cloth_between_m(i, j)` is the geodesic distance of the state's vertices. The belief itself is
// not changed (the other articles have no distances here). The article must have a live state.
StateProbability likeliest_state_given_taut(const Belief& belief, int article,
                                            const std::function<double(int, int)>& cloth_between_m,
                                            double felt_m, double step_m,
                                            const TautSeparationModel& model = {});

}  // namespace unfurl::estimate
