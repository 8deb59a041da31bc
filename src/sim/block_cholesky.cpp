#include "unfurl/sim/block_cholesky.hpp"

#include <amd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define UNFURL_BLOCK_CHOLESKY_AVX2 1
#endif

namespace unfurl::sim {
namespace {

int round_up4(int x) {
  return (x + 3) & ~3;
}

void validate_pattern(int n, const int* col_start, const int* row_index) {
  if (n < 0 || col_start[0] != 0) throw std::invalid_argument("BlockCholesky: bad column starts");
  for (int j = 0; j < n; ++j) {
    if (col_start[j + 1] < col_start[j]) {
      throw std::invalid_argument("BlockCholesky: column starts not monotone");
    }
    for (int p = col_start[j]; p < col_start[j + 1]; ++p) {
      const int i = row_index[p];
      if (i < 0 || i > j)
        throw std::invalid_argument("BlockCholesky: entry outside the upper half");
      if (p > col_start[j] && row_index[p - 1] >= i) {
        throw std::invalid_argument("BlockCholesky: rows not sorted or duplicated");
      }
    }
  }
}

// True when the upper-triangle pattern consists of dense 3×3 blocks: every column of block
// column J holds the same full block rows I < J, then the diagonal block's upper part.
bool is_three_blocked(int n, const int* col_start, const int* row_index) {
  if (n == 0 || n % 3 != 0) return false;
  for (int jb = 0; jb < n / 3; ++jb) {
    const int j0 = 3 * jb;
    const int len0 = col_start[j0 + 1] - col_start[j0];
    if (len0 < 1 || (len0 - 1) % 3 != 0) return false;
    const int k = (len0 - 1) / 3;
    const int* rows0 = row_index + col_start[j0];
    for (int s = 0; s < 3; ++s) {
      const int j = j0 + s;
      const int* rows = row_index + col_start[j];
      if (col_start[j + 1] - col_start[j] != 3 * k + s + 1) return false;
      for (int q = 0; q < k; ++q) {
        const int base = rows0[3 * q];
        if (base % 3 != 0) return false;
        for (int r = 0; r < 3; ++r) {
          if (rows[3 * q + r] != base + r) return false;
        }
      }
      for (int r = 0; r <= s; ++r) {
        if (rows[3 * k + r] != j0 + r) return false;
      }
    }
  }
  return true;
}

#ifdef UNFURL_BLOCK_CHOLESKY_AVX2
// Columns j .. j+Q (j a multiple of 4) minus Σ_{p<j} col_p · col_p[j+q], over rows j .. ld.
template <int Q>
void update_columns(double* panel, int ld, int j) {
  double* out = panel + static_cast<long>(j) * ld;
  int r = j;
  for (; r + 8 <= ld; r += 8) {
    __m256d lo[Q], hi[Q];
    for (int q = 0; q < Q; ++q) {
      lo[q] = _mm256_loadu_pd(out + q * ld + r);
      hi[q] = _mm256_loadu_pd(out + q * ld + r + 4);
    }
    const double* cp = panel;
    for (int p = 0; p < j; ++p, cp += ld) {
      const __m256d a = _mm256_loadu_pd(cp + r), b = _mm256_loadu_pd(cp + r + 4);
      for (int q = 0; q < Q; ++q) {
        const __m256d f = _mm256_broadcast_sd(cp + j + q);
        lo[q] = _mm256_fnmadd_pd(a, f, lo[q]);
        hi[q] = _mm256_fnmadd_pd(b, f, hi[q]);
      }
    }
    for (int q = 0; q < Q; ++q) {
      _mm256_storeu_pd(out + q * ld + r, lo[q]);
      _mm256_storeu_pd(out + q * ld + r + 4, hi[q]);
    }
  }
  if (r < ld) {
    __m256d lo[Q];
    for (int q = 0; q < Q; ++q) lo[q] = _mm256_loadu_pd(out + q * ld + r);
    const double* cp = panel;
    for (int p = 0; p < j; ++p, cp += ld) {
      const __m256d a = _mm256_loadu_pd(cp + r);
      for (int q = 0; q < Q; ++q)
        lo[q] = _mm256_fnmadd_pd(a, _mm256_broadcast_sd(cp + j + q), lo[q]);
    }
    for (int q = 0; q < Q; ++q) _mm256_storeu_pd(out + q * ld + r, lo[q]);
  }
}
#endif

// Dense Cholesky of a w-column panel (column-major, leading dimension ld, a multiple of 4): the
// diagonal block becomes L₁₁ and the rows below become L₂₁ = A₂₁L₁₁⁻ᵀ. Left-looking over blocks
// of four columns (one register-blocked update from all previous columns), right-looking inside
// a block. Rows above the diagonal are scratch (never read as L).
__attribute__((noinline)) bool factor_panel(double* panel, int w, int ld,
                                            double* inverse_diagonal) {
  for (int j = 0; j < w; j += 4) {
    const int width = std::min(4, w - j);
#ifdef UNFURL_BLOCK_CHOLESKY_AVX2
    if (j > 0) {
      switch (width) {
        case 4:
          update_columns<4>(panel, ld, j);
          break;
        case 3:
          update_columns<3>(panel, ld, j);
          break;
        case 2:
          update_columns<2>(panel, ld, j);
          break;
        default:
          update_columns<1>(panel, ld, j);
      }
    }
#else
    for (int q = 0; q < width; ++q) {
      double* col = panel + static_cast<long>(j + q) * ld;
      for (int p = 0; p < j; ++p) {
        const double* c = panel + static_cast<long>(p) * ld;
        const double b = c[j + q];
        for (int r = j; r < ld; ++r) col[r] -= c[r] * b;
      }
    }
#endif
    for (int q = 0; q < width; ++q) {
      const int c = j + q;
      double* col = panel + static_cast<long>(c) * ld;
      for (int p = j; p < c; ++p) {
        const double* prev = panel + static_cast<long>(p) * ld;
        const double b = prev[c];
        int r = j;
#ifdef UNFURL_BLOCK_CHOLESKY_AVX2
        const __m256d f = _mm256_set1_pd(b);
        for (; r < ld; r += 4) {
          _mm256_storeu_pd(
              col + r, _mm256_fnmadd_pd(_mm256_loadu_pd(prev + r), f, _mm256_loadu_pd(col + r)));
        }
#endif
        for (; r < ld; ++r) col[r] -= prev[r] * b;
      }
      const double d = col[c];
      if (!(d > 0) || !std::isfinite(d)) return false;
      const double diag = std::sqrt(d), inv = 1.0 / diag;
      int r = j;
#ifdef UNFURL_BLOCK_CHOLESKY_AVX2
      const __m256d f = _mm256_set1_pd(inv);
      for (; r < ld; r += 4) _mm256_storeu_pd(col + r, _mm256_mul_pd(_mm256_loadu_pd(col + r), f));
#endif
      for (; r < ld; ++r) col[r] *= inv;
      col[c] = diag;
      inverse_diagonal[c] = inv;
    }
  }
  return true;
}

// c (mp × mp, lower part, leading dimension mp) = a aᵀ for a of mp rows (mp a multiple of 4,
// padding rows zero) and w columns with leading dimension lda.
__attribute__((noinline)) void syrk_lower(const double* a, int lda, int w, int mp, double* c) {
#ifdef UNFURL_BLOCK_CHOLESKY_AVX2
  for (int jt = 0; jt < mp; jt += 4) {
    int it = jt;
    for (; it + 8 <= mp; it += 8) {
      __m256d x0 = _mm256_setzero_pd(), x1 = x0, x2 = x0, x3 = x0;
      __m256d y0 = x0, y1 = x0, y2 = x0, y3 = x0;
      const double* ap = a;
      for (int p = 0; p < w; ++p, ap += lda) {
        const __m256d u = _mm256_loadu_pd(ap + it), v = _mm256_loadu_pd(ap + it + 4);
        const __m256d b0 = _mm256_broadcast_sd(ap + jt), b1 = _mm256_broadcast_sd(ap + jt + 1);
        const __m256d b2 = _mm256_broadcast_sd(ap + jt + 2), b3 = _mm256_broadcast_sd(ap + jt + 3);
        x0 = _mm256_fmadd_pd(u, b0, x0);
        y0 = _mm256_fmadd_pd(v, b0, y0);
        x1 = _mm256_fmadd_pd(u, b1, x1);
        y1 = _mm256_fmadd_pd(v, b1, y1);
        x2 = _mm256_fmadd_pd(u, b2, x2);
        y2 = _mm256_fmadd_pd(v, b2, y2);
        x3 = _mm256_fmadd_pd(u, b3, x3);
        y3 = _mm256_fmadd_pd(v, b3, y3);
      }
      double* cc = c + static_cast<long>(jt) * mp + it;
      _mm256_storeu_pd(cc, x0);
      _mm256_storeu_pd(cc + 4, y0);
      _mm256_storeu_pd(cc + mp, x1);
      _mm256_storeu_pd(cc + mp + 4, y1);
      _mm256_storeu_pd(cc + 2 * mp, x2);
      _mm256_storeu_pd(cc + 2 * mp + 4, y2);
      _mm256_storeu_pd(cc + 3 * mp, x3);
      _mm256_storeu_pd(cc + 3 * mp + 4, y3);
    }
    if (it < mp) {
      __m256d x0 = _mm256_setzero_pd(), x1 = x0, x2 = x0, x3 = x0;
      const double* ap = a;
      for (int p = 0; p < w; ++p, ap += lda) {
        const __m256d u = _mm256_loadu_pd(ap + it);
        x0 = _mm256_fmadd_pd(u, _mm256_broadcast_sd(ap + jt), x0);
        x1 = _mm256_fmadd_pd(u, _mm256_broadcast_sd(ap + jt + 1), x1);
        x2 = _mm256_fmadd_pd(u, _mm256_broadcast_sd(ap + jt + 2), x2);
        x3 = _mm256_fmadd_pd(u, _mm256_broadcast_sd(ap + jt + 3), x3);
      }
      double* cc = c + static_cast<long>(jt) * mp + it;
      _mm256_storeu_pd(cc, x0);
      _mm256_storeu_pd(cc + mp, x1);
      _mm256_storeu_pd(cc + 2 * mp, x2);
      _mm256_storeu_pd(cc + 3 * mp, x3);
    }
  }
#else
  for (int j = 0; j < mp; ++j) {
    for (int i = j; i < mp; ++i) {
      double sum = 0;
      for (int p = 0; p < w; ++p) sum += a[static_cast<long>(p) * lda + i] * a[p * lda + j];
      c[static_cast<long>(j) * mp + i] = sum;
    }
  }
#endif
}

// dst[i] -= src[i], i < count.
__attribute__((noinline)) void subtract(double* dst, const double* src, int count) {
  int i = 0;
#ifdef UNFURL_BLOCK_CHOLESKY_AVX2
  for (; i + 4 <= count; i += 4) {
    _mm256_storeu_pd(dst + i, _mm256_sub_pd(_mm256_loadu_pd(dst + i), _mm256_loadu_pd(src + i)));
  }
#endif
  for (; i < count; ++i) dst[i] -= src[i];
}

// t[k] = Σ_j a[j·lda + k] x[j] for k < mp (a multiple of 4).
void gemv(const double* a, int lda, int w, int mp, const double* x, double* t) {
  int k = 0;
#ifdef UNFURL_BLOCK_CHOLESKY_AVX2
  for (; k + 8 <= mp; k += 8) {
    __m256d s0 = _mm256_setzero_pd(), s1 = s0;
    const double* ap = a + k;
    for (int j = 0; j < w; ++j, ap += lda) {
      const __m256d f = _mm256_broadcast_sd(x + j);
      s0 = _mm256_fmadd_pd(_mm256_loadu_pd(ap), f, s0);
      s1 = _mm256_fmadd_pd(_mm256_loadu_pd(ap + 4), f, s1);
    }
    _mm256_storeu_pd(t + k, s0);
    _mm256_storeu_pd(t + k + 4, s1);
  }
#endif
  for (; k < mp; ++k) {
    double sum = 0;
    for (int j = 0; j < w; ++j) sum += a[static_cast<long>(j) * lda + k] * x[j];
    t[k] = sum;
  }
}

// x[j] -= Σ_k a[j·lda + k] t[k] for j < w, k < mp (a multiple of 4).
void gemv_transposed(const double* a, int lda, int w, int mp, const double* t, double* x) {
  int j = 0;
#ifdef UNFURL_BLOCK_CHOLESKY_AVX2
  for (; j + 4 <= w; j += 4) {
    const double* a0 = a + static_cast<long>(j) * lda;
    const double* a1 = a0 + lda;
    const double* a2 = a1 + lda;
    const double* a3 = a2 + lda;
    __m256d s0 = _mm256_setzero_pd(), s1 = s0, s2 = s0, s3 = s0;
    for (int k = 0; k < mp; k += 4) {
      const __m256d v = _mm256_loadu_pd(t + k);
      s0 = _mm256_fmadd_pd(_mm256_loadu_pd(a0 + k), v, s0);
      s1 = _mm256_fmadd_pd(_mm256_loadu_pd(a1 + k), v, s1);
      s2 = _mm256_fmadd_pd(_mm256_loadu_pd(a2 + k), v, s2);
      s3 = _mm256_fmadd_pd(_mm256_loadu_pd(a3 + k), v, s3);
    }
    // Horizontal sums of the four accumulators, in one vector.
    const __m256d h01 = _mm256_hadd_pd(s0, s1), h23 = _mm256_hadd_pd(s2, s3);
    const __m256d sums = _mm256_add_pd(_mm256_permute2f128_pd(h01, h23, 0x20),
                                       _mm256_permute2f128_pd(h01, h23, 0x31));
    _mm256_storeu_pd(x + j, _mm256_sub_pd(_mm256_loadu_pd(x + j), sums));
  }
#endif
  for (; j < w; ++j) {
    const double* aj = a + static_cast<long>(j) * lda;
    double sum = 0;
    for (int k = 0; k < mp; ++k) sum += aj[k] * t[k];
    x[j] -= sum;
  }
}

// Forward substitution with the w × w lower triangle of a panel: x = L₁₁⁻¹x.
void lower_solve(const double* panel, int ld, int w, const double* inverse_diagonal, double* x) {
  for (int j = 0; j < w; ++j) {
    const double* col = panel + static_cast<long>(j) * ld;
    const double xj = x[j] * inverse_diagonal[j];
    x[j] = xj;
    int r = j + 1;
#ifdef UNFURL_BLOCK_CHOLESKY_AVX2
    const __m256d f = _mm256_set1_pd(xj);
    for (; r + 4 <= w; r += 4) {
      _mm256_storeu_pd(x + r,
                       _mm256_fnmadd_pd(_mm256_loadu_pd(col + r), f, _mm256_loadu_pd(x + r)));
    }
#endif
    for (; r < w; ++r) x[r] -= col[r] * xj;
  }
}

// Back substitution with its transpose: x = L₁₁⁻ᵀx.
void lower_transposed_solve(const double* panel, int ld, int w, const double* inverse_diagonal,
                            double* x) {
  for (int j = w - 1; j >= 0; --j) {
    const double* col = panel + static_cast<long>(j) * ld;
    double sum = x[j];
    int r = j + 1;
#ifdef UNFURL_BLOCK_CHOLESKY_AVX2
    if (r + 4 <= w) {
      __m256d acc = _mm256_setzero_pd();
      for (; r + 4 <= w; r += 4) {
        acc = _mm256_fmadd_pd(_mm256_loadu_pd(col + r), _mm256_loadu_pd(x + r), acc);
      }
      const __m128d half = _mm_add_pd(_mm256_castpd256_pd128(acc), _mm256_extractf128_pd(acc, 1));
      sum -= _mm_cvtsd_f64(_mm_add_sd(half, _mm_unpackhi_pd(half, half)));
    }
#endif
    for (; r < w; ++r) sum -= col[r] * x[r];
    x[j] = sum * inverse_diagonal[j];
  }
}

}  // namespace

void BlockCholesky::analyze(int n, const int* col_start, const int* row_index) {
  validate_pattern(n, col_start, row_index);
  n_ = n;
  active_ = -1;
  block_ = !options_.force_scalar && is_three_blocked(n, col_start, row_index) ? 3 : 1;
  const int b = block_;
  const int nb = n / b;

  // Block graph, upper triangle in CSC (AMD forms A + Aᵀ itself and ignores the diagonal).
  std::vector<int> bp(nb + 1, 0), bi;
  for (int jb = 0; jb < nb; ++jb) {
    const int j = b * jb;
    for (int p = col_start[j]; p < col_start[j + 1]; p += b) bi.push_back(row_index[p] / b);
    bp[jb + 1] = static_cast<int>(bi.size());
  }
  std::vector<int> amd_perm(nb);
  if (nb > 0) {
    double control[AMD_CONTROL];
    amd_defaults(control);
    const int status = amd_order(nb, bp.data(), bi.data(), amd_perm.data(), control, nullptr);
    if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED) {
      throw std::runtime_error("BlockCholesky: amd_order failed");
    }
  }
  std::vector<int> amd_inv(nb);
  for (int k = 0; k < nb; ++k) amd_inv[amd_perm[k]] = k;
  auto adjacency = [&](const std::vector<int>& inv) {
    std::vector<std::vector<int>> adj(nb);
    for (int jb = 0; jb < nb; ++jb) {
      for (int p = bp[jb]; p < bp[jb + 1]; ++p) {
        if (bi[p] == jb) continue;
        adj[inv[jb]].push_back(inv[bi[p]]);
        adj[inv[bi[p]]].push_back(inv[jb]);
      }
    }
    return adj;
  };

