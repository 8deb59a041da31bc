#include "unfurl/estimate/belief.hpp"
#include "unfurl/estimate/belief_picture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace unfurl::estimate {
namespace {

constexpr double kNoMass = -std::numeric_limits<double>::infinity();

double total_mass(const Belief& belief) {
  double total = 0;
  for (int a = 0; a < belief.article_count(); ++a) {
    for (int s = 0; s < belief.state_count(a); ++s) total += belief.probability(a, s);
  }
  return total;
}

// A belief with the given (unnormalised) probabilities, normalised.
Belief from_weights(const std::vector<std::vector<double>>& weights) {
  std::vector<int> counts;
  for (const auto& row : weights) counts.push_back(int(row.size()));
  Belief belief = Belief::uniform_one_gripper(counts);
  for (int a = 0; a < belief.article_count(); ++a) {
    for (int s = 0; s < belief.state_count(a); ++s) {
      belief.log_probabilities(a)[s] = weights[a][s] > 0 ? std::log(weights[a][s]) : kNoMass;
    }
  }
  EXPECT_TRUE(belief.normalise());
  return belief;
}

TEST(Belief, UniformInitialDistributionSumsToOneAndGivesEveryArticleTheSameMass) {
  const std::vector<int> counts{40, 75, 120};
  const Belief belief = Belief::uniform_one_gripper(counts);
  EXPECT_EQ(belief.phase(), GraspPhase::one_gripper);
  ASSERT_EQ(belief.article_count(), 3);
  EXPECT_NEAR(total_mass(belief), 1.0, 1e-12);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(belief.state_count(a), counts[a]);
    EXPECT_NEAR(belief.article_marginal()[a], 1.0 / 3, 1e-12);
    // Uniform within the article: 1 / (|A| · N_a).
    EXPECT_NEAR(belief.probability(a, counts[a] - 1), 1.0 / (3 * counts[a]), 1e-15);
    EXPECT_EQ(belief.grasp_state(a, 7).first_vertex, 7);
    EXPECT_EQ(belief.grasp_state(a, 7).second_vertex, -1);
  }
  EXPECT_EQ(belief.live_state_count(), 235u);
}

TEST(Belief, EntropyOfUniformIsTheLogOfTheStateCount) {
  EXPECT_NEAR(Belief::uniform_one_gripper(std::vector<int>{50, 50, 50}).entropy_nats(),
              std::log(150.0), 1e-12);
  // Unequal meshes: uniform over articles, then over each article's vertices.
  EXPECT_NEAR(Belief::uniform_one_gripper(std::vector<int>{10, 1000}).entropy_nats(),
              std::log(2.0) + 0.5 * (std::log(10.0) + std::log(1000.0)), 1e-12);
  // A point mass has none.
  EXPECT_NEAR(from_weights({{0, 0, 1}, {0, 0}}).entropy_nats(), 0.0, 1e-15);
}

TEST(Belief, NormaliseSurvivesLogProbabilitiesFarBelowTheSmallestDouble) {
  Belief belief = Belief::uniform_one_gripper(std::vector<int>{2, 1});
  belief.log_probabilities(0)[0] = -5000;
  belief.log_probabilities(0)[1] = -5000 + std::log(3.0);
  belief.log_probabilities(1)[0] = kNoMass;
  ASSERT_TRUE(belief.normalise());
  EXPECT_NEAR(belief.probability(0, 0), 0.25, 1e-12);
  EXPECT_NEAR(belief.probability(0, 1), 0.75, 1e-12);
  EXPECT_EQ(belief.probability(1, 0), 0.0);
  EXPECT_EQ(belief.live_state_count(), 2u);
}

