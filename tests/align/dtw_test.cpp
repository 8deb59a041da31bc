#include "unfurl/align/dtw.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "test_contours.hpp"
#include "unfurl/align/dtw_reference.hpp"

namespace unfurl::align {
namespace {

using Row = std::array<float, ContourFeatures::kFeatureCount>;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// 1-D features: only x, the rest 0.
ContourFeatures line(std::initializer_list<float> xs) {
  std::vector<Row> rows;
  for (float x : xs) rows.push_back({x, 0, 0, 0, 0, 0});
  return ContourFeatures::from_rows(rows);
}

ContourFeatures random_features(int m, std::mt19937& rng) {
  std::uniform_real_distribution<float> value(-3.0f, 3.0f);
  std::vector<Row> rows(m);
  for (auto& row : rows) {
    for (auto& v : row) v = value(rng);
  }
  return ContourFeatures::from_rows(rows);
}

DtwOptions with(DtwKernel kernel, int band = -1, double abandon_above = kInfinity) {
  DtwOptions options;
  options.kernel = kernel;
  options.band = band;
  options.abandon_above = abandon_above;
  return options;
}

// ---- Hand-computed cases (every kernel) ------------------------------------------------------

class DtwKernels : public ::testing::TestWithParam<DtwKernel> {
 protected:
  void SetUp() override {
    if (!dtw_kernel_supported(GetParam())) {
      GTEST_SKIP() << to_string(GetParam()) << " is not supported by this CPU";
    }
  }
  DtwOptions options(int band = -1, double abandon_above = kInfinity) const {
    return with(GetParam(), band, abandon_above);
  }
};

INSTANTIATE_TEST_SUITE_P(AllKernels, DtwKernels,
                         ::testing::Values(DtwKernel::scalar, DtwKernel::avx2, DtwKernel::avx512,
                                           DtwKernel::best),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST_P(DtwKernels, ThreeByThreeByHand) {
  // |a_i − b_j| for a = (0, 1, 2), b = (0, 2, 2):   D (cumulative):
  //   0 2 2                                         0 2 4
  //   1 1 1                                         1 1 2
  //   2 0 0                                         3 1 1
  EXPECT_EQ(dtw_cost(line({0, 1, 2}), line({0, 2, 2}), options()), 1.0);
  // Both ends are anchored: b's extra leading 5 must be paid for (|0 − 5| = 5).
  EXPECT_EQ(dtw_cost(line({0, 1, 2}), line({5, 1, 2}), options()), 5.0);
}

TEST_P(DtwKernels, EuclideanNormOfTheFeatureDifference) {
  // Every path visits a's middle point (3, 4) at least once: cost ‖(3, 4)‖ = 5.
  const std::vector<Row> a = {Row{0, 0, 0, 0, 0, 0}, Row{3, 0, 0, 0, 4, 0}, Row{0, 0, 0, 0, 0, 0}};
  const std::vector<Row> b(3, Row{0, 0, 0, 0, 0, 0});
  EXPECT_EQ(dtw_cost(ContourFeatures::from_rows(a), ContourFeatures::from_rows(b), options()), 5.0);
}

TEST_P(DtwKernels, WarpingAbsorbsRepeatedPoints) {
  EXPECT_EQ(dtw_cost(line({0, 0, 1, 1}), line({0, 1, 1, 1}), options()), 0.0);
  EXPECT_EQ(dtw_cost(line({0, 1, 2, 3}), line({0, 0, 0, 1, 2, 3, 3}), options()), 0.0);
}

TEST_P(DtwKernels, SinglePointContoursSumTheWholeOtherContour) {
  EXPECT_EQ(dtw_cost(line({1}), line({4}), options()), 3.0);
  EXPECT_EQ(dtw_cost(line({1}), line({0, 1, 3}), options()), 3.0);
  EXPECT_EQ(dtw_cost(line({0, 1, 3}), line({1}), options(0)), 3.0);
}

TEST_P(DtwKernels, IdenticalContoursCostZero) {
  for (int m : {1, 2, 7, 8, 9, 16, 17, 33, 256}) {
    const auto theta = compute_features(testing::towel_contour(m));
    EXPECT_EQ(dtw_cost(theta, theta, options()), 0.0) << "M = " << m;
    EXPECT_EQ(dtw_cost(theta, theta, options(3)), 0.0) << "M = " << m;
  }
}

// ---- Kernels against each other and the double reference -------------------------------------

TEST_P(DtwKernels, MatchesScalarExactlyAndReferenceToFloatRounding) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> size(1, 70);
  DtwWorkspace workspace;  // shared across sizes: growing and shrinking must not matter
  for (int trial = 0; trial < 300; ++trial) {
    const int m = size(rng), n = trial % 3 == 0 ? m : size(rng);
    const auto a = random_features(m, rng), b = random_features(n, rng);
    const int band = trial % 4 == 0 ? -1 : trial % 11;
    const double ours = dtw_cost(a, b, options(band), &workspace);
    const double scalar = dtw_cost(a, b, with(DtwKernel::scalar, band));
    const double reference = dtw_cost_reference(a, b, band);
    EXPECT_EQ(ours, scalar) << m << "×" << n << " band " << band;
    EXPECT_NEAR(ours, reference, 2e-6 * reference) << m << "×" << n << " band " << band;
  }
}

TEST_P(DtwKernels, SymmetricInItsArguments) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const auto a = random_features(10 + trial, rng), b = random_features(60 - trial, rng);
    EXPECT_EQ(dtw_cost(a, b, options()), dtw_cost(b, a, options()));
    EXPECT_EQ(dtw_cost(a, b, options(4)), dtw_cost(b, a, options(4)));
  }
}