  // Elimination tree of the AMD-ordered block graph, then its postorder.
  auto etree = [&](const std::vector<std::vector<int>>& adj) {
    std::vector<int> parent(nb, -1), ancestor(nb, -1);
    for (int k = 0; k < nb; ++k) {
      for (int i : adj[k]) {
        while (i != -1 && i < k) {
          const int next = ancestor[i];
          ancestor[i] = k;
          if (next == -1) parent[i] = k;
          i = next;
        }
      }
    }
    return parent;
  };
  std::vector<int> parent = etree(adjacency(amd_inv));
  std::vector<int> post;
  post.reserve(nb);
  {
    std::vector<int> head(nb, -1), next(nb, -1), stack;
    for (int j = nb - 1; j >= 0; --j) {  // children lists in ascending order
      if (parent[j] == -1) continue;
      next[j] = head[parent[j]];
      head[parent[j]] = j;
    }
    for (int root = 0; root < nb; ++root) {
      if (parent[root] != -1) continue;
      stack.push_back(root);
      while (!stack.empty()) {
        const int top = stack.back();
        const int child = head[top];
        if (child == -1) {
          stack.pop_back();
          post.push_back(top);
        } else {
          head[top] = next[child];
          stack.push_back(child);
        }
      }
    }
  }
  std::vector<int> order(nb), inverse(nb);  // final block order: new → old, old → new
  for (int k = 0; k < nb; ++k) {
    order[k] = amd_perm[post[k]];
    inverse[order[k]] = k;
  }
  const std::vector<std::vector<int>> adj = adjacency(inverse);
  parent = etree(adj);

