#include <gtest/gtest.h>

#include <cmath>

#include "hexmag/shapes.h"
#include "hexmag/tet_deform.h"
#include "hexmag/tetrahedralize.h"

using namespace hexmag;

namespace {

TetMesh sphere_tets() {
  const TriMesh s = uv_sphere(1.0, 24);
  TetMesh t;
  TetParams p;
  p.max_volume_rel = 2e-4;
  EXPECT_TRUE(tetrahedralize(s, p, t).ok());
  EXPECT_GT(t.V.rows(), s.V.rows() + 50);  // interior Steiner points to move
  return t;
}

}  // namespace

TEST(HarmonicInterior, ReproducesAnAffineMapExactly) {
  const TetMesh t = sphere_tets();
  const Eigen::Index nb = uv_sphere(1.0, 24).V.rows();
  Eigen::Matrix3d A;
  A << 2.0, 0.3, -0.1, 0.2, 0.7, 0.4, -0.3, 0.1, 1.5;
  const Eigen::RowVector3d b(0.5, -2.0, 3.0);
  const Eigen::MatrixX3d exact = (t.V * A.transpose()).rowwise() + b;
  Eigen::MatrixX3d V = t.V;
  V.topRows(nb) = exact.topRows(nb);
  ASSERT_TRUE(harmonic_interior(t, nb, V).ok());
  EXPECT_LT((V - exact).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(HarmonicInterior, InteriorStaysInsideForARadialBulge) {
  // A non-affine boundary map (radius r -> r * (1 + 0.5 z)): a harmonic extension obeys the
  // maximum principle, so every interior coordinate stays within the boundary's range.
  const TetMesh t = sphere_tets();
  const Eigen::Index nb = uv_sphere(1.0, 24).V.rows();
  Eigen::MatrixX3d V = t.V;
  for (Eigen::Index i = 0; i < nb; ++i) V.row(i) *= 1 + 0.5 * t.V(i, 2);
  ASSERT_TRUE(harmonic_interior(t, nb, V).ok());
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(V.col(k).tail(V.rows() - nb).maxCoeff(), V.col(k).head(nb).maxCoeff() + 1e-9);
    EXPECT_GE(V.col(k).tail(V.rows() - nb).minCoeff(), V.col(k).head(nb).minCoeff() - 1e-9);
  }
}

