// The anti-diagonal recurrence of dtw_kernel.hpp, 16 cells per AVX-512 register. AVX-512 is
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

UNFURL_AVX512 inline __m512 cells16(const DtwKernelArgs& args, int i, int b_offset,
                                    const float* previous, const float* before) {
  __m512 d = _mm512_sub_ps(_mm512_loadu_ps(args.a[0] + i),
                           _mm512_loadu_ps(args.b_reversed[0] + b_offset + i));
  __m512 s = _mm512_mul_ps(d, d);
  for (int f = 1; f < kFeatures; ++f) {
    d = _mm512_sub_ps(_mm512_loadu_ps(args.a[f] + i),
                      _mm512_loadu_ps(args.b_reversed[f] + b_offset + i));
    s = _mm512_fmadd_ps(d, d, s);
  }
  const __m512 up = _mm512_loadu_ps(previous + i);
  const __m512 left = _mm512_loadu_ps(previous + i + 1);
  const __m512 diagonal = _mm512_loadu_ps(before + i);
  return _mm512_add_ps(_mm512_sqrt_ps(s), _mm512_min_ps(_mm512_min_ps(up, left), diagonal));
}

template <bool kAbandon>
UNFURL_AVX512 float run(const DtwKernelArgs& args) {
  const int m = args.m, n = args.n, last = m + n - 2;
  for (float* row : args.rows) std::fill(row, row + m + 2 + kVectorSlack, INFINITY);
  args.rows[0][1] = cell_cost(args.a, 0, args.b_reversed, n - 1);
  float previous_min = args.rows[0][1];
  const __m512 infinity = _mm512_set1_ps(INFINITY);
  for (int k = 1; k <= last; ++k) {
    float* current = args.rows[k % 3];
    const float* previous = args.rows[(k + 2) % 3];
    const float* before = args.rows[(k + 1) % 3];
    const int lo = args.lo[k], hi = args.hi[k], b_offset = n - 1 - k;
    __m512 minimum = infinity;
    int i = lo;
    for (; i + 16 <= hi + 1; i += 16) {
      const __m512 d = cells16(args, i, b_offset, previous, before);
      _mm512_storeu_ps(current + i + 1, d);
      if constexpr (kAbandon) minimum = _mm512_min_ps(minimum, d);
    }
    if (i <= hi) {
      const __m512 d = cells16(args, i, b_offset, previous, before);
      _mm512_storeu_ps(current + i + 1, d);
      if constexpr (kAbandon) {
        const __mmask16 valid = static_cast<__mmask16>((1u << (hi + 1 - i)) - 1u);
        minimum = _mm512_mask_min_ps(minimum, valid, minimum, d);
      }
    }
    current[lo] = INFINITY;
    current[hi + 2] = INFINITY;
    if constexpr (kAbandon) {
      const float diagonal_min = _mm512_reduce_min_ps(minimum);
      if (diagonal_min > args.abandon_above && previous_min > args.abandon_above) return INFINITY;
      previous_min = diagonal_min;
    }
  }
  return args.rows[last % 3][m];
}

}  // namespace

UNFURL_AVX512 float dtw_kernel_avx512(const DtwKernelArgs& args) {
  return args.abandon_above < INFINITY ? run<true>(args) : run<false>(args);
}

bool cpu_has_avx512() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
}

}  // namespace unfurl::align::detail