  // Block structure of L below the diagonal, column by column: the column's own entries below
  // the diagonal and its children's structures minus the children themselves.
  std::vector<std::vector<int>> below(nb);
  std::vector<std::vector<int>> children(nb);
  for (int j = 0; j < nb; ++j) {
    if (parent[j] != -1) children[parent[j]].push_back(j);
  }
  {
    std::vector<int> mark(nb, -1);
    for (int j = 0; j < nb; ++j) {
      auto& s = below[j];
      mark[j] = j;
      for (int i : adj[j]) {
        if (i > j && mark[i] != j) {
          mark[i] = j;
          s.push_back(i);
        }
      }
      for (int c : children[j]) {
        for (int i : below[c]) {
          if (mark[i] != j) {
            mark[i] = j;
            s.push_back(i);
          }
        }
      }
      std::sort(s.begin(), s.end());
    }
  }

  // Fundamental supernodes, then relaxed amalgamation of each supernode with the child that
  // immediately precedes it (the only one whose columns are contiguous with it).
  struct Node {
    int first, last;  // block columns
    int parent;       // block column (etree parent of `last`), or -1
    long true_nnz;    // scalar entries of L that are structurally nonzero
  };
  auto stored = [&](int width_blocks, int below_blocks) {
    const long w = static_cast<long>(b) * width_blocks, m = static_cast<long>(b) * below_blocks;
    return w * (w + 1) / 2 + w * m;
  };
  std::vector<Node> nodes;
  for (int j = 0; j < nb; ++j) {
    const bool extends = j > 0 && parent[j - 1] == j && children[j].size() == 1 &&
                         below[j - 1].size() == below[j].size() + 1;
    if (extends) {
      Node& last = nodes.back();
      last.last = j;
      last.parent = parent[j];
      last.true_nnz += static_cast<long>(b) * (b + 1) / 2 +
                       static_cast<long>(b) * b * static_cast<long>(below[j].size());
    } else {
      nodes.push_back({j, j, parent[j], stored(1, static_cast<int>(below[j].size()))});
    }
    if (!options_.relax) continue;
    while (nodes.size() >= 2) {
      const Node& child = nodes[nodes.size() - 2];
      const Node& top = nodes.back();
      if (child.parent < top.first || child.parent > top.last) break;
      const int width = top.last - child.first + 1;
      const long merged = stored(width, static_cast<int>(below[top.last].size()));
      const long true_nnz = child.true_nnz + top.true_nnz;
      const double zeros = 1.0 - static_cast<double>(true_nnz) / static_cast<double>(merged);
      const int cols = b * width;
      const bool merge = cols <= options_.always_columns ||
                         (cols <= options_.relax_columns[0] && zeros < options_.relax_zeros[0]) ||
                         (cols <= options_.relax_columns[1] && zeros < options_.relax_zeros[1]) ||
                         zeros < options_.relax_zeros[2];
      if (!merge) break;
      const Node combined{child.first, top.last, top.parent, true_nnz};
      nodes.pop_back();
      nodes.back() = combined;
    }
  }
  // Scalar supernodes.
  const int ns = static_cast<int>(nodes.size());
  perm_.resize(n);
  std::vector<int> inverse_scalar(n);
  for (int k = 0; k < nb; ++k) {
    for (int r = 0; r < b; ++r) {
      perm_[b * k + r] = b * order[k] + r;
      inverse_scalar[b * order[k] + r] = b * k + r;
    }
  }
  sn_first_.assign(ns + 1, 0);
  sn_ld_.assign(ns, 0);
  sn_below_.assign(ns, 0);
  sn_rows_.assign(ns + 1, 0);
  sn_offset_.assign(ns + 1, 0);
  rows_.clear();
  std::vector<int> col_to_sn(n);
  factor_nonzeros_ = 0;
  flops_ = 0;
  max_update_ = 0;
  for (int s = 0; s < ns; ++s) {
    const Node& node = nodes[s];
    const int first = b * node.first, w = b * (node.last - node.first + 1);
    sn_first_[s] = first;
    sn_first_[s + 1] = first + w;
    for (int c = first; c < first + w; ++c) col_to_sn[c] = s;
    sn_rows_[s] = static_cast<int>(rows_.size());
    for (int i : below[node.last]) {
      for (int r = 0; r < b; ++r) rows_.push_back(b * i + r);
    }
    const int m = static_cast<int>(rows_.size()) - sn_rows_[s];
    sn_rows_[s + 1] = static_cast<int>(rows_.size());
    sn_below_[s] = m;
    sn_ld_[s] = round_up4(w + round_up4(m));
    sn_offset_[s + 1] = sn_offset_[s] + static_cast<long>(w) * sn_ld_[s];
    factor_nonzeros_ += static_cast<long>(w) * (w + 1) / 2 + static_cast<long>(w) * m;
    for (int c = 0; c < w; ++c) {
      const double f = w - c + m;
      flops_ += f * f;
    }
    max_update_ = std::max(max_update_, round_up4(m));
  }
  factor_size_ = sn_offset_[ns];

