// How the world's one-gripper hangs compare with the simulation the lowest-point transition and
// the height model read (§IV-A, §IV-B): for each hang of a world sequence, the true article's
// vertex held, how deep the world hangs against h_sim, which vertex is lowest in the world and
// how much shallower the simulation hangs that one than its deepest, and the same for the vertex
// the free gripper then took. A world lowest point the simulation hangs centimetres short of its
// deepest is what the transition's softmax(λ·d) gives e^(−λ·shortfall) of the deepest's weight
// (λ ≈ 100 /m: 5 cm ≈ 150× less), or only its uniform outlier part ε_t/N when farther.
//
// Depths and heights are clamped at the floor below the holding gripper as the estimator clamps
// them (estimate::floor_clamped_depth_m): a garment the simulation hangs deeper lies on the floor.
#pragma once

#include <limits>
#include <vector>

#include "unfurl/estimate/candidate.hpp"
#include "unfurl/eval/world_sequence.hpp"

namespace unfurl::eval {

struct HangComparison {
  size_t step = 0;              // the observed step after which the garment hung from one gripper
  int held = -1;                // the true article's vertex nearest the point held
  double floor_below_m = 0;     // the holding gripper's height above the floor (z = 0)
  double world_hang_m = 0;      // the holding gripper's height above the cloth's lowest point
  double simulated_hang_m = 0;  // h_sim(held), at most floor_below_m
  int world_lowest = -1;        // the vertex nearest the world's lowest point
  // max_j d_held,j − d_held,world_lowest, both at most floor_below_m: 0 when the simulation
  // hangs the world's lowest point deepest too.
  double lowest_shortfall_m = 0;
  // The vertex the free gripper took next (the next lowest-point regrasp or the second grasp) and
  // its shortfall the same way; −1 and NaN when the sequence ends with this hang.
  int grasped = -1;
  double grasped_shortfall_m = std::numeric_limits<double>::quiet_NaN();
};

// One entry per step after which one gripper alone held the garment (the pick-up and the
// lowest-point regrasps), in order. `true_article` must be the sequence's garment with its mesh
// (CandidateArticle::garment); a step whose truth says nothing is held is left out.
std::vector<HangComparison> compare_hangs(const WorldSequence& sequence,
                                          const estimate::CandidateArticle& true_article);

}  // namespace unfurl::eval
