// Scoring a world sequence the way the paper's §VII-B does: replay the observations through the
// estimator and compare its MAP (article, grasp) with the world's ground truth. The MAP is what
// unfurld acts on: the likeliest article by its marginal, then its likeliest state
// (Belief::map_of_likeliest_article).
//
// Success (the paper's test): the MAP article is the one the world holds, and both MAP grasp
// points lie within 5 cm, in the garment's rest shape, of the points the grippers really hold.
// Every garment type here is mirror-symmetric (x → −x in the rest shape), and a silhouette
// cannot tell a garment held at (p, q) from it held at the mirror images of p and q (the same
// shape seen from the back); a towel is also symmetric top to bottom (y → length − y). So the
// error is the smallest over the garment's symmetries (the direct one is reported too): held at
// a symmetric image of the truth, the garment hangs, looks and unfolds the same.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/estimate/contour_update.hpp"
#include "unfurl/estimate/estimator.hpp"
#include "unfurl/eval/hang_comparison.hpp"
#include "unfurl/eval/observation_file.hpp"
#include "unfurl/eval/world_sequence.hpp"
#include "unfurl/world/ground_truth.hpp"

namespace unfurl::eval {

inline constexpr double kGraspToleranceM = 0.05;

// Where the truth's mass goes: after each update of the belief, the true article's marginal and
// the mass of its states within kGraspToleranceM of the points really held then (up to the
// garment's symmetries), so a report can say which observation lost the truth.
struct TruthMass {
  size_t step = 0;  // index of the observed step
  BeliefUpdate update = BeliefUpdate::height;
  double article = 0;
  double near_truth = 0;
  // Per gripper (left, right): the true article's vertex nearest the point held (−1: none) and
  // how many world vertices the gripper pins (more than one: it closed on several layers).
  std::array<int, 2> held_vertex{-1, -1};
  std::array<int, 2> pinned_count{0, 0};
};

// The paper's test on one two-gripper belief: its MAP against the truth at that view.
struct ViewScore {
  bool scored = false;  // false: no such view (or the true article is not a candidate)
  bool article_correct = false;
  bool grasp_correct = false;
  double grasp_error_m = 0;  // +inf unless the article is right
  double article_probability = 0;
};

struct Disambiguation {
  std::string garment_id;
  std::uint64_t seed = 0;
  std::string failure;    // why the estimator could not finish; empty when it did
  int true_article = -1;  // index among the candidates; −1 when the true article is not one
  int map_article = -1;
  double map_article_probability = 0;  // its marginal
  double map_state_probability = 0;
  estimate::GraspState map_grasp;              // (left, right) vertices of the MAP article
  std::array<int, 2> truth_vertices{-1, -1};   // on the true article's mesh (left, right)
  std::array<int, 2> held_vertex_count{0, 0};  // world vertices pinned per gripper
  double grasp_error_m = 0;         // min(direct, mirrored); +inf unless the article is right
  double direct_grasp_error_m = 0;  // without the mirror
  bool article_correct = false;
  bool grasp_correct = false;  // article correct and grasp_error_m ≤ 5 cm
  std::vector<double> heights_m;
  size_t states_before_view = 0;
  estimate::ContourUpdateStats contour;
  double estimator_wall_s = 0;
  std::optional<estimate::TwoGripperView> view;
  vision::Contour map_predicted_px;  // the MAP state's predicted contour in the view
  // The true state's (truth_vertices on the true article; simulated for it where the belief had
  // lost it before the view), where its simulation solved; empty otherwise.
  vision::Contour truth_predicted_px;
  // Their DTW costs against the observed contour at the estimator's feature weights (NaN where
  // there is no contour): a truth cost above the MAP's is the contour model preferring a wrong
  // state, not the prior.
  double map_cost = std::numeric_limits<double>::quiet_NaN();
  double truth_cost = std::numeric_limits<double>::quiet_NaN();
  std::vector<TruthMass> truth_trace;  // empty when the true article is not a candidate
  std::vector<HangComparison> hangs;   // the same
  // unfurld's sequence (WorldSequenceSettings::below_holder): the same test at its first view,
  // of the lowest pair, before the right gripper let go for the below-holder grasp. The fields
  // above score the last view.
  ViewScore lowest_pair_view;
};

Disambiguation score_sequence(const WorldSequence& sequence,
                              std::span<const estimate::CandidateArticle> candidates,
                              const estimate::EstimatorParameters& parameters,
                              estimate::PairSimulationCache& cache, ThreadPool& pool,
                              const estimate::FrameOptions& frame_options = {},
                              const estimate::ContourProgress& progress = {});

// The paper's test on `belief` (two grippers) against `truth`, the true article at index
// `true_article` of `candidates`.
ViewScore score_view(const estimate::Belief& belief,
                     std::span<const estimate::CandidateArticle> candidates, int true_article,
                     const world::GroundTruth& truth);

struct GraspError {
  double direct_m = 0;  // the larger of the two rest-shape distances
  double best_m = 0;    // the same, smallest over the garment's symmetries
};

// `uv_m` and its images under the garment's symmetries (the mirror x → −x; a towel's y → top − y
// too), the identity first.
std::vector<Eigen::Vector2d> symmetric_images(const garment::GarmentMesh& mesh,
                                              const Eigen::Vector2d& uv_m);

// The mass of `belief`'s states of `article` whose grasp points lie within kGraspToleranceM
// (rest shape, up to the symmetries) of those `truth` holds: in the one-gripper phase the vertex
// `holding` holds, in the two-gripper phase both.
double mass_near_truth(const estimate::Belief& belief, int article,
                       const garment::GarmentMesh& mesh, const world::GroundTruth& truth,
                       estimate::Gripper holding);

// Rest-shape distances between (left, right) vertices of `mesh` and the two catalogue points
// really held.
GraspError grasp_error(const garment::GarmentMesh& mesh, int left_vertex, int right_vertex,
                       const Eigen::Vector2d& left_truth_uv, const Eigen::Vector2d& right_truth_uv);

}  // namespace unfurl::eval
