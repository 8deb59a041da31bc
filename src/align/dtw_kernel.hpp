// The DTW cost recurrence shared by the scalar, AVX2 and AVX-512 kernels. Internal to the align
// module. Deliberately free of Eigen: the AVX-512 kernel's translation unit must not include
// Eigen (GCC bug 105593 raises -Werror=uninitialized in the AVX-512 headers).
//
// D(i, j) = c(i, j) + min(D(i−1, j), D(i, j−1), D(i−1, j−1)), D(−1, −1) = 0, every other cell
// outside the matrix or the band +inf; row i covers columns [row_lo[i], row_hi[i]], both
// non-decreasing in i (true for the full matrix and for the scaled Sakoe-Chiba band).
//
// The vector kernels work on strips of L rows (L = 8 for AVX2, 16 for AVX-512): lane r holds
// row i0 + r, and on step t every lane advances one column, lane r being at column t − r (a
// skewed wavefront). Then
//   D(i0 + r − 1, t − r)     = lane r − 1 of step t − 1   ("up": the previous step shifted up
//                                                          one lane, lane 0 from the row above
//                                                          the strip),
//   D(i0 + r, t − r − 1)     = lane r of step t − 1       ("left"),
//   D(i0 + r − 1, t − r − 1) = "up" of step t − 1         ("diagonal"),
// so the first contour's features stay in registers for the whole strip and memory traffic per
// step is the second contour's features (stored reversed: the lanes' points j = t − r are then
// contiguous at b_reversed[n − 1 − t + r]) and one value of the boundary row in and out: the
// row above the strip is read at column t by lane 0 and overwritten, L − 1 columns behind, by
// lane L − 1 with the strip's last row. Cells outside a row's range get c = +inf, so D = +inf.
//
// Per-cell arithmetic, identical in every kernel and in dtw_align (explicit fused multiply-adds
// in a fixed order, so that the compiler's own contraction of a·b + c cannot make them differ):
//   s = d0·d0; s = fma(d1, d1, s); … ; s = fma(d5, d5, s); c = sqrt(s);
//   D = c + min(min(up, left), diagonal)
#pragma once

#include <cmath>

namespace unfurl::align::detail {

constexpr int kFeatures = 6;
// Slack in floats around feature arrays and buffers (one AVX-512 register).
constexpr int kVectorSlack = 16;

struct DtwKernelArgs {
  const float* a[kFeatures] = {};  // a[f][i], readable up to m + kVectorSlack
  // b point j at b_reversed[f][n − 1 − j], readable from −kVectorSlack to n + kVectorSlack
  const float* b_reversed[kFeatures] = {};
  int m = 0, n = 0;
  // Column range of row i, for i < m + kVectorSlack (rows ≥ m: row_lo > row_hi).
  const int* row_lo = nullptr;
  const int* row_hi = nullptr;
  // n + 1 floats, writable from −2·kVectorSlack to n + kVectorSlack; contents on entry
  // irrelevant. The scalar kernel uses it, and the following n + 1 floats, as its two rows.
  float* boundary = nullptr;
  float abandon_above = INFINITY;  // +inf: never abandon
};

// Each returns D(m − 1, n − 1), or +inf once every cell of a row exceeds abandon_above (every
// path visits every row, and D only grows along a path).
float dtw_kernel_scalar(const DtwKernelArgs& args);
float dtw_kernel_avx2(const DtwKernelArgs& args);
float dtw_kernel_avx512(const DtwKernelArgs& args);
bool cpu_has_avx512();

inline float cell_cost(const float* const a[kFeatures], int i, const float* const b[kFeatures],
                       int jb) {
  const float d0 = a[0][i] - b[0][jb];
  float s = d0 * d0;
  for (int f = 1; f < kFeatures; ++f) {
    const float d = a[f][i] - b[f][jb];
    s = std::fma(d, d, s);
  }
  return std::sqrt(s);
}

}  // namespace unfurl::align::detail
