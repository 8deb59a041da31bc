// The anti-diagonal recurrence of dtw_kernel.hpp, 8 cells per AVX2 register (the build's
// baseline ISA, -march=x86-64-v3).
#include <immintrin.h>

#include <algorithm>

#include "dtw_kernel.hpp"

namespace unfurl::align::detail {
namespace {

// Cells i .. i+7 of one anti-diagonal; returns their D values (the caller masks lanes past hi).
inline __m256 cells8(const DtwKernelArgs& args, int i, int b_offset, const float* previous,
                     const float* before) {
  __m256 d = _mm256_sub_ps(_mm256_loadu_ps(args.a[0] + i),
                           _mm256_loadu_ps(args.b_reversed[0] + b_offset + i));
  __m256 s = _mm256_mul_ps(d, d);
  for (int f = 1; f < kFeatures; ++f) {
    d = _mm256_sub_ps(_mm256_loadu_ps(args.a[f] + i),
                      _mm256_loadu_ps(args.b_reversed[f] + b_offset + i));
    s = _mm256_fmadd_ps(d, d, s);
  }
  const __m256 up = _mm256_loadu_ps(previous + i);
  const __m256 left = _mm256_loadu_ps(previous + i + 1);
  const __m256 diagonal = _mm256_loadu_ps(before + i);
  return _mm256_add_ps(_mm256_sqrt_ps(s), _mm256_min_ps(_mm256_min_ps(up, left), diagonal));
}

inline float horizontal_min(__m256 v) {
  __m128 x = _mm_min_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  x = _mm_min_ps(x, _mm_movehl_ps(x, x));
  x = _mm_min_ss(x, _mm_shuffle_ps(x, x, 1));
  return _mm_cvtss_f32(x);
}

template <bool kAbandon>
float run(const DtwKernelArgs& args) {
  const int m = args.m, n = args.n, last = m + n - 2;
  for (float* row : args.rows) std::fill(row, row + m + 2 + kVectorSlack, INFINITY);
  args.rows[0][1] = cell_cost(args.a, 0, args.b_reversed, n - 1);
  float previous_min = args.rows[0][1];
  const __m256 infinity = _mm256_set1_ps(INFINITY);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (int k = 1; k <= last; ++k) {
    float* current = args.rows[k % 3];
    const float* previous = args.rows[(k + 2) % 3];
    const float* before = args.rows[(k + 1) % 3];
    const int lo = args.lo[k], hi = args.hi[k], b_offset = n - 1 - k;
    __m256 minimum = infinity;
    int i = lo;
    for (; i + 8 <= hi + 1; i += 8) {
      const __m256 d = cells8(args, i, b_offset, previous, before);
      _mm256_storeu_ps(current + i + 1, d);
      if constexpr (kAbandon) minimum = _mm256_min_ps(minimum, d);
    }
    if (i <= hi) {
      const __m256 d = cells8(args, i, b_offset, previous, before);
      _mm256_storeu_ps(current + i + 1, d);
      if constexpr (kAbandon) {
        const __m256 valid =
            _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(hi + 1 - i), lane));
        minimum = _mm256_min_ps(minimum, _mm256_blendv_ps(infinity, d, valid));
      }
    }
    current[lo] = INFINITY;
    current[hi + 2] = INFINITY;
    if constexpr (kAbandon) {
      const float diagonal_min = horizontal_min(minimum);
      if (diagonal_min > args.abandon_above && previous_min > args.abandon_above) return INFINITY;
      previous_min = diagonal_min;
    }
  }
  return args.rows[last % 3][m];
}

}  // namespace

float dtw_kernel_avx2(const DtwKernelArgs& args) {
  return args.abandon_above < INFINITY ? run<true>(args) : run<false>(args);
}

}  // namespace unfurl::align::detail