// ---- Band ------------------------------------------------------------------------------------

TEST_P(DtwKernels, BandCoveringTheMatrixEqualsTheFullMatrixExactly) {
  std::mt19937 rng(3);
  for (auto [m, n] : {std::pair{40, 40}, {40, 57}, {57, 40}, {1, 9}, {256, 256}}) {
    const auto a = random_features(m, rng), b = random_features(n, rng);
    const double full = dtw_cost(a, b, options());
    EXPECT_EQ(dtw_cost(a, b, options(std::min(m, n) - 1)), full) << m << "×" << n;
    EXPECT_EQ(dtw_cost(a, b, options(std::max(m, n) + 5)), full) << m << "×" << n;
  }
}

TEST_P(DtwKernels, NarrowerBandsNeverCostLess) {
  std::mt19937 rng(5);
  const auto a = random_features(90, rng), b = random_features(70, rng);
  double wider = dtw_cost(a, b, options());
  for (int band : {60, 30, 10, 3, 1, 0}) {
    const double cost = dtw_cost(a, b, options(band));
    EXPECT_GE(cost, wider) << "band " << band;
    EXPECT_TRUE(std::isfinite(cost)) << "band " << band << " must still contain a path";
    wider = cost;
  }
}

TEST(DtwBand, ZeroBandOnEqualLengthsIsTheDiagonal) {
  const auto a = line({0, 1, 2, 3}), b = line({0, 0, 1, 2});
  // Along the diagonal: 0 + 1 + 1 + 1 = 3; the full matrix pairs 1-1, 2-2 and pays only 3-2.
  EXPECT_EQ(dtw_cost(a, b, with(DtwKernel::best, 0)), 3.0);
  EXPECT_EQ(dtw_cost(a, b), 1.0);
  EXPECT_TRUE(dtw_cell_in_band(2, 2, 4, 4, 0));
  EXPECT_FALSE(dtw_cell_in_band(2, 3, 4, 4, 0));
  // Unequal lengths: the band follows the scaled diagonal (i = 2j for 9 × 5).
  EXPECT_TRUE(dtw_cell_in_band(8, 4, 9, 5, 1));
  EXPECT_TRUE(dtw_cell_in_band(4, 2, 9, 5, 1));
  EXPECT_FALSE(dtw_cell_in_band(8, 0, 9, 5, 2));
}

// ---- Early abandoning ------------------------------------------------------------------------

