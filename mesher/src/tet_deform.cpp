#include "hexmag/tet_deform.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <vector>

#include "hexmag/tetrahedralize.h"

namespace hexmag {

Status harmonic_interior(const TetMesh& original, Eigen::Index fixed, Eigen::MatrixX3d& V) {
  const Eigen::Index nv = original.V.rows();
  if (V.rows() != nv) return Status::error("harmonic extension: position matrix has the wrong size");
  if (fixed >= nv) return {};
  if (fixed <= 0) return Status::error("harmonic extension: no boundary vertex is given");
  const Eigen::Index ni = nv - fixed;
  std::vector<Eigen::Triplet<double>> kii;
  Eigen::MatrixX3d rhs = Eigen::MatrixX3d::Zero(ni, 3);
  for (Eigen::Index t = 0; t < original.T.rows(); ++t) {
    const Eigen::Vector3d a = original.V.row(original.T(t, 0)).transpose();
    Eigen::Matrix3d D;
    for (int k = 0; k < 3; ++k) D.col(k) = original.V.row(original.T(t, k + 1)).transpose() - a;
    const double vol = D.determinant() / 6;
    if (!(vol > 0)) return Status::error("harmonic extension: tet " + std::to_string(t) + " of the original mesh is not positive");
    Eigen::Matrix<double, 4, 3> G;
    G.bottomRows<3>() = D.inverse();
    G.row(0) = -G.bottomRows<3>().colwise().sum();
    const Eigen::Matrix4d Ke = vol * G * G.transpose();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Index vi = original.T(t, i);
      if (vi < fixed) continue;
      for (int j = 0; j < 4; ++j) {
        const Eigen::Index vj = original.T(t, j);
        if (vj >= fixed)
          kii.emplace_back(static_cast<int>(vi - fixed), static_cast<int>(vj - fixed), Ke(i, j));
        else
          rhs.row(vi - fixed) -= Ke(i, j) * V.row(vj);
      }
    }
  }
  Eigen::SparseMatrix<double> K(ni, ni);
  K.setFromTriplets(kii.begin(), kii.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(K);
  if (ldlt.info() != Eigen::Success)
    return Status::error("harmonic extension: the interior system is singular (an interior vertex without a path to the surface?)");
  const Eigen::MatrixX3d X = ldlt.solve(rhs);
  if (ldlt.info() != Eigen::Success || !X.allFinite())
    return Status::error("harmonic extension: the interior solve failed");
  V.bottomRows(ni) = X;
  return {};
}

}  // namespace hexmag
