#include "unfurl/align/dtw_reference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "unfurl/align/dtw.hpp"

namespace unfurl::align {

double dtw_cost_reference(const ContourFeatures& a, const ContourFeatures& b, int band) {
  const int m = a.point_count, n = b.point_count;
  if (m < 1 || n < 1) throw std::invalid_argument("dtw_cost_reference: empty contour");
  constexpr int kF = ContourFeatures::kFeatureCount;
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  // Points as rows of doubles, so that one cell reads two contiguous rows.
  std::vector<double> a_rows(kF * m), b_rows(kF * n);
  for (int f = 0; f < kF; ++f) {
    for (int i = 0; i < m; ++i) a_rows[kF * i + f] = a.at(i, f);
    for (int j = 0; j < n; ++j) b_rows[kF * j + f] = b.at(j, f);
  }
  // D(i, j) is row[j + 1]; row[0] stands for j = −1. Before the first row, above[0] = 0 is the
  // virtual predecessor of (0, 0) and everything else is out of reach.
  std::vector<double> above(n + 1, kInfinity), row(n + 1, kInfinity);
  above[0] = 0;
  for (int i = 0; i < m; ++i) {
    const double* p = &a_rows[kF * i];
    row[0] = kInfinity;
    double left = kInfinity;  // D(i, j − 1), kept in a register rather than re-read from row
    for (int j = 0; j < n; ++j) {
      if (band >= 0 && !dtw_cell_in_band(i, j, m, n, band)) {
        row[j + 1] = left = kInfinity;
        continue;
      }
      const double* q = &b_rows[kF * j];
      double s = 0;
      for (int f = 0; f < kF; ++f) s += (p[f] - q[f]) * (p[f] - q[f]);
      left = std::sqrt(s) + std::min(std::min(above[j], above[j + 1]), left);
      row[j + 1] = left;
    }
    std::swap(above, row);
  }
  return above[n];
}

}  // namespace unfurl::align
