#include "hexmag/fem/solve.h"

#include <Eigen/Eigenvalues>
#include <Eigen/IterativeLinearSolvers>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymEigsShiftSolver.h>
#include <Spectra/SymGEigsShiftSolver.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "spd_solver.h"

namespace hexmag::fem {
namespace {

double elapsed(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Free dofs (sorted) and the prescribed value of every constrained dof.
Status split_dofs(Eigen::Index n, const Dirichlet& bc, std::vector<int>& free_dofs,
                  Eigen::VectorXd& prescribed, std::vector<char>& fixed) {
  fixed.assign(n, 0);
  prescribed = Eigen::VectorXd::Zero(n);
  if (bc.values.size() != bc.dofs.size()) return Status::error("Dirichlet values do not match dofs");
  for (size_t i = 0; i < bc.dofs.size(); ++i) {
    const int d = bc.dofs[i];
    if (d < 0 || d >= n) return Status::error("Dirichlet dof " + std::to_string(d) + " out of range");
    if (fixed[d] && prescribed[d] != bc.values[i])
      return Status::error("dof " + std::to_string(d) + " is prescribed two different values");
    fixed[d] = 1;
    prescribed[d] = bc.values[i];
  }
  free_dofs.clear();
  for (Eigen::Index d = 0; d < n; ++d)
    if (!fixed[d]) free_dofs.push_back(static_cast<int>(d));
  if (free_dofs.empty()) return Status::error("every dof is constrained: nothing to solve");
  return {};
}

}  // namespace

bool supports_stop_rigid_motion(const Eigen::MatrixX3d& V, const Dirichlet& bc) {
  // Each constrained dof (node x, component i) pins u_i = t_i + (w x (x - c))_i of a rigid motion
  // (t, w); the motions it allows are the null space of the stacked rows.  Coordinates are
  // centred and scaled to the bounding box so the test does not depend on units.
  if (V.rows() == 0) return false;
  const Eigen::RowVector3d c = V.colwise().mean();
  const double scale = std::max(1e-300, (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm());
  Eigen::Matrix<double, 6, 6> G = Eigen::Matrix<double, 6, 6>::Zero();
  for (int d : bc.dofs) {
    const int v = d / 3, i = d % 3;
    const Eigen::Vector3d x = (V.row(v) - c).transpose() / scale;
    Eigen::Matrix<double, 6, 1> r = Eigen::Matrix<double, 6, 1>::Zero();
    r[i] = 1;
    if (i == 0) r.tail<3>() << 0, x[2], -x[1];
    if (i == 1) r.tail<3>() << -x[2], 0, x[0];
    if (i == 2) r.tail<3>() << x[1], -x[0], 0;
    G += r * r.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(G);
  return es.eigenvalues()[0] > 1e-10 * std::max(1.0, es.eigenvalues()[5]);
}

namespace {

// y = (A - sigma B)^-1 x through one sparse Cholesky factor, for Spectra.
class ShiftInvertOp {
 public:
  using Scalar = double;
  ShiftInvertOp(const SparseMatrix& A, const SparseMatrix* B) : A_(A), B_(B) {}
  Eigen::Index rows() const { return A_.rows(); }
  Eigen::Index cols() const { return A_.cols(); }
  void set_shift(double sigma) {
    SparseMatrix S = A_;
    if (B_) {
      S -= sigma * (*B_);
    } else {
      for (Eigen::Index i = 0; i < S.rows(); ++i) S.coeffRef(i, i) -= sigma;
    }
    ok_ = solver_.factor(S);
  }
  void perform_op(const double* x, double* y) const { solver_.solve(x, y); }
  bool ok() const { return ok_; }
  const std::string& method() const { return solver_.method(); }

 private:
  const SparseMatrix& A_;
  const SparseMatrix* B_;
  detail::SpdSolver solver_;
  bool ok_ = false;
};

// A negative shift: any sigma < 0 keeps the rigid modes (eigenvalue 0) nearest to it and
// K - sigma M positive definite.  Small against the lowest non-rigid eigenvalue is fastest: the
// wanted eigenvalues' images 1/(lambda - sigma) stay as spread as the eigenvalues themselves
// (measured on a 20^3 box: 4.2 s for six modes at 1e-6 of the mean-diagonal ratio, 9.7 s at
// 1e-3).  The lowest non-rigid eigenvalue sits about (element size / body size)^2 below that
// ratio, so 1e-6 holds up to ~1000 elements across.
double auto_shift(const SparseMatrix& K, const SparseMatrix* M) {
  const double dk = K.diagonal().mean();
  const double dm = M ? M->diagonal().mean() : 1.0;
  return -1e-6 * dk / dm;
}

template <class Solver>
Status run_eigs(Solver& eigs, const ModalParams& p, const char* what) {
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, p.max_iterations, p.tolerance, Spectra::SortRule::SmallestAlge);
  if (eigs.info() != Spectra::CompInfo::Successful)
    return Status::error(std::string(what) + ": the eigensolver did not converge in " +
                         std::to_string(p.max_iterations) + " restarts");
  return {};
}

// Keep eigenpairs after dropping `rigid` smallest-magnitude ones; sort increasing.
void keep_nonrigid(const Eigen::VectorXd& vals, const Eigen::MatrixXd& vecs, int rigid, int modes,
                   ModalResult& r) {
  std::vector<int> idx(vals.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return std::abs(vals[a]) < std::abs(vals[b]); });
  std::vector<int> keep(idx.begin() + std::min<int>(rigid, static_cast<int>(idx.size())), idx.end());
  std::sort(keep.begin(), keep.end(), [&](int a, int b) { return vals[a] < vals[b]; });
  if (static_cast<int>(keep.size()) > modes) keep.resize(modes);
  r.eigenvalues.resize(static_cast<Eigen::Index>(keep.size()));
  r.vectors.resize(vecs.rows(), static_cast<Eigen::Index>(keep.size()));
  for (size_t i = 0; i < keep.size(); ++i) {
    r.eigenvalues[i] = vals[keep[i]];
    r.vectors.col(i) = vecs.col(keep[i]);
  }
  r.rigid_modes_skipped = rigid;
}

// Eigenpairs to compute for `wanted` results: a margin, so that a repeated eigenvalue at the top
// of the wanted range (a cube's spectrum has triples) is not cut off by a copy that Lanczos found
// late.  Measured: without the margin the 4x4x4 cube returned two of its three 6.4743.
int with_margin(int wanted, Eigen::Index n) {
  return static_cast<int>(std::min<Eigen::Index>(n - 1, wanted + std::max(6, wanted / 2)));
}

int subspace(int nev, Eigen::Index n) {
  return static_cast<int>(std::min<Eigen::Index>(n, std::max(2 * nev + 1, nev + 20)));
}

}  // namespace

Status solve_static(const HexMesh& mesh, const SparseMatrix& K, const Eigen::VectorXd& f,
                    const Dirichlet& bc, const StaticParams& p, StaticResult& r, StageStats* stats) {
  if (K.rows() != 3 * mesh.V.rows()) return Status::error("the stiffness does not match the mesh");
  if (!supports_stop_rigid_motion(mesh.V, bc))
    return Status::error("the supports leave a rigid motion free (the constrained stiffness is singular): fix more nodes or components");
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Index n = K.rows();
  if (f.size() != n) return Status::error("load vector size does not match the stiffness");
  if (!f.allFinite()) return Status::error("the load vector has NaN or infinite entries");
  std::vector<int> free_dofs;
  Eigen::VectorXd u;
  std::vector<char> fixed;
  Status s = split_dofs(n, bc, free_dofs, u, fixed);
  if (!s) return s;
  const SparseMatrix Kff = detail::submatrix(K, free_dofs);
  // rhs = f_f - K_fc u_c
  const Eigen::VectorXd Ku = K * u;
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(free_dofs.size()));
  for (size_t i = 0; i < free_dofs.size(); ++i) rhs[i] = f[free_dofs[i]] - Ku[free_dofs[i]];
  Eigen::VectorXd x(rhs.size());
  const bool use_cg = p.solver == "cg" || (p.solver == "auto" && static_cast<long long>(free_dofs.size()) > p.cg_above_dofs);
  if (p.solver != "auto" && p.solver != "cg" && p.solver != "cholesky")
    return Status::error("unknown solver '" + p.solver + "' (auto, cholesky or cg)");
  if (use_cg) {
    Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper, Eigen::IncompleteCholesky<double>> cg;
    cg.setTolerance(p.cg_tolerance);
    cg.setMaxIterations(p.cg_max_iterations);
    cg.compute(Kff);
    if (cg.info() != Eigen::Success) return Status::error("incomplete Cholesky preconditioner failed");
    x = cg.solve(rhs);
    r.iterations = static_cast<int>(cg.iterations());
    r.solver = "cg-ic";
    if (cg.info() != Eigen::Success)
      return Status::error("CG did not converge in " + std::to_string(p.cg_max_iterations) +
                           " iterations (relative residual " + std::to_string(cg.error()) + ")");
  } else {
    detail::SpdSolver chol;
    if (!chol.factor(Kff))
      return Status::error("the constrained stiffness is singular: the supports do not prevent every rigid motion");
    chol.solve(rhs.data(), x.data());
    r.solver = chol.method();
    r.iterations = 0;
  }
  // A nearly singular system (e.g. a part of the mesh held by one node) passes the factorization
  // in round-off; its residual does not stay small.
  const double res = (Kff * x - rhs).norm(), scale = std::max(rhs.norm(), 1e-300);
  if (!x.allFinite() || res > 1e-6 * scale)
    return Status::error("the constrained stiffness is singular or ill-conditioned (relative residual " +
                         std::to_string(res / scale) + "): check the supports");
  for (size_t i = 0; i < free_dofs.size(); ++i) u[free_dofs[i]] = x[i];
  r.u = u;
  r.strain_energy = 0.5 * u.dot(K * u);
  r.max_abs_displacement.setZero();
  for (Eigen::Index v = 0; v < n / 3; ++v)
    for (int i = 0; i < 3; ++i) r.max_abs_displacement[i] = std::max(r.max_abs_displacement[i], std::abs(u[3 * v + i]));
  if (stats) {
    stats->seconds = elapsed(t0);
    stats->add("free_dofs", static_cast<double>(free_dofs.size()));
    stats->add("iterations", r.iterations);
  }
  return {};
}

namespace {

// Both eigenproblems: K x = lambda x (M == nullptr) and K x = lambda M x, free or constrained.
Status eigenpairs(const SparseMatrix& K, const SparseMatrix* M, const Dirichlet& bc, const ModalParams& p,
                  ModalResult& r, StageStats* stats, const char* what) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> free_dofs;
  Eigen::VectorXd prescribed;
  std::vector<char> fixed;
  Status s = split_dofs(K.rows(), bc, free_dofs, prescribed, fixed);
  if (!s) return s;
  const bool free_body = bc.dofs.empty();
  const SparseMatrix Kf = free_body ? K : detail::submatrix(K, free_dofs);
  SparseMatrix Mf;
  if (M) Mf = free_body ? *M : detail::submatrix(*M, free_dofs);
  const int rigid = free_body ? 6 : 0;
  if (p.modes < 1 || p.modes + rigid >= Kf.rows())
    return Status::error(std::string(what) + ": asked for more modes than the mesh has free dofs");
  const int nev = with_margin(p.modes + rigid, Kf.rows());
  const double sigma = p.shift != 0 ? p.shift : auto_shift(Kf, M ? &Mf : nullptr);
  ShiftInvertOp op(Kf, M ? &Mf : nullptr);
  auto not_pd = [&]() {
    return Status::error(std::string(what) + ": the shifted matrix is not positive definite (shift " +
                         std::to_string(sigma) + ")");
  };
  Eigen::VectorXd vals;
  Eigen::MatrixXd vecs;
  if (M) {
    Spectra::SparseSymMatProd<double> bop(Mf);
    Spectra::SymGEigsShiftSolver<ShiftInvertOp, Spectra::SparseSymMatProd<double>, Spectra::GEigsMode::ShiftInvert>
        eigs(op, bop, nev, subspace(nev, Kf.rows()), sigma);
    if (!op.ok()) return not_pd();
    s = run_eigs(eigs, p, what);
    if (!s) return s;
    vals = eigs.eigenvalues();
    vecs = eigs.eigenvectors();
  } else {
    Spectra::SymEigsShiftSolver<ShiftInvertOp> eigs(op, nev, subspace(nev, Kf.rows()), sigma);
    if (!op.ok()) return not_pd();
    s = run_eigs(eigs, p, what);
    if (!s) return s;
    vals = eigs.eigenvalues();
    vecs = eigs.eigenvectors();
  }
  if (!free_body) {  // back to all dofs, zero on the constrained ones
    Eigen::MatrixXd full = Eigen::MatrixXd::Zero(K.rows(), vecs.cols());
    for (size_t i = 0; i < free_dofs.size(); ++i) full.row(free_dofs[i]) = vecs.row(i);
    vecs.swap(full);
  }
  keep_nonrigid(vals, vecs, rigid, p.modes, r);
  if (stats) {
    stats->seconds = elapsed(t0);
    stats->add("modes", static_cast<double>(r.eigenvalues.size()));
    stats->add("shift", sigma);
  }
  return {};
}

}  // namespace

Status stiffness_eigenvalues(const SparseMatrix& K, const Dirichlet& bc, const ModalParams& p,
                             ModalResult& r, StageStats* stats) {
  return eigenpairs(K, nullptr, bc, p, r, stats, "stiffness eigenvalues");
}

Status generalized_eigenvalues(const SparseMatrix& K, const SparseMatrix& M, const Dirichlet& bc,
                               const ModalParams& p, ModalResult& r, StageStats* stats) {
  return eigenpairs(K, &M, bc, p, r, stats, "modal analysis");
}

}  // namespace hexmag::fem
