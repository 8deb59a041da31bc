#include "unfurl/align/dtw.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "dtw_kernel.hpp"

namespace unfurl::align {

struct DtwWorkspaceAccess {
  static DtwWorkspace& get(DtwWorkspace* workspace) {
    thread_local DtwWorkspace own;
    return workspace ? *workspace : own;
  }
  static std::vector<float>& b_reversed(DtwWorkspace& w) { return w.b_reversed_; }
  static std::vector<float>& matrix(DtwWorkspace& w) { return w.matrix_; }
  static std::vector<float>& boundary(DtwWorkspace& w) { return w.boundary_; }
  static std::vector<int>& row_lo(DtwWorkspace& w) { return w.row_lo_; }
  static std::vector<int>& row_hi(DtwWorkspace& w) { return w.row_hi_; }
};

namespace {

using detail::kFeatures;
using detail::kVectorSlack;
static_assert(kFeatures == ContourFeatures::kFeatureCount);
static_assert(kVectorSlack <= ContourFeatures::kPadding);

template <class T>
void grow(std::vector<T>& v, size_t size) {
  if (v.size() < size) v.resize(size);
}

void check_sizes(const ContourFeatures& a, const ContourFeatures& b, const char* who) {
  if (a.point_count < 1 || b.point_count < 1) {
    throw std::invalid_argument(std::string(who) + ": contours need at least one point (got " +
                                std::to_string(a.point_count) + " and " +
                                std::to_string(b.point_count) + ")");
  }
  // The kernels read whole registers past the last point.
  for (const ContourFeatures* c : {&a, &b}) {
    if (c->stride < c->point_count + ContourFeatures::kPadding ||
        c->values.size() < static_cast<size_t>(ContourFeatures::kFeatureCount) * c->stride) {
      throw std::invalid_argument(std::string(who) +
                                  ": ContourFeatures without its padding (build it with "
                                  "compute_features or from_rows)");
    }
  }
}

// The band's half-width W in units of i·(n − 1) − j·(m − 1) (see DtwOptions::band), or −1 for
// the full matrix.
int64_t band_limit(int m, int n, int band) {
  if (band < 0 || (m == 1 && n == 1)) return -1;
  const int64_t width = m != n ? std::max(band, 1) : band;
  return width * std::max(m - 1, n - 1);
}

int64_t floor_div(int64_t num, int64_t den) {  // den > 0
  return num >= 0 ? num / den : -((-num + den - 1) / den);
}
int64_t ceil_div(int64_t num, int64_t den) {
  return -floor_div(-num, den);
}

DtwKernel resolve(DtwKernel kernel) {
  if (kernel == DtwKernel::best) {
    return detail::cpu_has_avx512() ? DtwKernel::avx512 : DtwKernel::avx2;
  }
  if (!dtw_kernel_supported(kernel)) {
    throw std::invalid_argument(std::string("dtw: kernel ") + to_string(kernel) +
                                " is not supported by this CPU");
  }
  return kernel;
}

// Column range of every row i within the band (row_lo > row_hi for the kVectorSlack padding
// rows past the end).
void row_ranges(int m, int n, int band, std::vector<int>& lo, std::vector<int>& hi) {
  grow(lo, m + kVectorSlack);
  grow(hi, m + kVectorSlack);
  const int64_t limit = band_limit(m, n, band);
  for (int i = 0; i < m; ++i) {
    int64_t first = 0, end = n - 1;
    if (limit >= 0 && m > 1) {
      first = std::max(first, ceil_div(int64_t(i) * (n - 1) - limit, m - 1));
      end = std::min(end, floor_div(int64_t(i) * (n - 1) + limit, m - 1));
    }
    lo[i] = static_cast<int>(first);
    hi[i] = static_cast<int>(end);
  }
  for (int i = m; i < m + kVectorSlack; ++i) lo[i] = n, hi[i] = -1;
}

}  // namespace

const char* to_string(DtwKernel kernel) {
  switch (kernel) {
    case DtwKernel::best:
      return "best";
    case DtwKernel::avx512:
      return "avx512";
    case DtwKernel::avx2:
      return "avx2";
    case DtwKernel::scalar:
      return "scalar";
  }
  return "unknown";
}

bool dtw_kernel_supported(DtwKernel kernel) {
  return kernel != DtwKernel::avx512 || detail::cpu_has_avx512();
}

bool dtw_cell_in_band(int i, int j, int m, int n, int band) {
  const int64_t limit = band_limit(m, n, band);
  if (limit < 0) return true;
  return std::abs(int64_t(i) * (n - 1) - int64_t(j) * (m - 1)) <= limit;
}

double dtw_cost(const ContourFeatures& a, const ContourFeatures& b, const DtwOptions& options,
                DtwWorkspace* workspace) {
  check_sizes(a, b, "dtw_cost");
  const DtwKernel kernel = resolve(options.kernel);
  DtwWorkspace& w = DtwWorkspaceAccess::get(workspace);
  const int m = a.point_count, n = b.point_count;
  detail::DtwKernelArgs args;
  args.m = m;
  args.n = n;

  auto& reversed = DtwWorkspaceAccess::b_reversed(w);
  const size_t stride = static_cast<size_t>(n) + 2 * kVectorSlack;
  grow(reversed, kFeatures * stride);
  for (int f = 0; f < kFeatures; ++f) {
    float* out = reversed.data() + f * stride;
    std::fill(out, out + kVectorSlack, 0.0f);
    std::reverse_copy(b.feature(f), b.feature(f) + n, out + kVectorSlack);
    std::fill(out + kVectorSlack + n, out + stride, 0.0f);
    args.b_reversed[f] = out + kVectorSlack;
    args.a[f] = a.feature(f);
  }
  auto& boundary = DtwWorkspaceAccess::boundary(w);
  grow(boundary, 2 * static_cast<size_t>(n + 1) + 3 * kVectorSlack);
  args.boundary = boundary.data() + 2 * kVectorSlack;
  auto& lo = DtwWorkspaceAccess::row_lo(w);
  auto& hi = DtwWorkspaceAccess::row_hi(w);
  row_ranges(m, n, options.band, lo, hi);
  args.row_lo = lo.data();
  args.row_hi = hi.data();
  // Abandon only on float costs strictly above the double bound: rounding the bound to the
  // nearest float keeps "float cost > bound" equivalent (float rounding is monotone).
  args.abandon_above = static_cast<float>(options.abandon_above);

  float cost = 0;
  switch (kernel) {
    case DtwKernel::avx512:
      cost = detail::dtw_kernel_avx512(args);
      break;
    case DtwKernel::avx2:
      cost = detail::dtw_kernel_avx2(args);
      break;
    default:
      cost = detail::dtw_kernel_scalar(args);
      break;
  }
  // A cost above the bound that no row revealed on the way (the last row's minimum can lie
  // below the final cell) is reported the same way: +inf means exactly "above the bound".
  return cost > args.abandon_above ? INFINITY : cost;
}

DtwAlignment dtw_align(const ContourFeatures& a, const ContourFeatures& b,
                       const DtwOptions& options, DtwWorkspace* workspace) {
  check_sizes(a, b, "dtw_align");
  DtwWorkspace& w = DtwWorkspaceAccess::get(workspace);
  const int m = a.point_count, n = b.point_count;
  auto& table = DtwWorkspaceAccess::matrix(w);
  grow(table, static_cast<size_t>(m) * n);
  auto d = [&](int i, int j) -> float& { return table[static_cast<size_t>(i) * n + j]; };
  const float* a_features[kFeatures];
  const float* b_features[kFeatures];
  for (int f = 0; f < kFeatures; ++f) {
    a_features[f] = a.feature(f);
    b_features[f] = b.feature(f);
  }
  // The kernels' per-cell arithmetic (dtw_kernel.hpp), row by row: the same values bit for bit.
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      if (!dtw_cell_in_band(i, j, m, n, options.band)) {
        d(i, j) = INFINITY;
        continue;
      }
      const float c = detail::cell_cost(a_features, i, b_features, j);
      if (i == 0 && j == 0) {
        d(i, j) = c;
        continue;
      }
      const float up = i > 0 ? d(i - 1, j) : INFINITY;
      const float left = j > 0 ? d(i, j - 1) : INFINITY;
      const float diagonal = i > 0 && j > 0 ? d(i - 1, j - 1) : INFINITY;
      d(i, j) = c + std::min(std::min(up, left), diagonal);
    }
  }
  DtwAlignment alignment;
  alignment.cost = d(m - 1, n - 1);
  alignment.path.reserve(m + n - 1);
  int i = m - 1, j = n - 1;
  alignment.path.emplace_back(i, j);
  while (i > 0 || j > 0) {
    if (i == 0) {
      --j;
    } else if (j == 0) {
      --i;
    } else {
      const float diagonal = d(i - 1, j - 1), up = d(i - 1, j), left = d(i, j - 1);
      if (diagonal <= up && diagonal <= left) {
        --i;
        --j;
      } else if (up <= left) {
        --i;
      } else {
        --j;
      }
    }
    alignment.path.emplace_back(i, j);
  }
  std::reverse(alignment.path.begin(), alignment.path.end());
  return alignment;
}