  auto position = [&](int s, int row) {  // row's index in supernode s's full row list
    if (row < sn_first_[s + 1]) return row - sn_first_[s];
    const auto begin = rows_.begin() + sn_rows_[s], end = rows_.begin() + sn_rows_[s + 1];
    const auto it = std::lower_bound(begin, end, row);
    if (it == end || *it != row) throw std::logic_error("BlockCholesky: row not in supernode");
    return static_cast<int>(it - begin) + (sn_first_[s + 1] - sn_first_[s]);
  };

  value_dest_.resize(col_start[n]);
  for (int j = 0; j < n; ++j) {
    for (int p = col_start[j]; p < col_start[j + 1]; ++p) {
      const int a = inverse_scalar[row_index[p]], c = inverse_scalar[j];
      const int row = std::max(a, c), col = std::min(a, c);
      const int s = col_to_sn[col];
      value_dest_[p] =
          sn_offset_[s] + static_cast<long>(col - sn_first_[s]) * sn_ld_[s] + position(s, row);
    }
  }

  groups_.clear();
  runs_.clear();
  sn_groups_.assign(ns + 1, 0);
  for (int s = 0; s < ns; ++s) {
    const int* rows = rows_.data() + sn_rows_[s];
    const int m = sn_below_[s];
    for (int k = 0; k < m;) {
      const int t = col_to_sn[rows[k]];
      int count = 0;
      while (k + count < m && rows[k + count] < sn_first_[t + 1]) ++count;
      Group g{t, k, count, static_cast<int>(runs_.size()), 0};
      for (int q = k; q < m; ++q) {
        const int row = position(t, rows[q]);
        if (q > k && runs_.back().row + runs_.back().length == row) {
          ++runs_.back().length;
        } else {
          runs_.push_back({q, 1, row});
        }
      }
      g.run_end = static_cast<int>(runs_.size());
      groups_.push_back(g);
      k += count;
    }
    sn_groups_[s + 1] = static_cast<int>(groups_.size());
  }

