#pragma once
// Sparse symmetric positive-definite factorization: CHOLMOD's supernodal Cholesky (fast on
// OpenBLAS), falling back to Eigen's SimplicialLDLT if CHOLMOD fails.  Internal to fem.
#include <Eigen/SparseCore>
#include <memory>
#include <string>

namespace hexmag::fem::detail {

class SpdSolver {
 public:
  SpdSolver();
  ~SpdSolver();
  /// Factor A (full symmetric storage; the lower triangle is read).  false if not positive definite.
  bool factor(const Eigen::SparseMatrix<double>& A);
  /// x = A^-1 b
  void solve(const double* b, double* x) const;
  Eigen::Index size() const { return n_; }
  const std::string& method() const { return method_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Eigen::Index n_ = 0;
  std::string method_;
};

/// Extract A(keep, keep) for the sorted index list keep.
Eigen::SparseMatrix<double> submatrix(const Eigen::SparseMatrix<double>& A, const std::vector<int>& keep);

}  // namespace hexmag::fem::detail
