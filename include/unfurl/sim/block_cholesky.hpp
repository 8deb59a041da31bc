// Supernodal sparse Cholesky for the solver's block-sparse Newton matrices (3×3 dense blocks on
// a mesh's vertex graph), the `supernodal` SparseCholesky backend.
//
// Symbolic phase (analyze): detect the 3×3 block structure (falling back to 1×1 blocks for any
// other pattern), order the block graph with SuiteSparse AMD, build the block elimination tree
// (postordered), the block structure of L, fundamental supernodes (optionally relaxed), then
// expand to scalar supernodes with dense column-major panels and precompute every index map the
// numeric phase needs (where each input value goes, where each update entry goes).
//
// Numeric phase (factorize): right-looking supernodal. For each supernode in postorder: factor
// the dense panel (diagonal block Cholesky and the triangular solve of the rows below, one
// left-looking kernel), form the update L₂₁L₂₁ᵀ with a register-blocked AVX2 kernel into a
// scratch matrix and subtract it from the ancestors' panels through the precomputed relative row
// maps. No searching and no allocation; single-threaded and deterministic.
//
// The factor is double-buffered: a factorize() that fails (not_positive_definite) leaves the
// previous successful factorisation in place for solve().
#pragma once

#include <vector>

#include "unfurl/sim/sparse_cholesky.hpp"

namespace unfurl::sim {

struct BlockCholeskyOptions {
  // Relaxed supernode amalgamation (CHOLMOD's rule on scalar column counts): merge a child into
  // its parent when the merged supernode has at most relax_columns[k] columns and at most a
  // fraction relax_zeros[k] of explicit zeros, for some k; always when ≤ always_columns. Off by
  // default: on the IPM's matrices the 3×3-block fundamental supernodes are already ≥ 3 wide and
  // amalgamation measured slower (bench/cholesky_bench, supernodal_relaxed).
  bool relax = false;
  int always_columns = 4;
  int relax_columns[2] = {16, 48};
  double relax_zeros[3] = {0.8, 0.1, 0.05};  // the last applies to any width
  // Steps of iterative refinement in solve() against the factored values (kept as a copy): the
  // IPM's late Newton matrices mix curvatures ~1e12 apart, where one step recovers the accuracy
  // that rounding in a different elimination order loses.
  int refine_steps = 1;
  // Force 1×1 blocks even for 3×3-blocked patterns (tests).
  bool force_scalar = false;
};

class BlockCholesky final : public SparseCholesky {
 public:
  explicit BlockCholesky(BlockCholeskyOptions options = {}) : options_(options) {}

  void analyze(int n, const int* col_start, const int* row_index) override;
  FactorStatus factorize(const double* values) override;
  void solve(Eigen::VectorXd& rhs_then_solution) override;
  void set_refinement(bool enabled) override { refine_enabled_ = enabled; }
  const char* name() const override { return "supernodal"; }
  // Stored entries of L's lower trapezoids (true nonzeros plus amalgamation zeros).
  long factor_nonzeros() const override { return factor_nonzeros_; }

  // For tests and reports.
  int block_size() const { return block_; }
  int supernode_count() const { return static_cast<int>(sn_first_.size()) - 1; }
  double factor_flops() const { return flops_; }

 private:
  struct Group {  // consecutive below-rows of a supernode whose columns belong to one target
    int target;   // supernode
    int begin;    // first below-row (index into the source's below rows)
    int count;    // below-rows that are columns of the target (not necessarily consecutive)
    int run_begin, run_end;  // runs_ covering below-rows begin .. m
  };
  struct Run {  // below-rows k .. k+length map to consecutive target rows from `row`
    int k, length, row;
  };

  void substitute(double* rhs) const;  // x = A⁻¹b in place, one forward/back substitution

  BlockCholeskyOptions options_;
  int n_ = 0, block_ = 1;
  std::vector<int> perm_;  // new scalar index → old
  // Supernode s: columns sn_first_[s] .. sn_first_[s+1], panel at L[sn_offset_[s]], leading
  // dimension sn_ld_[s], below-rows rows_[sn_rows_[s] .. sn_rows_[s] + sn_below_[s]).
  std::vector<int> sn_first_, sn_ld_, sn_below_, sn_rows_, sn_groups_;
  std::vector<long> sn_offset_;
  std::vector<int> rows_;
  std::vector<Group> groups_;
  std::vector<Run> runs_;
  std::vector<long> value_dest_;  // input value index → index into L
  long factor_size_ = 0, factor_nonzeros_ = 0;
  double flops_ = 0;
  int max_update_ = 0;  // leading dimension of the update scratch (padded rows)
  std::vector<double> factor_[2], inverse_diagonal_[2];
  int active_ = -1;  // buffer with the last successful factorisation
  mutable std::vector<double> work_, gather_;
  std::vector<double> update_, rhs_, residual_;
  std::vector<int> csc_start_, csc_rows_;  // copies of the pattern, for refinement
  bool refine_enabled_ = true;
  std::vector<double> values_[2];  // the factored values, per factor buffer
};

}  // namespace unfurl::sim
