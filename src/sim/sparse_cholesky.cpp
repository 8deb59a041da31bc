#include "unfurl/sim/sparse_cholesky.hpp"

#include "unfurl/sim/block_cholesky.hpp"

#include <cholmod.h>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <stdexcept>

namespace unfurl::sim {

std::string to_string(CholeskyBackend backend) {
  switch (backend) {
    case CholeskyBackend::cholmod:
      return "cholmod";
    case CholeskyBackend::eigen:
      return "eigen";
    case CholeskyBackend::supernodal:
      return "supernodal";
  }
  return "unknown";
}

bool parse_cholesky_backend(const std::string& name, CholeskyBackend& out) {
  if (name == "cholmod") {
    out = CholeskyBackend::cholmod;
  } else if (name == "eigen") {
    out = CholeskyBackend::eigen;
  } else if (name == "supernodal") {
    out = CholeskyBackend::supernodal;
  } else {
    return false;
  }
  return true;
}

namespace {

class CholmodCholesky final : public SparseCholesky {
 public:
  CholmodCholesky() {
    cholmod_start(&common_);
    common_.supernodal = CHOLMOD_SIMPLICIAL;
    common_.final_ll = 1;  // keep LL' so solves skip the diagonal
    common_.nmethods = 1;
    common_.method[0].ordering = CHOLMOD_AMD;
    common_.postorder = 1;
    common_.print = 0;
    common_.quick_return_if_not_posdef = 1;
  }
  ~CholmodCholesky() override {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    if (x_) cholmod_free_dense(&x_, &common_);
    if (y_) cholmod_free_dense(&y_, &common_);
    if (e_) cholmod_free_dense(&e_, &common_);
    if (b_) cholmod_free_dense(&b_, &common_);
    cholmod_finish(&common_);
  }
  CholmodCholesky(const CholmodCholesky&) = delete;
  CholmodCholesky& operator=(const CholmodCholesky&) = delete;

  void analyze(int n, const int* col_start, const int* row_index) override {
    n_ = n;
    matrix_ = {};
    matrix_.nrow = matrix_.ncol = static_cast<size_t>(n);
    matrix_.nzmax = static_cast<size_t>(col_start[n]);
    matrix_.p = const_cast<int*>(col_start);
    matrix_.i = const_cast<int*>(row_index);
    matrix_.x = nullptr;
    matrix_.stype = 1;  // upper triangle stored
    matrix_.itype = CHOLMOD_INT;
    matrix_.xtype = CHOLMOD_PATTERN;
    matrix_.dtype = CHOLMOD_DOUBLE;
    matrix_.sorted = 1;
    matrix_.packed = 1;
    if (factor_) cholmod_free_factor(&factor_, &common_);
    factor_ = cholmod_analyze(&matrix_, &common_);
    if (factor_ == nullptr) throw std::runtime_error("cholmod_analyze failed");
    matrix_.xtype = CHOLMOD_REAL;
    if (b_) cholmod_free_dense(&b_, &common_);
    b_ = cholmod_allocate_dense(n, 1, n, CHOLMOD_REAL, &common_);
  }

  FactorStatus factorize(const double* values) override {
    matrix_.x = const_cast<double*>(values);
    const int ok = cholmod_factorize(&matrix_, factor_, &common_);
    if (!ok || common_.status < CHOLMOD_OK) return FactorStatus::failed;
    if (common_.status == CHOLMOD_NOT_POSDEF) return FactorStatus::not_positive_definite;
    return FactorStatus::ok;
  }

  void solve(Eigen::VectorXd& rhs) override {
    std::copy(rhs.data(), rhs.data() + n_, static_cast<double*>(b_->x));
    // cholmod_solve2 reuses x_, y_, e_ between calls: no allocation per solve.
    cholmod_solve2(CHOLMOD_A, factor_, b_, nullptr, &x_, nullptr, &y_, &e_, &common_);
    const double* x = static_cast<const double*>(x_->x);
    std::copy(x, x + n_, rhs.data());
  }

  const char* name() const override { return "cholmod"; }
  long factor_nonzeros() const override {
    if (!factor_ || !factor_->nz) return 0;
    long total = 0;
    const int* nz = static_cast<const int*>(factor_->nz);
    for (int j = 0; j < n_; ++j) total += nz[j];
    return total;
  }

 private:
  cholmod_common common_{};
  cholmod_sparse matrix_{};
  cholmod_factor* factor_ = nullptr;
  cholmod_dense* b_ = nullptr;
  cholmod_dense* x_ = nullptr;
  cholmod_dense* y_ = nullptr;
  cholmod_dense* e_ = nullptr;
  int n_ = 0;
};

class EigenCholesky final : public SparseCholesky {
 public:
  void analyze(int n, const int* col_start, const int* row_index) override {
    n_ = n;
    col_start_ = col_start;
    row_index_ = row_index;
    values_.assign(static_cast<size_t>(col_start[n]), 0.0);
    const Eigen::Map<const Eigen::SparseMatrix<double>> pattern(n, n, col_start[n], col_start,
                                                                row_index, values_.data());
    llt_.analyzePattern(pattern);
  }
  FactorStatus factorize(const double* values) override {
    const Eigen::Map<const Eigen::SparseMatrix<double>> matrix(n_, n_, col_start_[n_], col_start_,
                                                               row_index_, values);
    llt_.factorize(matrix);
    switch (llt_.info()) {
      case Eigen::Success:
        return FactorStatus::ok;
      case Eigen::NumericalIssue:
        return FactorStatus::not_positive_definite;
      default:
        return FactorStatus::failed;
    }
  }
  void solve(Eigen::VectorXd& rhs) override { rhs = llt_.solve(rhs); }
  const char* name() const override { return "eigen"; }
  long factor_nonzeros() const override { return llt_.matrixL().nestedExpression().nonZeros(); }

 private:
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::AMDOrdering<int>> llt_;
  std::vector<double> values_;
  const int* col_start_ = nullptr;
  const int* row_index_ = nullptr;
  int n_ = 0;
};

}  // namespace

std::unique_ptr<SparseCholesky> make_sparse_cholesky(CholeskyBackend backend) {
  switch (backend) {
    case CholeskyBackend::cholmod:
      return std::make_unique<CholmodCholesky>();
    case CholeskyBackend::eigen:
      return std::make_unique<EigenCholesky>();
    case CholeskyBackend::supernodal:
      return std::make_unique<BlockCholesky>();
  }
  throw std::invalid_argument("unknown Cholesky backend");
}

}  // namespace unfurl::sim
