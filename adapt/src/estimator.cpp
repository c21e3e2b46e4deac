#include "hexmag/adapt/estimator.h"

#include <Eigen/LU>
#include <cmath>

#include "hexmag/fem/hex8.h"
#include "hexmag/fem/stress.h"

namespace hexmag::adapt {

double complementary_energy_density(const Eigen::Matrix<double, 6, 1>& s, const fem::Material& m) {
  const double normal = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
  const double cross = s[0] * s[1] + s[1] * s[2] + s[0] * s[2];
  const double shear = s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
  return (normal - 2 * m.nu * cross + 2 * (1 + m.nu) * shear) / m.E;
}

ErrorEstimate zz_estimate(const HexMesh& mesh, const fem::Material& m, const Eigen::VectorXd& u, int quadrature) {
  ErrorEstimate r;
  r.recovered = fem::nodal_stress(mesh, m, u);
  const fem::Hex8Quadrature q = fem::hex8_quadrature(quadrature);
  r.eta.resize(mesh.H.rows());
  double err2 = 0, norm2 = 0;
  const double lambda = m.lambda(), mu = m.mu();
  for (Eigen::Index e = 0; e < mesh.H.rows(); ++e) {
    fem::Corners X;
    Eigen::Matrix<double, 8, 3> U;
    Eigen::Matrix<double, 8, 6> S;
    for (int k = 0; k < 8; ++k) {
      X.row(k) = mesh.V.row(mesh.H(e, k));
      U.row(k) = u.segment<3>(3 * mesh.H(e, k)).transpose();
      S.row(k) = r.recovered.row(mesh.H(e, k));
    }
    double ee = 0, en = 0;
    for (size_t g = 0; g < q.weights.size(); ++g) {
      const Eigen::Matrix3d J = X.transpose() * q.dN[g];
      const double det = J.determinant();
      const Eigen::Matrix3d grad = U.transpose() * (q.dN[g] * J.inverse());
      const Eigen::Matrix3d eps = 0.5 * (grad + grad.transpose());
      const Eigen::Matrix3d sig = lambda * eps.trace() * Eigen::Matrix3d::Identity() + 2 * mu * eps;
      Eigen::Matrix<double, 6, 1> sh;
      sh << sig(0, 0), sig(1, 1), sig(2, 2), sig(1, 2), sig(0, 2), sig(0, 1);
      const Eigen::Matrix<double, 6, 1> star = S.transpose() * q.N[g];
      const double w = q.weights[g] * std::abs(det);
      ee += w * complementary_energy_density(star - sh, m);
      en += w * complementary_energy_density(sh, m);
    }
    r.eta[e] = std::sqrt(std::max(ee, 0.0));
    err2 += ee;
    norm2 += en;
  }
  r.eta_total = std::sqrt(std::max(err2, 0.0));
  r.energy_norm = std::sqrt(std::max(norm2, 0.0));
  const double denom = std::sqrt(norm2 + err2);
  r.relative = denom > 0 ? r.eta_total / denom : 0;
  return r;
}

}  // namespace hexmag::adapt
