#include "spd_solver.h"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <vector>

namespace hexmag::fem::detail {

struct SpdSolver::Impl {
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> cholmod;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;
  bool use_cholmod = true;
};

SpdSolver::SpdSolver() : impl_(std::make_unique<Impl>()) {
  impl_->cholmod.cholmod().print = 0;  // failures come back as false, not as text on stderr
}
SpdSolver::~SpdSolver() = default;

bool SpdSolver::factor(const Eigen::SparseMatrix<double>& A) {
  n_ = A.rows();
  impl_->cholmod.compute(A);
  if (impl_->cholmod.info() == Eigen::Success) {
    impl_->use_cholmod = true;
    method_ = "cholmod-supernodal";
    return true;
  }
  impl_->use_cholmod = false;
  impl_->ldlt.compute(A);
  method_ = "eigen-ldlt";
  if (impl_->ldlt.info() != Eigen::Success) return false;
  // LDLT accepts indefinite matrices; positive definiteness needs D > 0.
  return (impl_->ldlt.vectorD().array() > 0).all();
}

void SpdSolver::solve(const double* b, double* x) const {
  Eigen::Map<const Eigen::VectorXd> bv(b, n_);
  Eigen::Map<Eigen::VectorXd> xv(x, n_);
  if (impl_->use_cholmod)
    xv = impl_->cholmod.solve(bv);
  else
    xv = impl_->ldlt.solve(bv);
}

Eigen::SparseMatrix<double> submatrix(const Eigen::SparseMatrix<double>& A, const std::vector<int>& keep) {
  std::vector<int> map(A.rows(), -1);
  for (size_t i = 0; i < keep.size(); ++i) map[keep[i]] = static_cast<int>(i);
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<size_t>(A.nonZeros()));
  for (int c : keep)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it)
      if (map[it.row()] >= 0) t.emplace_back(map[it.row()], map[c], it.value());
  Eigen::SparseMatrix<double> S(static_cast<Eigen::Index>(keep.size()), static_cast<Eigen::Index>(keep.size()));
  S.setFromTriplets(t.begin(), t.end());
  return S;
}

}  // namespace hexmag::fem::detail
