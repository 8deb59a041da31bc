// The plain DTW of §IV-C: row by row, two rolling rows, double arithmetic, one cell at a time.
// The specification the fast kernels (dtw.hpp) are tested against, and the baseline of
// bench/dtw_bench.cpp.
#pragma once

#include "unfurl/align/contour_features.hpp"

namespace unfurl::align {

// Same path set, band rule and cost as dtw_cost (no abandoning), features read as double.
double dtw_cost_reference(const ContourFeatures& a, const ContourFeatures& b, int band = -1);

}  // namespace unfurl::align
