// The recurrence of dtw_kernel.hpp row by row, one cell at a time, in float: the vector
// kernels' bit-exact specification (the double version is dtw_reference.cpp).
#include <algorithm>

#include "dtw_kernel.hpp"

namespace unfurl::align::detail {

float dtw_kernel_scalar(const DtwKernelArgs& args) {
  const int m = args.m, n = args.n;
  // D(i, j) at row[j + 1]; index 0 stands for j = −1. Before row 0, above[0] is D(−1, −1) = 0.
  float* above = args.boundary;
  float* row = args.boundary + n + 1;
  std::fill(above, above + 2 * (n + 1), INFINITY);
  above[0] = 0;
  for (int i = 0; i < m; ++i) {
    const int lo = args.row_lo[i], hi = args.row_hi[i];
    // Indices below lo are never read again (ranges only move right); above hi + 1 they still
    // hold +inf from the start, as the rows two back ended no further right.
    row[lo] = INFINITY;
    float left = INFINITY, row_min = INFINITY;
    for (int j = lo; j <= hi; ++j) {
      const float c = cell_cost(args.a, i, args.b_reversed, n - 1 - j);
      left = c + std::min(std::min(above[j + 1], left), above[j]);
      row[j + 1] = left;
      row_min = std::min(row_min, left);
    }
    if (row_min > args.abandon_above) return INFINITY;
    std::swap(above, row);
  }
  return above[n];
}

}  // namespace unfurl::align::detail
