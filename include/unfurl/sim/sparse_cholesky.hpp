// Sparse Cholesky of the solver's 3N×3N Newton matrices, behind one interface with two
// backends: CHOLMOD (simplicial; Debian's supernodal CHOLMOD forces 4 OpenMP threads, which is
// slower on 2 cores and fights the solver pool, see ../shared/MEASURED.md) and Eigen's
// SimplicialLLT, plus our supernodal one (block_cholesky.hpp). All use an AMD ordering.
//
// Contract: analyze() once per sparsity pattern (per mesh: every vertex stays in the pattern,
// pinned ones get identity rows), then factorize()/solve() any number of times with new values.
// The matrix is given as the upper triangle in compressed-column form; the arrays must stay
// alive and keep their pattern between analyze() and the last factorize().
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

namespace unfurl::sim {

// supernodal: our own (block_cholesky.hpp), dense AVX2 kernels on 3×3-block supernodes.
enum class CholeskyBackend { cholmod, eigen, supernodal };
std::string to_string(CholeskyBackend backend);
bool parse_cholesky_backend(const std::string& name, CholeskyBackend& out);

// Outcome of a numeric factorisation, translated from the backend's codes at this boundary.
enum class FactorStatus {
  ok,
  not_positive_definite,  // recoverable: the caller may regularise and retry
  failed,                 // out of memory or invalid input; not recoverable
};

class SparseCholesky {
 public:
  virtual ~SparseCholesky() = default;
  // Upper triangle, CSC: column j's rows are row_index[col_start[j] .. col_start[j+1]), sorted.
  virtual void analyze(int n, const int* col_start, const int* row_index) = 0;
  virtual FactorStatus factorize(const double* values) = 0;
  // Solves in place with the last successful factorisation.
  virtual void solve(Eigen::VectorXd& rhs_then_solution) = 0;
  // Backends that refine their solutions iteratively (supernodal) may skip it for systems the
  // caller knows to be well conditioned; a no-op elsewhere.
  virtual void set_refinement(bool enabled) { (void)enabled; }
  virtual const char* name() const = 0;
  // Nonzeros of the factor (for reports).
  virtual long factor_nonzeros() const = 0;
};

std::unique_ptr<SparseCholesky> make_sparse_cholesky(CholeskyBackend backend);

}  // namespace unfurl::sim
