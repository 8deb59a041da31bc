#include "unfurl/eval/hang_comparison.hpp"

#include <algorithm>
#include <stdexcept>

#include "unfurl/estimate/transition.hpp"
#include "unfurl/world/ground_truth.hpp"

namespace unfurl::eval {

namespace {

int index_of(estimate::Gripper gripper) {
  return gripper == estimate::Gripper::left ? 0 : 1;
}

}  // namespace

std::vector<HangComparison> compare_hangs(const WorldSequence& sequence,
                                          const estimate::CandidateArticle& true_article) {
  if (!true_article.garment) throw std::invalid_argument("compare_hangs: the article has no mesh");
  const garment::GarmentMesh& mesh = *true_article.garment;
  const sim::HangingTable& hanging = true_article.hanging;
  std::vector<HangComparison> hangs;
  const size_t steps = std::min(sequence.steps.size(), sequence.truth.size());
  for (size_t k = 0; k < steps; ++k) {
    const ObservedStep& step = sequence.steps[k];
    // The report's hangs are the pick-up's and the lowest-point regrasps'.
    if (step.kind != StepKind::pick_up && step.kind != StepKind::lowest_point_regrasp) continue;
    const int holder = index_of(step.holding);
    const world::GroundTruth& truth = sequence.truth[k];
    if (truth.held[size_t(holder)].empty()) continue;
    HangComparison hang;
    hang.step = k;
    hang.held = world::nearest_model_vertex(mesh, truth.held[size_t(holder)].front());
    const double gripper_z_m = truth.gripper_position_m[size_t(holder)].z();
    hang.floor_below_m = gripper_z_m;
    hang.world_hang_m = gripper_z_m - truth.cloth_min_m.z();
    hang.simulated_hang_m =
        estimate::floor_clamped_height_m(hanging, hang.held, hang.floor_below_m);
    const auto depth = [&](int vertex) {
      return estimate::floor_clamped_depth_m(hanging, hang.held, vertex, hang.floor_below_m);
    };
    // h_sim(i) is max_j d_ij (sim::HangingTable), so the deepest clamped depth is the hang's.
    const double deepest_m = hang.simulated_hang_m;
    hang.world_lowest = world::nearest_model_vertex(mesh, truth.lowest_point);
    hang.lowest_shortfall_m = deepest_m - depth(hang.world_lowest);
    if (k + 1 < steps) {
      const ObservedStep& next = sequence.steps[k + 1];
      // A regrasp's new holder took it; at the spread the holder kept its grasp and the other
      // gripper took it.
      const int taker =
          is_two_gripper_view(next.kind) ? 1 - index_of(next.holding) : index_of(next.holding);
      const auto& taken = sequence.truth[k + 1].held[size_t(taker)];
      if (!taken.empty() && taker != holder) {
        hang.grasped = world::nearest_model_vertex(mesh, taken.front());
        hang.grasped_shortfall_m = deepest_m - depth(hang.grasped);
      }
    }
    hangs.push_back(hang);
  }
  return hangs;
}

}  // namespace unfurl::eval
