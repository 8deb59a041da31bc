// Dynamic time warping of two contours (§IV-C): the minimum over monotone alignment paths from
// (0, 0) to (M − 1, M' − 1) — both ends anchored, at the grippers — with steps (1,0), (0,1),
// (1,1), of the sum over the path's cells of ‖θ(p) − θ(q)‖ (Euclidean norm of the weighted
// feature difference, contour_features.hpp).
//
// Speed: the cost is computed in float on strips of 16 (AVX-512) or 8 (AVX2) rows at once, one
// row per register lane advancing as a skewed wavefront, so that the first contour's features
// stay in registers and memory traffic per step is the second contour's features and one
// boundary value (src/align/dtw_kernel.hpp). Buffers of O(M') floats live in a workspace that
// only grows: nothing is allocated per call once it has grown. O(M·M') time (O(M·band) with a
// band), O(M + M') memory. The AVX-512 kernel is chosen at run time when the CPU has it.
//
// Exactness: every kernel (scalar, AVX2, AVX-512) and dtw_align's row-by-row pass perform the
// same float operations per cell in the same order (explicit FMAs, dtw_kernel.hpp), so they return
// bit-identical costs; dtw_cost_reference (double) agrees to float rounding.
//
// Threading: the functions are reentrant; without a caller's workspace each thread uses its own
// thread_local one.
//
// Example usage:
//   align::DtwWorkspace workspace;
//   const auto best = align::best_match(observed, predicted_contours, {}, &workspace);
//   const auto alignment = align::dtw_align(predicted_contours[best.index], observed);
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "unfurl/align/contour_features.hpp"

namespace unfurl::align {

// Which implementation runs the cost recurrence. All give identical results.
enum class DtwKernel {
  best,    // AVX-512 when the CPU supports it, else AVX2
  avx512,  // requires dtw_kernel_supported(DtwKernel::avx512)
  avx2,    // the build's baseline (-march=x86-64-v3)
  scalar,  // the same recurrence one cell at a time, row by row
};
const char* to_string(DtwKernel kernel);
bool dtw_kernel_supported(DtwKernel kernel);

struct DtwOptions {
  // Sakoe-Chiba half-width: cell (i, j) of an M×M' matrix is evaluated when
  // |i·(M' − 1) − j·(M − 1)| ≤ band · max(M − 1, M' − 1), i.e. j is within `band` cells of the
  // diagonal scaled to the two lengths (cells counted along the shorter contour). When the
  // lengths differ a band of 0 is widened to 1, the narrowest that always contains a path.
  // band ≥ min(M, M') − 1 covers the whole matrix and gives exactly the full-matrix result.
  // < 0: the full matrix.
  int band = -1;
  // Early abandoning: once every cell of a row exceeds this (every path visits every row and
  // costs only grow along a path), the cost is returned as +inf. The vector kernels check once
  // per strip of 8 or 16 rows.
  // The result is +inf exactly when the (float) cost exceeds the bound.
  double abandon_above = std::numeric_limits<double>::infinity();
  DtwKernel kernel = DtwKernel::best;
};

// Buffers reused between calls (grow-only). Not shareable between threads.
class DtwWorkspace {
 public:
  DtwWorkspace() = default;

 private:
  friend struct DtwWorkspaceAccess;
  std::vector<float> b_reversed_;     // the second contour's features, reversed
  std::vector<float> boundary_;       // the kernels' row buffer(s)
  std::vector<int> row_lo_, row_hi_;  // the band's column range per row
  std::vector<float> matrix_;         // dtw_align's full cost table
};

// The DTW cost of §IV-C, or +inf when it exceeds options.abandon_above. Both contours
// need ≥ 1 point (throws std::invalid_argument otherwise). Symmetric: dtw_cost(a, b) ==
// dtw_cost(b, a) exactly.
double dtw_cost(const ContourFeatures& a, const ContourFeatures& b, const DtwOptions& options = {},
                DtwWorkspace* workspace = nullptr);

struct DtwAlignment {
  double cost = 0;  // equals dtw_cost(a, b, options with no abandoning) exactly
  // (i in a, j in b) from (0, 0) to (M − 1, M' − 1); each step is (1,0), (0,1) or (1,1). Where
  // several predecessors are equally good the diagonal step is taken.
  std::vector<std::pair<int, int>> path;
};

// Cost and path. Keeps the whole M×M' table (M·M' floats in the workspace) and runs one cell at
// a time — slower than dtw_cost; use it for the chosen candidates only. Ignores abandon_above.
DtwAlignment dtw_align(const ContourFeatures& a, const ContourFeatures& b,
                       const DtwOptions& options = {}, DtwWorkspace* workspace = nullptr);

struct BestMatch {
  int index = -1;  // into candidates; -1 when there is none or all exceed options.abandon_above
  double cost = std::numeric_limits<double>::infinity();
};

// The candidate with the lowest dtw_cost(candidate, observed), scoring them in order and
// abandoning each against the best cost so far (and options.abandon_above). The winner and its
// cost are those of scoring every candidate fully; ties go to the lowest index.
BestMatch best_match(const ContourFeatures& observed, std::span<const ContourFeatures> candidates,
                     const DtwOptions& options = {}, DtwWorkspace* workspace = nullptr);
// The same over candidates held elsewhere (e.g. a cache of predicted contours); none may be null.
BestMatch best_match(const ContourFeatures& observed,
                     std::span<const ContourFeatures* const> candidates,
                     const DtwOptions& options = {}, DtwWorkspace* workspace = nullptr);

// Whether cell (i, j) of an m×n matrix lies inside DtwOptions::band (band < 0: always).
bool dtw_cell_in_band(int i, int j, int m, int n, int band);

}  // namespace unfurl::align
