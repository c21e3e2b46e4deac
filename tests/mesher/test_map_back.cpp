#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

#include "hexmag/map_back.h"
#include "hexmag/shapes.h"
#include "hexmag/tetrahedralize.h"

using namespace hexmag;

namespace {

struct Pair {
  TetMesh original, deformed;
  Eigen::Matrix3d A;
  Eigen::Vector3d b;
};

// A sphere's tets and their image under an affine map.
Pair affine_pair() {
  Pair p;
  EXPECT_TRUE(tetrahedralize(uv_sphere(1.0, 20), TetParams{}, p.original).ok());
  p.A << 2.0, 0.3, -0.1, 0.2, 0.7, 0.4, -0.3, 0.1, 1.5;
  p.b = Eigen::Vector3d(0.5, -2.0, 3.0);
  p.deformed = p.original;
  p.deformed.V = (p.original.V * p.A.transpose()).rowwise() + p.b.transpose();
  return p;
}

}  // namespace

TEST(MapBack, InvertsAnAffineMapExactlyInside) {
  const Pair p = affine_pair();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  Eigen::MatrixX3d Y0(500, 3);  // points of the original ball
  for (int i = 0; i < 500; ++i) Y0.row(i) << u(rng), u(rng), u(rng);
  const Eigen::MatrixX3d X = (Y0 * p.A.transpose()).rowwise() + p.b.transpose();
  Eigen::MatrixX3d Y;
  MapBackReport r;
  ASSERT_TRUE(map_back(p.deformed, p.original, X, Y, &r).ok());
  EXPECT_EQ(r.points, 500);
  EXPECT_EQ(r.outside, 0);
  EXPECT_LT((Y - Y0).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(MapBack, MeshVerticesGoToTheirOriginals) {
  const Pair p = affine_pair();
  Eigen::MatrixX3d Y;
  ASSERT_TRUE(map_back(p.deformed, p.original, p.deformed.V, Y).ok());
  EXPECT_LT((Y - p.original.V).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(MapBack, PointsAHairOutsideGoToTheNearestTet) {
  const Pair p = affine_pair();
  // surface vertices pushed outward by 1e-4 of the diagonal
  const TriMesh s = uv_sphere(1.0, 20);
  Eigen::MatrixX3d Y0 = s.V * (1 + 1e-4);
  const Eigen::MatrixX3d X = (Y0 * p.A.transpose()).rowwise() + p.b.transpose();
  Eigen::MatrixX3d Y;
  MapBackReport r;
  ASSERT_TRUE(map_back(p.deformed, p.original, X, Y, &r).ok());
  EXPECT_GT(r.outside, 0);
  EXPECT_LT(r.max_outside_rel, 1e-3);
  // they land on (or just inside) the original surface, next to where they started
  EXPECT_LT((Y - s.V).rowwise().norm().maxCoeff(), 1e-3);
}

TEST(MapBack, DifferentConnectivityIsAnError) {
  Pair p = affine_pair();
  std::swap(p.deformed.T(0, 0), p.deformed.T(0, 1));
  Eigen::MatrixX3d Y;
  const Status s = map_back(p.deformed, p.original, p.deformed.V, Y);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("connectivity"), std::string::npos);
}
