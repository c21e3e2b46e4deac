#include "hexmag/fem/hex8.h"

#include <Eigen/LU>
#include <cmath>

namespace hexmag::fem {

const double kHex8Corners[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                   {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};

Eigen::Matrix<double, 8, 1> hex8_shape(const Eigen::Vector3d& xi) {
  Eigen::Matrix<double, 8, 1> N;
  for (int a = 0; a < 8; ++a)
    N[a] = 0.125 * (1 + kHex8Corners[a][0] * xi[0]) * (1 + kHex8Corners[a][1] * xi[1]) *
           (1 + kHex8Corners[a][2] * xi[2]);
  return N;
}

Eigen::Matrix<double, 8, 3> hex8_shape_gradient(const Eigen::Vector3d& xi) {
  Eigen::Matrix<double, 8, 3> d;
  for (int a = 0; a < 8; ++a) {
    const double sx = kHex8Corners[a][0], sy = kHex8Corners[a][1], sz = kHex8Corners[a][2];
    d(a, 0) = 0.125 * sx * (1 + sy * xi[1]) * (1 + sz * xi[2]);
    d(a, 1) = 0.125 * sy * (1 + sx * xi[0]) * (1 + sz * xi[2]);
    d(a, 2) = 0.125 * sz * (1 + sx * xi[0]) * (1 + sy * xi[1]);
  }
  return d;
}

Hex8Quadrature hex8_quadrature(int n) {
  const GaussRule g = gauss_legendre(n);
  Hex8Quadrature q;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d xi(g.points[i], g.points[j], g.points[k]);
        q.xi.push_back(xi);
        q.weights.push_back(g.weights[i] * g.weights[j] * g.weights[k]);
        q.N.push_back(hex8_shape(xi));
        q.dN.push_back(hex8_shape_gradient(xi));
      }
  return q;
}

bool hex8_matrices(const Corners& X, const Material& m, const Hex8Quadrature& q, ElementMatrix& K,
                   ElementMatrix* M) {
  // K_(a,i)(b,j) = lambda H_(a,i)(b,j) + mu H_(a,j)(b,i) + mu delta_ij sum_k H_(a,k)(b,k), with
  // H = sum_q w det J g g^T and g the 24 physical gradients (g_(a,i) = dN_a/dx_i).  The points'
  // scaled gradients are stacked as the columns of Gs and H = Gs Gs^T is one symmetric rank-k
  // update: 1.5x faster than a rank-1 update per point (104 vs 157 us per element at 10^3 points).
  const int nq = static_cast<int>(q.weights.size());
  thread_local Eigen::Matrix<double, 24, Eigen::Dynamic> Gs;
  thread_local Eigen::Matrix<double, 8, Eigen::Dynamic> Ns;
  Gs.resize(24, nq);
  if (M) Ns.resize(8, nq);
  for (int p = 0; p < nq; ++p) {
    const Eigen::Matrix3d J = X.transpose() * q.dN[p];  // J_ik = dx_i / dxi_k
    const double det = J.determinant();
    if (!(det > 0)) return false;
    const Eigen::Matrix<double, 8, 3> G = q.dN[p] * J.inverse();  // dN_a/dx_i
    const double s = std::sqrt(q.weights[p] * det);
    for (int a = 0; a < 8; ++a)
      for (int i = 0; i < 3; ++i) Gs(3 * a + i, p) = s * G(a, i);
    if (M) Ns.col(p) = (s * std::sqrt(m.rho)) * q.N[p];
  }
  Eigen::Matrix<double, 24, 24> H = Eigen::Matrix<double, 24, 24>::Zero();
  H.selfadjointView<Eigen::Lower>().rankUpdate(Gs);
  H = H.selfadjointView<Eigen::Lower>();
  const double lam = m.lambda(), mu = m.mu();
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b) {
      const double tr = H(3 * a, 3 * b) + H(3 * a + 1, 3 * b + 1) + H(3 * a + 2, 3 * b + 2);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          K(3 * a + i, 3 * b + j) =
              lam * H(3 * a + i, 3 * b + j) + mu * H(3 * a + j, 3 * b + i) + (i == j ? mu * tr : 0.0);
    }
  if (M) {
    Eigen::Matrix<double, 8, 8> S = Eigen::Matrix<double, 8, 8>::Zero();
    S.selfadjointView<Eigen::Lower>().rankUpdate(Ns);
    S = S.selfadjointView<Eigen::Lower>();
    M->setZero();
    for (int a = 0; a < 8; ++a)
      for (int b = 0; b < 8; ++b)
        for (int i = 0; i < 3; ++i) (*M)(3 * a + i, 3 * b + i) = S(a, b);
  }
  return true;
}

bool hex8_stiffness(const Corners& X, const Material& m, const Hex8Quadrature& q, ElementMatrix& K) {
  return hex8_matrices(X, m, q, K, nullptr);
}

bool hex8_mass(const Corners& X, const Material& m, const Hex8Quadrature& q, ElementMatrix& M) {
  Eigen::Matrix<double, 8, 8> S = Eigen::Matrix<double, 8, 8>::Zero();
  for (size_t p = 0; p < q.weights.size(); ++p) {
    const double det = (X.transpose() * q.dN[p]).determinant();
    if (!(det > 0)) return false;
    S.noalias() += (q.weights[p] * det * m.rho) * q.N[p] * q.N[p].transpose();
  }
  M.setZero();
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b)
      for (int i = 0; i < 3; ++i) M(3 * a + i, 3 * b + i) = S(a, b);
  return true;
}

Eigen::Matrix<double, 8, 1> hex8_corner_jacobians(const Corners& X) {
  Eigen::Matrix<double, 8, 1> d;
  for (int a = 0; a < 8; ++a) {
    const Eigen::Vector3d xi(kHex8Corners[a][0], kHex8Corners[a][1], kHex8Corners[a][2]);
    d[a] = (X.transpose() * hex8_shape_gradient(xi)).determinant();
  }
  return d;
}

}  // namespace hexmag::fem
