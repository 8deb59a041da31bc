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
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  std::vector<double> above(n, kInfinity), row(n, kInfinity);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      if (!dtw_cell_in_band(i, j, m, n, band)) {
        row[j] = kInfinity;
        continue;
      }
      double s = 0;
      for (int f = 0; f < ContourFeatures::kFeatureCount; ++f) {
        const double d = double(a.at(i, f)) - double(b.at(j, f));
        s += d * d;
      }
      double predecessor = i == 0 && j == 0 ? 0.0 : kInfinity;
      if (i > 0) predecessor = std::min(predecessor, above[j]);
      if (j > 0) predecessor = std::min(predecessor, row[j - 1]);
      if (i > 0 && j > 0) predecessor = std::min(predecessor, above[j - 1]);
      row[j] = std::sqrt(s) + predecessor;
    }
    std::swap(above, row);
  }
  return above[n - 1];
}

}  // namespace unfurl::align
