// The row-strip recurrence of dtw_kernel.hpp with 8 rows per AVX2 register (the build's
// baseline ISA, -march=x86-64-v3).
#include <immintrin.h>

#include <algorithm>

#include "dtw_kernel.hpp"

namespace unfurl::align::detail {
namespace {

template <bool kAbandon>
float strips(const DtwKernelArgs& args) {
  constexpr int L = 8;
  const int m = args.m, n = args.n;
  float* boundary = args.boundary;
  std::fill(boundary - 2 * kVectorSlack, boundary + n + kVectorSlack, INFINITY);
  const __m256 infinity = _mm256_set1_ps(INFINITY);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i shift_up = _mm256_setr_epi32(0, 0, 1, 2, 3, 4, 5, 6);
  const __m256i one = _mm256_set1_epi32(1);
  const __m256 bound = _mm256_set1_ps(args.abandon_above);
  __m256 last = infinity;
  for (int i0 = 0; i0 < m; i0 += L) {
    __m256 a[kFeatures];
    for (int f = 0; f < kFeatures; ++f) a[f] = _mm256_loadu_ps(args.a[f] + i0);
    const __m256i lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(args.row_lo + i0));
    const __m256i hi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(args.row_hi + i0));
    const int last_lane = std::min(L, m - i0) - 1;
    const int t_begin = args.row_lo[i0];
    const int t_end = args.row_hi[i0 + last_lane] + last_lane;
    // Lane 0 of the diagonal neighbour at t_begin is D(i0 − 1, t_begin − 1); for the first
    // strip the virtual D(−1, −1) = 0 that starts the path.
    const float corner = i0 == 0 ? 0.0f : t_begin > 0 ? boundary[t_begin - 1] : INFINITY;
    __m256 up_previous = _mm256_blend_ps(infinity, _mm256_set1_ps(corner), 0x01);
    __m256 previous = infinity;
    __m256 row_min = infinity;
    __m256i column = _mm256_sub_epi32(_mm256_set1_epi32(t_begin), lane);
    for (int t = t_begin; t <= t_end; ++t) {
      const int offset = n - 1 - t;
      __m256 d = _mm256_sub_ps(a[0], _mm256_loadu_ps(args.b_reversed[0] + offset));
      __m256 s = _mm256_mul_ps(d, d);
      for (int f = 1; f < kFeatures; ++f) {
        d = _mm256_sub_ps(a[f], _mm256_loadu_ps(args.b_reversed[f] + offset));
        s = _mm256_fmadd_ps(d, d, s);
      }
      const __m256i outside =
          _mm256_or_si256(_mm256_cmpgt_epi32(lo, column), _mm256_cmpgt_epi32(column, hi));
      const __m256 c = _mm256_blendv_ps(_mm256_sqrt_ps(s), infinity, _mm256_castsi256_ps(outside));
      const __m256 up = _mm256_blend_ps(_mm256_permutevar8x32_ps(previous, shift_up),
                                        _mm256_broadcast_ss(boundary + t), 0x01);
      const __m256 value =
          _mm256_add_ps(c, _mm256_min_ps(_mm256_min_ps(up, previous), up_previous));
      // Lane L − 1 is D(i0 + L − 1, t − L + 1), the next strip's row above.
      // (A masked store would do, but vmaskmovps stores are microcoded and slow on AMD.)
      const __m128 upper = _mm256_extractf128_ps(value, 1);
      _mm_store_ss(boundary + t - L + 1, _mm_shuffle_ps(upper, upper, 3));
      if constexpr (kAbandon) row_min = _mm256_min_ps(row_min, value);
      up_previous = up;
      previous = value;
      column = _mm256_add_epi32(column, one);
    }
    last = previous;
    if constexpr (kAbandon) {
      const int rows = (1 << (last_lane + 1)) - 1;
      if (_mm256_movemask_ps(_mm256_cmp_ps(row_min, bound, _CMP_GT_OQ)) & rows) return INFINITY;
    }
  }
  alignas(32) float lanes[L];
  _mm256_store_ps(lanes, last);
  return lanes[(m - 1) % L];
}

}  // namespace

float dtw_kernel_avx2(const DtwKernelArgs& args) {
  return args.abandon_above < INFINITY ? strips<true>(args) : strips<false>(args);
}

}  // namespace unfurl::align::detail
