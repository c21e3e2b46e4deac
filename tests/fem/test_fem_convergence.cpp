// Manufactured solution on the unit cube: u = a sin(pi x) sin(pi y) sin(pi z), zero on the
// boundary, body force b = -div sigma(u).  Q1 theory: energy-norm error O(h), L2 error O(h^2).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "hexmag/fem/assemble.h"
#include "hexmag/fem/boundary.h"
#include "hexmag/fem/solve.h"
#include "hexmag/fem/stress.h"
#include "test_util.h"

using namespace hexmag;
using namespace hexmag::fem;

namespace {

const double kPi = std::acos(-1.0);
const Eigen::Vector3d kA(1.0, 2.0, -1.0);

double phi(const Eigen::Vector3d& x) { return std::sin(kPi * x[0]) * std::sin(kPi * x[1]) * std::sin(kPi * x[2]); }

Eigen::Vector3d grad_phi(const Eigen::Vector3d& x) {
  const Eigen::Array3d s = (kPi * x.array()).sin(), c = (kPi * x.array()).cos();
  return kPi * Eigen::Vector3d(c[0] * s[1] * s[2], s[0] * c[1] * s[2], s[0] * s[1] * c[2]);
}

Eigen::Matrix3d hess_phi(const Eigen::Vector3d& x) {
  const Eigen::Array3d s = (kPi * x.array()).sin(), c = (kPi * x.array()).cos();
  Eigen::Matrix3d H;
  H(0, 0) = H(1, 1) = H(2, 2) = -kPi * kPi * s[0] * s[1] * s[2];
  H(0, 1) = H(1, 0) = kPi * kPi * c[0] * c[1] * s[2];
  H(0, 2) = H(2, 0) = kPi * kPi * c[0] * s[1] * c[2];
  H(1, 2) = H(2, 1) = kPi * kPi * s[0] * c[1] * c[2];
  return H;
}

struct Errors {
  double energy, l2;
};

Errors solve_and_measure(int n, const Material& m) {
  const HexMesh mesh = test::grid(n, n, n);
  SparseMatrix K;
  AssemblyParams ap;
  ap.quadrature = 3;
  EXPECT_TRUE(assemble(mesh, m, ap, K).ok());
  Eigen::VectorXd f = Eigen::VectorXd::Zero(K.rows());
  const double lam = m.lambda(), mu = m.mu();
  add_body_force(mesh, [&](const Eigen::Vector3d& x) -> Eigen::Vector3d {
    // div sigma = mu lap u + (lambda + mu) grad div u
    return -(mu * (-3 * kPi * kPi * phi(x)) * kA + (lam + mu) * hess_phi(x) * kA);
  }, 4, f);
  Dirichlet bc;
  std::vector<int> boundary;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    const Eigen::Array3d p = mesh.V.row(v).transpose().array();
    if ((p < 1e-12).any() || (p > 1 - 1e-12).any()) boundary.push_back(static_cast<int>(v));
  }
  bc.fix(boundary);
  StaticResult r;
  EXPECT_TRUE(solve_static(mesh, K, f, bc, StaticParams{}, r).ok());
  // Integrate the errors with a 4-point rule.
  const Hex8Quadrature q = hex8_quadrature(4);
  double e2 = 0, l2 = 0;
  for (int h = 0; h < mesh.H.rows(); ++h) {
    Corners X;
    Eigen::Matrix<double, 8, 3> U;
    for (int k = 0; k < 8; ++k) {
      X.row(k) = mesh.V.row(mesh.H(h, k));
      U.row(k) = r.u.segment<3>(3 * mesh.H(h, k)).transpose();
    }
    for (size_t p = 0; p < q.weights.size(); ++p) {
      const Eigen::Matrix3d J = X.transpose() * q.dN[p];
      const double w = q.weights[p] * J.determinant();
      const Eigen::Vector3d x = X.transpose() * q.N[p];
      const Eigen::Matrix3d grad_h = U.transpose() * (q.dN[p] * J.inverse());
      const Eigen::Matrix3d grad = kA * grad_phi(x).transpose();
      const Eigen::Matrix3d e = 0.5 * ((grad - grad_h) + (grad - grad_h).transpose());
      e2 += w * (lam * e.trace() * e.trace() + 2 * mu * (e.array() * e.array()).sum());
      l2 += w * (phi(x) * kA - U.transpose() * q.N[p]).squaredNorm();
    }
  }
  return {std::sqrt(e2), std::sqrt(l2)};
}

}  // namespace

TEST(FemConvergence, ManufacturedSolutionRates) {
  Material m;
  m.E = 10;
  m.nu = 0.3;
  std::vector<Errors> e;
  for (int n : {4, 8, 16}) e.push_back(solve_and_measure(n, m));
  for (size_t i = 1; i < e.size(); ++i) {
    const double re = std::log2(e[i - 1].energy / e[i].energy);
    const double rl = std::log2(e[i - 1].l2 / e[i].l2);
    RecordProperty("energy_rate_" + std::to_string(i), std::to_string(re));
    RecordProperty("l2_rate_" + std::to_string(i), std::to_string(rl));
    EXPECT_NEAR(re, 1.0, 0.12) << "energy-norm rate between levels " << i - 1 << " and " << i;
    EXPECT_NEAR(rl, 2.0, 0.25) << "L2 rate between levels " << i - 1 << " and " << i;
  }
}

TEST(FemStress, UniaxialTensionIsExact) {
  // A bar pulled by a uniform traction s: sigma_xx = s everywhere, von Mises = s.
  const HexMesh mesh = test::grid(4, 2, 2, 4, 1, 1);
  Material m;
  m.E = 200;
  m.nu = 0.25;
  SparseMatrix K;
  ASSERT_TRUE(assemble(mesh, m, AssemblyParams{}, K).ok());
  Dirichlet bc;
  bc.fix(nodes_on_plane(mesh, 0, 0, 1e-9), 1);                       // u_x = 0 on x = 0
  bc.fix(nodes_in_box(mesh, Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(0, 0, 0)), 6);  // origin: y, z
  bc.fix(nodes_in_box(mesh, Eigen::Vector3d(-1, 0.9, -1), Eigen::Vector3d(0, 1.1, 0)), 4);  // (0,1,0): z
  Eigen::VectorXd f = Eigen::VectorXd::Zero(K.rows());
  add_traction(mesh, boundary_faces_on_plane(mesh, 0, 4, 1e-9), Eigen::Vector3d(3, 0, 0), 2, f);
  StaticResult r;
  ASSERT_TRUE(solve_static(mesh, K, f, bc, StaticParams{}, r).ok());
  const Eigen::MatrixXd S = nodal_stress(mesh, m, r.u);
  const Eigen::VectorXd vm = von_mises(S);
  for (Eigen::Index v = 0; v < S.rows(); ++v) {
    EXPECT_NEAR(S(v, 0), 3.0, 1e-9);
    for (int k = 1; k < 6; ++k) EXPECT_NEAR(S(v, k), 0.0, 1e-9);
    EXPECT_NEAR(vm[v], 3.0, 1e-9);
  }
  EXPECT_NEAR(r.max_abs_displacement[0], 3.0 / m.E * 4, 1e-10);
}