  for (auto& f : factor_) f.assign(factor_size_, 0.0);
  for (auto& d : inverse_diagonal_) d.assign(n, 0.0);
  update_.assign(static_cast<size_t>(max_update_) * max_update_, 0.0);
  work_.assign(n, 0.0);
  rhs_.assign(n, 0.0);
  residual_.assign(n, 0.0);
  csc_start_.assign(col_start, col_start + n + 1);
  csc_rows_.assign(row_index, row_index + col_start[n]);
  for (auto& v : values_) v.assign(col_start[n], 0.0);
  gather_.assign(max_update_, 0.0);
}

FactorStatus BlockCholesky::factorize(const double* values) {
  const int buffer = active_ == 0 ? 1 : 0;
  double* factor = factor_[buffer].data();
  double* inverse_diagonal = inverse_diagonal_[buffer].data();
  std::memset(factor, 0, sizeof(double) * factor_size_);
  const long nnz = static_cast<long>(value_dest_.size());
  const long* dest = value_dest_.data();
  for (long p = 0; p < nnz; ++p) factor[dest[p]] = values[p];
  if (options_.refine_steps > 0) std::copy(values, values + nnz, values_[buffer].data());

  double* update = update_.data();
  const int ns = supernode_count();
  for (int s = 0; s < ns; ++s) {
    double* panel = factor + sn_offset_[s];
    const int w = sn_first_[s + 1] - sn_first_[s], ld = sn_ld_[s], m = sn_below_[s];
    if (!factor_panel(panel, w, ld, inverse_diagonal + sn_first_[s])) {
      return FactorStatus::not_positive_definite;
    }
    if (m == 0) continue;
    const int mp = round_up4(m);
    syrk_lower(panel + w, ld, w, mp, update);
    for (int gi = sn_groups_[s]; gi < sn_groups_[s + 1]; ++gi) {
      const Group& g = groups_[gi];
      double* target = factor + sn_offset_[g.target];
      const int ldt = sn_ld_[g.target];
      const Run* run = runs_.data() + g.run_begin;
      const Run* end = runs_.data() + g.run_end;
      for (int c = g.begin; c < g.begin + g.count; ++c) {
        while (run->k + run->length <= c) ++run;
        // Row c of the update is a column of the target: its row there is its column offset.
        const int skip = c - run->k, col = run->row + skip;
        double* dst = target + static_cast<long>(col) * ldt;
        const double* src = update + static_cast<long>(c) * mp;
        subtract(dst + col, src + c, run->length - skip);
        for (const Run* r = run + 1; r != end; ++r) subtract(dst + r->row, src + r->k, r->length);
      }
    }
  }
  active_ = buffer;
  return FactorStatus::ok;
}

