// The row-strip recurrence of dtw_kernel.hpp with 16 rows per AVX-512 register. AVX-512 is
// enabled per function (the build targets x86-64-v3) and chosen at run time by
// cpu_has_avx512(); this translation unit includes no Eigen (see dtw_kernel.hpp).
//
// GCC 12's AVX-512 intrinsics pass _mm512_undefined_ps() (a self-initialised variable) as the
// pass-through of unmasked operations, which -Werror=maybe-uninitialized flags once they are
// inlined (GCC bug 105593). The warning is located in the header, so silencing it for the
// header alone keeps it on for our code.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop

#include <algorithm>

#include "dtw_kernel.hpp"

#define UNFURL_AVX512 __attribute__((target("avx512f,avx512vl,avx512bw,avx512dq")))

namespace unfurl::align::detail {
namespace {

template <bool kAbandon>
UNFURL_AVX512 float strips(const DtwKernelArgs& args) {
  constexpr int L = 16;
  const int m = args.m, n = args.n;
  float* boundary = args.boundary;
  std::fill(boundary - 2 * kVectorSlack, boundary + n + kVectorSlack, INFINITY);
  const __m512 infinity = _mm512_set1_ps(INFINITY);
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512 bound = _mm512_set1_ps(args.abandon_above);
  __m512 last = infinity;
  for (int i0 = 0; i0 < m; i0 += L) {
    __m512 a[kFeatures];
    for (int f = 0; f < kFeatures; ++f) a[f] = _mm512_loadu_ps(args.a[f] + i0);
    const __m512i lo = _mm512_loadu_si512(args.row_lo + i0);
    const __m512i hi = _mm512_loadu_si512(args.row_hi + i0);
    const int last_lane = std::min(L, m - i0) - 1;
    const int t_begin = args.row_lo[i0];
    const int t_end = args.row_hi[i0 + last_lane] + last_lane;
    __m512 previous = infinity;
    float before_first = i0 == 0 ? 0.0f : t_begin > 0 ? boundary[t_begin - 1] : INFINITY;
    __m512 up_previous = _mm512_mask_mov_ps(infinity, 1, _mm512_set1_ps(before_first));
    __m512 row_min = infinity;
    __m512i column = _mm512_sub_epi32(_mm512_set1_epi32(t_begin), lane);
    const __m512i one = _mm512_set1_epi32(1);
    for (int t = t_begin; t <= t_end; ++t) {
      const int offset = n - 1 - t;
      __m512 d = _mm512_sub_ps(a[0], _mm512_loadu_ps(args.b_reversed[0] + offset));
      __m512 s = _mm512_mul_ps(d, d);
      for (int f = 1; f < kFeatures; ++f) {
        d = _mm512_sub_ps(a[f], _mm512_loadu_ps(args.b_reversed[f] + offset));
        s = _mm512_fmadd_ps(d, d, s);
      }
      const __mmask16 valid =
          _mm512_cmpge_epi32_mask(column, lo) & _mm512_cmple_epi32_mask(column, hi);
      const __m512 c = _mm512_mask_blend_ps(valid, infinity, _mm512_sqrt_ps(s));
      const __m512 up = _mm512_castsi512_ps(_mm512_alignr_epi32(
          _mm512_castps_si512(previous), _mm512_castps_si512(_mm512_set1_ps(boundary[t])), 15));
      const __m512 value =
          _mm512_add_ps(c, _mm512_min_ps(_mm512_min_ps(up, previous), up_previous));
      const __m128 upper = _mm512_extractf32x4_ps(value, 3);
      _mm_store_ss(boundary + t - L + 1, _mm_shuffle_ps(upper, upper, 3));
      if constexpr (kAbandon) row_min = _mm512_min_ps(row_min, value);
      up_previous = up;
      previous = value;
      column = _mm512_add_epi32(column, one);
    }
    last = previous;
    if constexpr (kAbandon) {
      const __mmask16 rows = static_cast<__mmask16>((1u << (last_lane + 1)) - 1u);
      if (_mm512_mask_cmp_ps_mask(rows, row_min, bound, _CMP_GT_OQ)) return INFINITY;
    }
  }
  alignas(64) float lanes[L];
  _mm512_store_ps(lanes, last);
  return lanes[(m - 1) % L];
}

}  // namespace

UNFURL_AVX512 float dtw_kernel_avx512(const DtwKernelArgs& args) {
  return args.abandon_above < INFINITY ? strips<true>(args) : strips<false>(args);
}

bool cpu_has_avx512() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
}

}  // namespace unfurl::align::detail