namespace {

template <class Candidates, class Get>
BestMatch best_of(const ContourFeatures& observed, const Candidates& candidates, Get get,
                  const DtwOptions& options, DtwWorkspace* workspace) {
  BestMatch best;
  DtwOptions bounded = options;
  for (size_t k = 0; k < candidates.size(); ++k) {
    bounded.abandon_above = std::min(options.abandon_above, best.cost);
    const double cost = dtw_cost(get(candidates[k]), observed, bounded, workspace);
    // Strictly lower: a tie with the best so far is never abandoned (abandoning needs cost >
    // bound), so the first of equal candidates wins as in a full scan.
    if (cost < best.cost) {
      best.index = static_cast<int>(k);
      best.cost = cost;
    }
  }
  return best;
}

}  // namespace

BestMatch best_match(const ContourFeatures& observed, std::span<const ContourFeatures> candidates,
                     const DtwOptions& options, DtwWorkspace* workspace) {
  return best_of(
      observed, candidates, [](const ContourFeatures& c) -> const ContourFeatures& { return c; },
      options, workspace);
}

BestMatch best_match(const ContourFeatures& observed,
                     std::span<const ContourFeatures* const> candidates, const DtwOptions& options,
                     DtwWorkspace* workspace) {
  return best_of(
      observed, candidates, [](const ContourFeatures* c) -> const ContourFeatures& { return *c; },
      options, workspace);
}

}  // namespace unfurl::align
