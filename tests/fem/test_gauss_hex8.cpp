#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "hexmag/fem/gauss.h"
#include "hexmag/fem/hex8.h"

using namespace hexmag::fem;

TEST(Gauss, ExactToDegree2nMinus1) {
  for (int n = 1; n <= 12; ++n) {
    const GaussRule g = gauss_legendre(n);
    ASSERT_EQ(static_cast<int>(g.points.size()), n);
    for (int k = 0; k <= 2 * n; ++k) {
      double q = 0;
      for (int i = 0; i < n; ++i) q += g.weights[i] * std::pow(g.points[i], k);
      const double exact = k % 2 ? 0.0 : 2.0 / (k + 1);
      if (k <= 2 * n - 1) {
        EXPECT_NEAR(q, exact, 1e-14) << "n=" << n << " degree " << k;
      } else {
        EXPECT_GT(std::abs(q - exact), 1e-9) << "n=" << n << " must not be exact for degree " << k;
      }
    }
  }
}

TEST(Gauss, NodesInsideAndSymmetric) {
  for (int n : {1, 2, 5, 10, 12, 30}) {
    const GaussRule g = gauss_legendre(n);
    for (int i = 0; i < n; ++i) {
      EXPECT_GT(g.weights[i], 0);
      EXPECT_LT(std::abs(g.points[i]), 1.0);
      EXPECT_NEAR(g.points[i], -g.points[n - 1 - i], 1e-15);
      if (i > 0) {
        EXPECT_GT(g.points[i], g.points[i - 1]);
      }
    }
  }
  EXPECT_NEAR(gauss_legendre(2).points[1], 1 / std::sqrt(3.0), 4e-16);
}

TEST(Hex8, PartitionOfUnityAndNodalInterpolation) {
  for (const Eigen::Vector3d& xi : {Eigen::Vector3d(0.1, -0.7, 0.3), Eigen::Vector3d(-1, 1, 0.5)}) {
    EXPECT_NEAR(hex8_shape(xi).sum(), 1.0, 1e-15);
    EXPECT_LT(hex8_shape_gradient(xi).colwise().sum().norm(), 1e-15);
  }
  for (int a = 0; a < 8; ++a) {
    const Eigen::Vector3d xi(kHex8Corners[a][0], kHex8Corners[a][1], kHex8Corners[a][2]);
    const auto N = hex8_shape(xi);
    for (int b = 0; b < 8; ++b) EXPECT_NEAR(N[b], a == b ? 1.0 : 0.0, 1e-15);
  }
}

TEST(Hex8, UnitCubeStiffnessSpectrumMatchesReference) {
  // ../shared/reference/fem_reference.md section 1: E = 1, nu = 0.3, 10 points per direction.
  Corners X;
  X << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  Material m;
  ElementMatrix K;
  ASSERT_TRUE(hex8_stiffness(X, m, hex8_quadrature(10), K));
  EXPECT_LT((K - K.transpose()).norm(), 1e-15 * K.norm());
  Eigen::SelfAdjointEigenSolver<ElementMatrix> es(K);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double ref[18] = {0.0641025641026, 0.0641025641026, 0.117521367521, 0.117521367521, 0.117521367521,
                          0.192307692308,  0.192307692308,  0.192307692308, 0.256410256410, 0.384615384615,
                          0.384615384615,  0.384615384615,  0.384615384615, 0.384615384615, 0.384615384615,
                          0.384615384615,  0.384615384615,  1.25};
  for (int i = 0; i < 6; ++i) EXPECT_LT(std::abs(ev[i]), 1e-14) << "rigid mode " << i;
  for (int i = 0; i < 18; ++i) EXPECT_NEAR(ev[6 + i], ref[i], 1e-12) << "eigenvalue " << 6 + i;
  EXPECT_NEAR(ev[23], m.mu() + 1.5 * m.lambda(), 1e-13);
}

TEST(Hex8, MassSumsToTotalMass) {
  Corners X;
  X << 0, 0, 0, 2, 0, 0, 2, 1, 0, 0, 1, 0, 0, 0, 3, 2, 0, 3, 2, 1, 3, 0, 1, 3;
  Material m;
  m.rho = 2.5;
  ElementMatrix M;
  ASSERT_TRUE(hex8_mass(X, m, hex8_quadrature(3), M));
  EXPECT_NEAR(M.sum(), 3 * 2.5 * 6.0, 1e-12);  // three components, volume 6
}

TEST(Hex8, InvertedElementRefused) {
  Corners X;
  X << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  X.col(0) *= -1;
  ElementMatrix K;
  EXPECT_FALSE(hex8_stiffness(X, Material{}, hex8_quadrature(2), K));
  EXPECT_TRUE((hex8_corner_jacobians(X).array() < 0).all());
}