TEST(Belief, NormaliseRefusesABeliefWithoutMassOrWithNaN) {
  Belief belief = Belief::uniform_one_gripper(std::vector<int>{2});
  belief.log_probabilities(0)[0] = kNoMass;
  belief.log_probabilities(0)[1] = kNoMass;
  auto empty = belief.normalise();
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("no state has any mass"), std::string::npos);

  belief.log_probabilities(0)[0] = std::nan("");
  belief.log_probabilities(0)[1] = -1;
  EXPECT_FALSE(belief.normalise());
  EXPECT_EQ(belief.log_probability(0, 1), -1);  // unchanged
}

TEST(Belief, MarginalMapAndTopKOfAHandBuiltBelief) {
  //                       article 0             article 1
  const Belief belief = from_weights({{1, 4, 0, 2}, {3, 0.5, 4, 5.5}});
  const double total = 20;
  const auto marginal = belief.article_marginal();
  EXPECT_NEAR(marginal[0], 7 / total, 1e-12);
  EXPECT_NEAR(marginal[1], 13 / total, 1e-12);

  const StateProbability best = belief.map();
  EXPECT_EQ(best.article, 1);
  EXPECT_EQ(best.state, 3);
  EXPECT_EQ(best.grasp.first_vertex, 3);
  EXPECT_NEAR(best.probability, 5.5 / total, 1e-12);

  // Article 1 also has the larger marginal, so the two decisions agree here.
  EXPECT_EQ(belief.map_of_likeliest_article().article, 1);
  EXPECT_EQ(belief.map_of_likeliest_article().state, 3);

  // Ties (article 0 state 1 and article 1 state 2, both 4) go to the lower article.
  const auto top = belief.top_k(4);
  ASSERT_EQ(top.size(), 4u);
  const std::vector<std::pair<int, int>> expected{{1, 3}, {0, 1}, {1, 2}, {1, 0}};
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(top[k].article, expected[k].first) << k;
    EXPECT_EQ(top[k].state, expected[k].second) << k;
  }
  EXPECT_NEAR(top[3].probability, 3 / total, 1e-12);
  // Only the 7 states with mass, whatever k.
  EXPECT_EQ(belief.top_k(100).size(), 7u);
  EXPECT_TRUE(belief.top_k(0).empty());
}

TEST(Belief, TheArticleIsDecidedByItsMarginalBeforeItsState) {
  // Article 0 holds the single most probable state (6), article 1 more mass (4 × 3 = 12 of 18).
  const Belief belief = from_weights({{6, 0, 0, 0}, {3, 3, 3, 3}});
  EXPECT_EQ(belief.map().article, 0);
  const StateProbability acted_on = belief.map_of_likeliest_article();
  EXPECT_EQ(acted_on.article, 1);
  EXPECT_EQ(acted_on.state, 0);  // ties within the article go to the lowest state
  EXPECT_NEAR(acted_on.probability, 3.0 / 18, 1e-12);
}

TEST(Belief, HeldProbabilityIsTheMassAtEachVertexGivenTheArticle) {
  // One gripper: the state is the vertex; given article 1 (mass 8 of 10).
  const Belief one = from_weights({{2, 0, 0}, {0, 6, 2}});
  const Eigen::VectorXd held_one = held_probability(one, 1);
  ASSERT_EQ(held_one.size(), 3);
  EXPECT_NEAR(held_one[1], 0.75, 1e-12);
  EXPECT_NEAR(held_one[2], 0.25, 1e-12);
  EXPECT_NEAR(held_one.sum(), 1.0, 1e-12);
  // Two grippers: each state counts at both its vertices, so the total is 2.
  const auto two = Belief::two_grippers({{{0, 1}, {1, 2}}, {{0, 1}}},
                                        {{std::log(3.0), std::log(1.0)}, {kNoMass}});
  ASSERT_TRUE(two) << two.error().message;
  const Eigen::VectorXd held_two = held_probability(*two, 0);
  ASSERT_EQ(held_two.size(), 3);
  EXPECT_NEAR(held_two[0], 0.75, 1e-12);
  EXPECT_NEAR(held_two[1], 1.0, 1e-12);
  EXPECT_NEAR(held_two[2], 0.25, 1e-12);
  EXPECT_NEAR(held_two.sum(), 2.0, 1e-12);
  // An article without mass holds nothing anywhere.
  EXPECT_EQ(held_probability(*two, 1).sum(), 0.0);
}

