#pragma once
/// @file solve.h
/// Static solve with Dirichlet constraints, and the two eigenproblems of modal analysis.
#include <Eigen/Core>
#include <string>

#include "hexmag/fem/assemble.h"
#include "hexmag/fem/boundary.h"
#include "hexmag/status.h"

namespace hexmag::fem {

struct StaticParams {
  /// "auto": sparse Cholesky (CHOLMOD supernodal) up to cg_above_dofs free dofs, then CG;
  /// "cholesky" or "cg" to force one.
  std::string solver = "auto";
  long long cg_above_dofs = 1500000;
  double cg_tolerance = 1e-10;  ///< relative residual
  int cg_max_iterations = 20000;
};

struct StaticResult {
  Eigen::VectorXd u;                 ///< 3#V displacements, node-major
  double strain_energy = 0;          ///< 1/2 u.K.u
  Eigen::Vector3d max_abs_displacement = Eigen::Vector3d::Zero();  ///< per component
  std::string solver;                ///< what was used
  int iterations = 0;                ///< CG iterations (0 for Cholesky)
};

/// Solve K u = f with u fixed on the Dirichlet dofs (eliminated from the system).
/// @param[in] mesh  the mesh K was assembled on (its nodes decide whether the supports hold)
/// @param[in] K     3#V x 3#V from assemble; f: 3#V loads
/// @return error if the supports leave a rigid motion free, the system is singular in round-off
///         (checked by the residual), or CG did not converge
Status solve_static(const HexMesh& mesh, const SparseMatrix& K, const Eigen::VectorXd& f,
                    const Dirichlet& bc, const StaticParams& params, StaticResult& result,
                    StageStats* stats = nullptr);

/// Whether the constrained dofs rule out every rigid motion of a connected body with nodes V.
bool supports_stop_rigid_motion(const Eigen::MatrixX3d& V, const Dirichlet& bc);

struct ModalParams {
  int modes = 6;         ///< eigenpairs wanted (non-rigid)
  double shift = 0;      ///< 0: automatic (a small negative shift below the spectrum)
  int max_iterations = 1000;
  double tolerance = 1e-12;
};

struct ModalResult {
  Eigen::VectorXd eigenvalues;  ///< increasing
  Eigen::MatrixXd vectors;      ///< 3#V x modes, K-orthogonal (M-normalized for (K, M))
  int rigid_modes_skipped = 0;
};

/// Smallest eigenvalues of K (the paper's measure).  With no Dirichlet dofs the body is free:
/// shift-invert at a negative shift, the 6 rigid-body modes (eigenvalue ~0) dropped; otherwise
/// the constrained dofs are eliminated first.
Status stiffness_eigenvalues(const SparseMatrix& K, const Dirichlet& bc, const ModalParams& params,
                             ModalResult& r, StageStats* stats = nullptr);

/// Lowest eigenpairs of K x = lambda M x.  With no Dirichlet dofs the body is free and its 6 rigid
/// modes are dropped; otherwise the constrained dofs are eliminated.
Status generalized_eigenvalues(const SparseMatrix& K, const SparseMatrix& M, const Dirichlet& bc,
                               const ModalParams& params, ModalResult& r, StageStats* stats = nullptr);

}  // namespace hexmag::fem
