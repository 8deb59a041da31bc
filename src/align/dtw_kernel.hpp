// The DTW cost recurrence over anti-diagonals, shared by the scalar, AVX2 and AVX-512 kernels.
// Internal to the align module. Deliberately free of Eigen: the AVX-512 kernel's translation
// unit must not include Eigen (GCC bug 105593 raises -Werror=uninitialized in the AVX-512
// headers when Eigen is compiled with them).
//
// Layout. Cell (i, j) lies on anti-diagonal k = i + j and is stored at index i + 1 of that
// diagonal's buffer (index 0 stands for i = −1). D(i, j) = c(i, j) + min(D(i−1, j), D(i, j−1),
// D(i−1, j−1)) reads diagonal k−1 at indices i and i + 1 and diagonal k−2 at index i. The
// second contour is stored reversed, so that for fixed k its point j = k − i is at
// b_reversed[n − 1 − k + i], contiguous in i like the first contour's point i.
//
// Invariants the kernels keep: diagonal k covers i ∈ [lo[k], hi[k]], with lo and hi
// non-decreasing and rising by at most 1 per diagonal (true for the full matrix and for the
// scaled Sakoe-Chiba band); after diagonal k is written its buffer holds +inf at indices lo[k]
// and hi[k] + 2, which are exactly the out-of-range neighbours diagonals k+1 and k+2 read.
// Vector kernels write whole registers past hi[k] + 1 (garbage never read).
//
// Per-cell arithmetic, identical in every kernel (explicit fused multiply-adds in a fixed order,
// so that the compiler's own contraction of a·b + c cannot make kernels differ):
//   s = d0·d0; s = fma(d1, d1, s); … ; s = fma(d5, d5, s); c = sqrt(s);
//   D = c + min(min(up, left), diag)
#pragma once

#include <cmath>

namespace unfurl::align::detail {

constexpr int kFeatures = 6;
// Floats of slack after each feature array and each diagonal buffer (one AVX-512 register).
constexpr int kVectorSlack = 16;

struct DtwKernelArgs {
  const float* a[kFeatures] = {};           // a[f][i], readable up to m + kVectorSlack
  const float* b_reversed[kFeatures] = {};  // b point j at b_reversed[f][n − 1 − j], + slack
  int m = 0, n = 0;
  const int* lo = nullptr;  // per anti-diagonal k ∈ [0, m + n − 2]
  const int* hi = nullptr;
  float* rows[3] = {};             // each m + 2 + kVectorSlack floats; contents on entry irrelevant
  float abandon_above = INFINITY;  // +inf: never abandon
};

// Each returns D(m − 1, n − 1), or +inf when abandoned.
float dtw_kernel_scalar(const DtwKernelArgs& args);
float dtw_kernel_avx2(const DtwKernelArgs& args);
float dtw_kernel_avx512(const DtwKernelArgs& args);
bool cpu_has_avx512();

inline float cell_cost(const float* const a[kFeatures], int i, const float* const b[kFeatures],
                       int jr) {
  const float d0 = a[0][i] - b[0][jr];
  float s = d0 * d0;
  for (int f = 1; f < kFeatures; ++f) {
    const float d = a[f][i] - b[f][jr];
    s = std::fma(d, d, s);
  }
  return std::sqrt(s);
}

}  // namespace unfurl::align::detail
