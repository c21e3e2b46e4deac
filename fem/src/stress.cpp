#include "hexmag/fem/stress.h"

#include <Eigen/LU>
#include <cmath>

#include "hexmag/fem/hex8.h"

namespace hexmag::fem {

Stress element_stress(const HexMesh& mesh, const Material& m, const Eigen::VectorXd& u, int h,
                      const Eigen::Vector3d& xi) {
  Corners X;
  Eigen::Matrix<double, 8, 3> U;
  for (int k = 0; k < 8; ++k) {
    X.row(k) = mesh.V.row(mesh.H(h, k));
    U.row(k) = u.segment<3>(3 * mesh.H(h, k)).transpose();
  }
  const Eigen::Matrix<double, 8, 3> dN = hex8_shape_gradient(xi);
  const Eigen::Matrix3d J = X.transpose() * dN;
  const Eigen::Matrix<double, 8, 3> G = dN * J.inverse();
  const Eigen::Matrix3d grad = U.transpose() * G;  // du_i / dx_j
  const Eigen::Matrix3d eps = 0.5 * (grad + grad.transpose());
  const Eigen::Matrix3d sig = m.lambda() * eps.trace() * Eigen::Matrix3d::Identity() + 2 * m.mu() * eps;
  Stress s;
  s << sig(0, 0), sig(1, 1), sig(2, 2), sig(1, 2), sig(0, 2), sig(0, 1);
  return s;
}

Eigen::MatrixXd nodal_stress(const HexMesh& mesh, const Material& m, const Eigen::VectorXd& u) {
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(mesh.V.rows(), 6);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(mesh.V.rows());
  for (int h = 0; h < mesh.H.rows(); ++h)
    for (int a = 0; a < 8; ++a) {
      const Eigen::Vector3d xi(kHex8Corners[a][0], kHex8Corners[a][1], kHex8Corners[a][2]);
      S.row(mesh.H(h, a)) += element_stress(mesh, m, u, h, xi).transpose();
      count[mesh.H(h, a)] += 1;
    }
  for (Eigen::Index v = 0; v < S.rows(); ++v)
    if (count[v] > 0) S.row(v) /= count[v];
  return S;
}

Eigen::VectorXd von_mises(const Eigen::MatrixXd& s) {
  Eigen::VectorXd vm(s.rows());
  for (Eigen::Index i = 0; i < s.rows(); ++i) {
    const double a = s(i, 0) - s(i, 1), b = s(i, 1) - s(i, 2), c = s(i, 2) - s(i, 0);
    vm[i] = std::sqrt(0.5 * (a * a + b * b + c * c) + 3 * (s(i, 3) * s(i, 3) + s(i, 4) * s(i, 4) + s(i, 5) * s(i, 5)));
  }
  return vm;
}

}  // namespace hexmag::fem
