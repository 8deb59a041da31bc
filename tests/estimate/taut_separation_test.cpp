// The grasp state given where the cloth went taut: the belief weighed by how well each state's
// cloth between its points explains the onset.
#include "unfurl/estimate/taut_separation.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace unfurl::estimate {
namespace {

// One article of four vertices on a line 0.1 m apart: the cloth between i and j is 0.1·|i − j|.
double on_a_line(int i, int j) {
  return 0.1 * std::abs(i - j);
}

Belief belief_of(std::vector<GraspState> pairs, std::vector<double> p) {
  std::vector<double> log_p;
  for (double v : p) log_p.push_back(std::log(v));
  auto belief = Belief::two_grippers({std::move(pairs)}, {std::move(log_p)});
  EXPECT_TRUE(belief) << belief.error().message;
  return std::move(belief).value();
}

TEST(TautSeparation, AnOnsetShortOfTheLikeliestStatePicksTheStateItFits) {
  // (0, 3) holds 0.3 m of cloth, (0, 2) 0.2 m; the belief prefers (0, 3) three to one.
  const Belief belief = belief_of({{0, 3}, {0, 2}}, {0.75, 0.25});
  EXPECT_EQ(belief.map().grasp, (GraspState{0, 3}));
  // Taut at 0.22 m after a 1 cm step: 0.2 m of cloth, 0.3 m is 4.7 sd off.
  const StateProbability taut = likeliest_state_given_taut(belief, 0, on_a_line, 0.22, 0.01);
  EXPECT_EQ(taut.grasp, (GraspState{0, 2}));
  EXPECT_NEAR(taut.probability, 0.25, 1e-12);  // the belief's own probability, not reweighed
  // Taut at 0.32 m: the likeliest state fits, and stays.
  EXPECT_EQ(likeliest_state_given_taut(belief, 0, on_a_line, 0.32, 0.01).grasp, (GraspState{0, 3}));
}

TEST(TautSeparation, AStrongEnoughBeliefOutweighsAnOnsetOneDeviationOff) {
  // (0, 3) 0.3 m against (0, 1) 0.1 m; taut at 0.295 m: 0.276 m expected, (0, 3) 1.2 sd off,
  // (0, 1) 8.8: only an overwhelming belief keeps (0, 1).
  EXPECT_EQ(
      likeliest_state_given_taut(belief_of({{0, 3}, {0, 1}}, {0.5, 0.5}), 0, on_a_line, 0.295, 0.01)
          .grasp,
      (GraspState{0, 3}));
  EXPECT_EQ(likeliest_state_given_taut(belief_of({{0, 3}, {0, 1}}, {1e-20, 1.0}), 0, on_a_line,
                                       0.295, 0.01)
                .grasp,
            (GraspState{0, 1}));
}

// E2e towel seed 72: the cloth went taut 0.21 m apart (1 cm steps) where (14, 62), 0.38 m along
// the cloth, was meant: 0.195 m expected, the meant pair 3.2 deviations long (on the longer
// side a deviation is 0.15 of the cloth); a pair 0.20 m along it fits.
TEST(TautSeparation, TheMismatchIsInDeviationsOfTheClothExpected) {
  EXPECT_NEAR(taut_mismatch_sd(0.195, 0.21, 0.01), 0.0, 1e-9);
  EXPECT_NEAR(taut_mismatch_sd(0.377, 0.21, 0.01), (0.377 - 0.195) / (0.15 * 0.377), 1e-9);
  EXPECT_GT(taut_mismatch_sd(0.377, 0.21, 0.01), 3.0);
  EXPECT_LT(std::abs(taut_mismatch_sd(0.20, 0.21, 0.01)), 3.0);
  EXPECT_LT(taut_mismatch_sd(0.10, 0.21, 0.01), -3.0);  // shorter: the cloth would have torn
  EXPECT_NEAR(taut_mismatch_sd(0.15, 0.21, 0.01), (0.15 - 0.195) / 0.02, 1e-9);
  const TautSeparationModel wider{1.05, 0.05, 0.15};
  EXPECT_NEAR(taut_mismatch_sd(0.295, 0.21, 0.01, wider), 2.0, 1e-9);
}

// The 2026-12-24 demo: the t-shirt held by a hem corner and the other cuff (0.88 m of cloth, the
// state identified, 0.2 cm off) pulled 1 N more at 0.67 m, the weight below a long pair pulling
// before its line is straight; a state 0.63 m along the cloth fits that onset, but a long pair
// going taut short of its cloth is no evidence against it.
TEST(TautSeparation, ALongPairThatPullsShortOfItsClothIsKept) {
  const auto cloth_between = [](int, int j) { return j == 1 ? 0.88 : 0.63; };
  const Belief belief = belief_of({{0, 1}, {0, 2}}, {0.9, 0.1});
  EXPECT_LT(taut_mismatch_sd(0.88, 0.67, 0.01), 2.0);
  EXPECT_EQ(likeliest_state_given_taut(belief, 0, cloth_between, 0.67, 0.01).grasp,
            (GraspState{0, 1}));
  // The other way round, cloth shorter than the onset, rules a state out as before.
  EXPECT_EQ(likeliest_state_given_taut(belief, 0, cloth_between, 0.93, 0.01).grasp,
            (GraspState{0, 1}));
  EXPECT_LT(taut_mismatch_sd(0.63, 0.93, 0.01), -10.0);
}

}  // namespace
}  // namespace unfurl::estimate
