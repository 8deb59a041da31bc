// The anti-diagonal recurrence of dtw_kernel.hpp one cell at a time: the kernels' common
// specification in float, and the fallback for short diagonals' benefit of nothing.
#include <algorithm>

#include "dtw_kernel.hpp"

namespace unfurl::align::detail {

float dtw_kernel_scalar(const DtwKernelArgs& args) {
  const int m = args.m, n = args.n, last = m + n - 2;
  for (float* row : args.rows) std::fill(row, row + m + 2 + kVectorSlack, INFINITY);
  args.rows[0][1] = cell_cost(args.a, 0, args.b_reversed, n - 1);
  float previous_min = args.rows[0][1];
  for (int k = 1; k <= last; ++k) {
    float* current = args.rows[k % 3];
    const float* previous = args.rows[(k + 2) % 3];
    const float* before = args.rows[(k + 1) % 3];
    const int lo = args.lo[k], hi = args.hi[k], b_offset = n - 1 - k;
    float diagonal_min = INFINITY;
    for (int i = lo; i <= hi; ++i) {
      const float c = cell_cost(args.a, i, args.b_reversed, b_offset + i);
      const float d = c + std::min(std::min(previous[i], previous[i + 1]), before[i]);
      current[i + 1] = d;
      diagonal_min = std::min(diagonal_min, d);
    }
    current[lo] = INFINITY;
    current[hi + 2] = INFINITY;
    if (diagonal_min > args.abandon_above && previous_min > args.abandon_above) return INFINITY;
    previous_min = diagonal_min;
  }
  return args.rows[last % 3][m];
}

}  // namespace unfurl::align::detail