TEST(Belief, PruningDropsOnlyTheSmallestStatesAndKeepsAllButOneBillionthOfTheMass) {
  // Probabilities spanning 10^0 .. 10^-14, shuffled over two articles.
  std::vector<double> weights;
  for (int k = 0; k < 15; ++k) weights.push_back(std::pow(10.0, -k));
  for (int k = 0; k < 15; ++k) weights.push_back(3 * std::pow(10.0, -k));
  std::mt19937 rng(4);
  std::shuffle(weights.begin(), weights.end(), rng);
  const Belief before = from_weights(
      {{weights.begin(), weights.begin() + 12}, {weights.begin() + 12, weights.end()}});
  Belief after = before;
  const size_t dropped = after.prune_by_mass();
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(after.live_state_count(), 30u - dropped);

  double kept_before = 0, dropped_mass = 0, smallest_kept = 1, largest_dropped = 0;
  for (int a = 0; a < 2; ++a) {
    for (int s = 0; s < before.state_count(a); ++s) {
      const double p = before.probability(a, s);
      if (after.probability(a, s) > 0) {
        kept_before += p;
        smallest_kept = std::min(smallest_kept, p);
      } else {
        dropped_mass += p;
        largest_dropped = std::max(largest_dropped, p);
      }
    }
  }
  EXPECT_GE(kept_before, 1 - kPrunedMassBound);
  EXPECT_LE(dropped_mass, kPrunedMassBound);
  EXPECT_LE(largest_dropped, smallest_kept);
  // As much as the bound allows: dropping the next smallest too would exceed it.
  EXPECT_GT(dropped_mass + smallest_kept, kPrunedMassBound);
  EXPECT_NEAR(total_mass(after), 1.0, 1e-12);
  // Renormalised: the kept states keep their ratios.
  for (int a = 0; a < 2; ++a) {
    for (int s = 0; s < before.state_count(a); ++s) {
      if (after.probability(a, s) > 0) {
        EXPECT_NEAR(after.probability(a, s), before.probability(a, s) / kept_before,
                    1e-12 * after.probability(a, s));
      }
    }
  }
}

TEST(Belief, PruningKeepsOrDropsTiedStatesTogether) {
  // One likely state and 20 tied ones of 1e-10 each, their last digits jittered as rounding from
  // one replay to the next would: all 20 together exceed the bound (2e-9), so none is dropped,
  // whichever order the jitter puts them in; 5 of them (5e-10) fit and go together.
  for (int tied : {20, 5}) {
    for (unsigned seed : {1u, 2u, 3u}) {
      std::mt19937 rng(seed);
      std::uniform_real_distribution<double> jitter(-1e-14, 1e-14);
      std::vector<double> weights{1.0};
      for (int k = 0; k < tied; ++k) weights.push_back(1e-10 * (1 + jitter(rng)));
      Belief belief = from_weights({weights});
      const size_t dropped = belief.prune_by_mass();
      EXPECT_EQ(dropped, tied == 20 ? 0u : 5u) << tied << " tied, seed " << seed;
      EXPECT_EQ(belief.live_state_count(), tied == 20 ? 21u : 1u);
    }
  }
}

TEST(Belief, PruningIsByMassNeverByCount) {
  // 20 000 equal states, each 5e-5: dropping any one would lose more than 1e-9.
  Belief belief = Belief::uniform_one_gripper(std::vector<int>{10000, 10000});
  EXPECT_EQ(belief.prune_by_mass(), 0u);
  EXPECT_EQ(belief.live_state_count(), 20000u);
}

}  // namespace
}  // namespace unfurl::estimate