void BlockCholesky::solve(Eigen::VectorXd& rhs) {
  if (rhs.size() != n_) throw std::invalid_argument("BlockCholesky::solve: wrong size");
  if (n_ == 0) return;
  if (active_ < 0) throw std::logic_error("BlockCholesky::solve: no successful factorisation");
  if (options_.refine_steps == 0 || !refine_enabled_) {
    substitute(rhs.data());
    return;
  }
  // Iterative refinement against the factored matrix: x += A⁻¹(b − Ax).
  double* b = rhs_.data();
  double* r = residual_.data();
  const double* values = values_[active_].data();
  std::copy(rhs.data(), rhs.data() + n_, b);
  substitute(rhs.data());
  for (int step = 0; step < options_.refine_steps; ++step) {
    std::copy(b, b + n_, r);
    for (int j = 0; j < n_; ++j) {
      const double xj = rhs[j];
      double sum = 0;
      for (int p = csc_start_[j]; p < csc_start_[j + 1]; ++p) {
        const int i = csc_rows_[p];
        r[i] -= values[p] * xj;
        if (i != j) sum += values[p] * rhs[i];
      }
      r[j] -= sum;
    }
    substitute(r);
    for (int k = 0; k < n_; ++k) rhs[k] += r[k];
  }
}

void BlockCholesky::substitute(double* rhs) const {
  const double* factor = factor_[active_].data();
  const double* inverse_diagonal = inverse_diagonal_[active_].data();
  double* y = work_.data();
  double* t = gather_.data();
  for (int k = 0; k < n_; ++k) y[k] = rhs[perm_[k]];
  const int ns = supernode_count();
  for (int s = 0; s < ns; ++s) {  // L y = P b
    const double* panel = factor + sn_offset_[s];
    const int w = sn_first_[s + 1] - sn_first_[s], ld = sn_ld_[s], m = sn_below_[s];
    double* x = y + sn_first_[s];
    lower_solve(panel, ld, w, inverse_diagonal + sn_first_[s], x);
    if (m == 0) continue;
    gemv(panel + w, ld, w, round_up4(m), x, t);
    const int* rows = rows_.data() + sn_rows_[s];
    for (int k = 0; k < m; ++k) y[rows[k]] -= t[k];
  }
  for (int s = ns - 1; s >= 0; --s) {  // Lᵀ z = y
    const double* panel = factor + sn_offset_[s];
    const int w = sn_first_[s + 1] - sn_first_[s], ld = sn_ld_[s], m = sn_below_[s];
    double* x = y + sn_first_[s];
    if (m > 0) {
      const int* rows = rows_.data() + sn_rows_[s];
      const int mp = round_up4(m);
      for (int k = 0; k < m; ++k) t[k] = y[rows[k]];
      for (int k = m; k < mp; ++k) t[k] = 0;
      gemv_transposed(panel + w, ld, w, mp, t, x);
    }
    lower_transposed_solve(panel, ld, w, inverse_diagonal + sn_first_[s], x);
  }
  for (int k = 0; k < n_; ++k) rhs[perm_[k]] = y[k];
}

}  // namespace unfurl::sim