TEST_P(DtwKernels, AbandonsExactlyWhenTheCostExceedsTheBound) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 100; ++trial) {
    const auto a = random_features(20 + trial % 37, rng), b = random_features(45, rng);
    const int band = trial % 2 == 0 ? -1 : 6;
    const double cost = dtw_cost(a, b, options(band));
    for (double factor : {0.0, 0.3, 0.9, 0.999, 1.0, 1.001, 2.0}) {
      const double bound = factor * cost;
      const double bounded = dtw_cost(a, b, options(band, bound));
      if (cost > bound) {
        EXPECT_EQ(bounded, kInfinity) << "bound " << factor << "·cost";
      } else {
        EXPECT_EQ(bounded, cost) << "bound " << factor << "·cost";
      }
    }
  }
}

TEST_P(DtwKernels, BestMatchPicksTheWinnerOfAFullScan) {
  const auto observed = compute_features(testing::jittered(testing::towel_contour(128, 6), 1, 1));
  std::vector<ContourFeatures> candidates;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> warp(-40, 40);
  for (int k = 0; k < 32; ++k) {
    candidates.push_back(compute_features(testing::towel_contour(120 + k % 9, warp(rng))));
  }
  candidates.push_back(candidates[5]);  // a tie: the first of the two must win
  int winner = -1;
  double winning = kInfinity;
  for (size_t k = 0; k < candidates.size(); ++k) {
    const double cost = dtw_cost(candidates[k], observed, options());
    if (cost < winning) winner = static_cast<int>(k), winning = cost;
  }
  const auto best = best_match(observed, candidates, options());
  EXPECT_EQ(best.index, winner);
  EXPECT_EQ(best.cost, winning);
  const auto banded = best_match(observed, candidates, options(10));
  EXPECT_GE(banded.cost, winning);
  EXPECT_EQ(best_match(observed, candidates, options(-1, winning * 0.5)).index, -1);
  EXPECT_EQ(best_match(observed, candidates, options(-1, winning)).index, winner);
  EXPECT_EQ(best_match(observed, std::span<const ContourFeatures>{}, options()).index, -1);
  std::vector<const ContourFeatures*> pointers;
  for (const auto& c : candidates) pointers.push_back(&c);
  const auto by_pointer = best_match(observed, pointers, options());
  EXPECT_EQ(by_pointer.index, winner);
  EXPECT_EQ(by_pointer.cost, winning);
}

// ---- Alignment path --------------------------------------------------------------------------

TEST_P(DtwKernels, AlignmentPathIsAnchoredMonotoneCompleteAndCostsTheCost) {
  std::mt19937 rng(19);
  DtwWorkspace workspace;
  for (auto [m, n, band] : {std::tuple{30, 30, -1}, {30, 47, -1}, {64, 20, 3}, {1, 5, -1}}) {
    const auto a = random_features(m, rng), b = random_features(n, rng);
    DtwOptions opts = options(band);
    const auto alignment = dtw_align(a, b, opts, &workspace);
    EXPECT_EQ(alignment.cost, dtw_cost(a, b, opts, &workspace));
    ASSERT_FALSE(alignment.path.empty());
    EXPECT_EQ(alignment.path.front(), std::pair(0, 0));
    EXPECT_EQ(alignment.path.back(), std::pair(m - 1, n - 1));
    double along = 0;
    for (size_t k = 0; k < alignment.path.size(); ++k) {
      const auto [i, j] = alignment.path[k];
      EXPECT_TRUE(dtw_cell_in_band(i, j, m, n, band)) << i << "," << j;
      double s = 0;
      for (int f = 0; f < 6; ++f) s += std::pow(double(a.at(i, f)) - b.at(j, f), 2);
      along += std::sqrt(s);
      if (k == 0) continue;
      const int di = i - alignment.path[k - 1].first, dj = j - alignment.path[k - 1].second;
      EXPECT_TRUE((di == 1 && dj == 0) || (di == 0 && dj == 1) || (di == 1 && dj == 1))
          << "step " << di << "," << dj << " at " << k;
    }
    EXPECT_NEAR(along, alignment.cost, 2e-6 * along);
  }
}

TEST(DtwAlign, HandCaseFollowsTheDiagonalOnTies) {
  const auto alignment = dtw_align(line({0, 1, 2}), line({0, 2, 2}));
  EXPECT_EQ(alignment.cost, 1.0);
  const std::vector<std::pair<int, int>> expected = {{0, 0}, {1, 1}, {2, 2}};
  EXPECT_EQ(alignment.path, expected);
  const auto stretched = dtw_align(line({0, 1, 2, 3}), line({0, 0, 0, 1, 2, 3, 3}));
  const std::vector<std::pair<int, int>> stretch = {{0, 0}, {0, 1}, {0, 2}, {1, 3},
                                                    {2, 4}, {3, 5}, {3, 6}};
  EXPECT_EQ(stretched.path, stretch);
}

TEST(DtwAlign, IdenticalContoursAlignOnTheDiagonal) {
  const auto theta = compute_features(testing::towel_contour(100));
  const auto alignment = dtw_align(theta, theta);
  EXPECT_EQ(alignment.cost, 0.0);
  ASSERT_EQ(alignment.path.size(), 100u);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(alignment.path[k], std::pair(k, k));
}

// ---- Behaviour on contours -------------------------------------------------------------------

TEST(DtwContours, CostGrowsWithWarpAmplitude) {
  const auto observed = compute_features(testing::towel_contour(200));
  double previous = 0;
  for (double warp_px : {1.0, 2.0, 4.0, 8.0, 16.0, 32.0}) {
    const double cost = dtw_cost(compute_features(testing::towel_contour(200, warp_px)), observed);
    EXPECT_GT(cost, previous) << "warp " << warp_px << " px";
    previous = cost;
  }
}

TEST(DtwContours, CostGrowsWithPixelNoise) {
  const auto clean = testing::towel_contour(200);
  const auto observed = compute_features(clean);
  double previous = 0;
  for (double sigma_px : {0.1, 0.3, 1.0, 3.0}) {
    double cost = 0;  // mean over seeds: one noise draw can be lucky
    for (unsigned seed = 1; seed <= 5; ++seed) {
      cost += dtw_cost(compute_features(testing::jittered(clean, sigma_px, seed)), observed) / 5;
    }
    EXPECT_GT(cost, previous) << "σ " << sigma_px << " px";
    previous = cost;
  }
}

TEST(DtwContours, CostPerPointIsStableUnderResamplingDensity) {
  const int m = 150;
  const auto shape_m = compute_features(testing::towel_contour(m));
  const auto shape_2m = compute_features(testing::towel_contour(2 * m));
  const double warped_m = dtw_cost(compute_features(testing::towel_contour(m, 12)), shape_m) / m;
  const double warped_2m =
      dtw_cost(compute_features(testing::towel_contour(2 * m, 12)), shape_2m) / (2 * m);
  EXPECT_NEAR(warped_2m / warped_m, 1.0, 0.15);
  // The same shape at both densities costs only its sampling offset: every other point of the
  // 2M contour lies half a spacing h from the nearest point of the M one, so position alone
  // costs ≈ h/4 per point; the derivative features add almost nothing.
  const auto contour_m = testing::towel_contour(m);
  double length = 0;
  for (int i = 1; i < m; ++i) length += (contour_m[i] - contour_m[i - 1]).norm();
  const double h = length / (m - 1);
  const double across = dtw_cost(shape_m, shape_2m) / (2 * m);
  EXPECT_GT(across, 0.2 * h);
  EXPECT_LT(across, 0.27 * h);
  EXPECT_LT(across, 0.4 * warped_m);
}

TEST(Dtw, RefusesEmptyContours) {
  const ContourFeatures empty;
  EXPECT_THROW(dtw_cost(empty, line({1})), std::invalid_argument);
  EXPECT_THROW(dtw_align(line({1}), empty), std::invalid_argument);
  ContourFeatures unpadded = line({1, 2});
  unpadded.stride = 2;
  EXPECT_THROW(dtw_cost(unpadded, line({1})), std::invalid_argument);
}

TEST(DtwReference, HandCase) {
  EXPECT_EQ(dtw_cost_reference(line({0, 1, 2}), line({0, 2, 2})), 1.0);
}

}  // namespace
}  // namespace unfurl::align
