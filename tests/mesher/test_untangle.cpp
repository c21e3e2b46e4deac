#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "hexmag/quality.h"
#include "hexmag/shapes.h"
#include "hexmag/tetrahedralize.h"
#include "hexmag/untangle.h"
#include "test_util.h"

using namespace hexmag;

namespace {

HexMesh cube_grid(int n) { return test::grid(n, n, n); }

std::vector<char> boundary_of_grid(const HexMesh& m) {
  std::vector<char> b(m.V.rows(), 0);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) b[i] = b[i] || m.V(i, k) < 1e-12 || m.V(i, k) > 1 - 1e-12;
  return b;
}

}  // namespace

TEST(Untangle, TetMeshWithFoldedInteriorVertices) {
  const TriMesh s = uv_sphere(1.0, 24);
  TetMesh t;
  TetParams p;
  p.max_volume_rel = 2e-4;
  ASSERT_TRUE(tetrahedralize(s, p, t).ok());
  const Eigen::Index nb = s.V.rows();
  ASSERT_GT(t.V.rows(), nb + 50);
  Eigen::MatrixX3d V = t.V;
  for (Eigen::Index i = nb; i < V.rows(); i += 17) V.row(i) += Eigen::RowVector3d(0.15, -0.1, 0.12);
  ASSERT_GT((tet_volumes(TetMesh{V, t.T}).array() <= 0).count(), 0);
  std::vector<char> locked(V.rows(), 0);
  std::fill(locked.begin(), locked.begin() + nb, 1);
  const CornerMesh cm = tet_corners(t);
  const UntangleReport r = untangle(cm, locked, UntangleOptions{}, V);
  EXPECT_GT(r.inverted_before, 0);
  EXPECT_EQ(r.inverted_after, 0);
  EXPECT_GT(tet_volumes(TetMesh{V, t.T}).minCoeff(), 0);
  EXPECT_EQ((V.topRows(nb) - t.V.topRows(nb)).cwiseAbs().maxCoeff(), 0.0);  // the locked ones stay
}

TEST(Untangle, IdentityIsAFixedPointOfTheTetEnergy) {
  // J = I everywhere is the minimum of both terms: nothing moves.
  const TriMesh s = uv_sphere(1.0, 16);
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, t).ok());
  Eigen::MatrixX3d V = t.V;
  std::vector<char> locked(V.rows(), 0);
  std::fill(locked.begin(), locked.begin() + s.V.rows(), 1);
  UntangleOptions o;
  o.stop_when_untangled = false;
  const UntangleReport r = untangle(tet_corners(t), locked, o, V);
  EXPECT_EQ(r.inverted_after, 0);
  EXPECT_LT((V - t.V).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Untangle, HexGridWithAnInvertedInteriorVertex) {
  HexMesh m = cube_grid(4);
  const std::vector<char> locked = boundary_of_grid(m);
  // push the interior vertex (1,1,1)/4 past its neighbour (2,2,2)/4: its hexes invert
  const int p = 5, v = 1 + p * (1 + p * 1);
  m.V.row(v) << 0.6, 0.6, 0.6;
  const Eigen::VectorXd sj0 = scaled_jacobian(m);
  ASSERT_LE(sj0.minCoeff(), 0);
  const CornerMesh cm = hex_corners(m, Eigen::VectorXd::Constant(m.H.rows(), 0.25));
  UntangleOptions o;
  o.stop_when_untangled = false;  // untangle, then optimize the shapes
  const UntangleReport r = untangle(cm, locked, o, m.V);
  EXPECT_GT(r.inverted_before, 0);
  EXPECT_EQ(r.inverted_after, 0);
  const Eigen::VectorXd sj = scaled_jacobian(m);
  EXPECT_GT(sj.minCoeff(), 0.9) << "the optimum is the regular grid";
}

TEST(Untangle, HexCornersGiveTheSameResultWithAndWithoutTheirCubeScale) {
  // hex_corners records each corner's reference as a scale of the identity, which the energy
  // uses instead of the two 3x3 products; without it the general path must give the same bits.
  HexMesh m = cube_grid(4);
  const std::vector<char> locked = boundary_of_grid(m);
  m.V.row(1 + 5 * (1 + 5 * 1)) << 0.6, 0.55, 0.62;
  m.V.row(3 + 5 * (2 + 5 * 2)) << 0.5, 0.45, 0.4;
  const Eigen::VectorXd h = Eigen::VectorXd::LinSpaced(m.H.rows(), 0.2, 0.3);
  const CornerMesh cube = hex_corners(m, h);
  ASSERT_EQ(cube.scale.size(), cube.corners.rows());
  CornerMesh general = cube;
  general.scale.resize(0);
  UntangleOptions o;
  o.stop_when_untangled = false;
  Eigen::MatrixX3d a = m.V, b = m.V;
  const UntangleReport ra = untangle(cube, locked, o, a), rb = untangle(general, locked, o, b);
  EXPECT_GT(ra.inverted_before, 0);
  EXPECT_EQ(ra.inverted_after, 0);
  EXPECT_EQ(ra.inner, rb.inner);
  EXPECT_TRUE(a == b) << "largest difference " << (a - b).cwiseAbs().maxCoeff();
}

TEST(Untangle, ResultDoesNotDependOnTheScaleOfTheModel) {
  for (double scale : {1e-3, 1e3}) {
    HexMesh m = cube_grid(3);
    const std::vector<char> locked = boundary_of_grid(m);
    m.V.row(1 + 4 * (1 + 4 * 1)) << 0.5, 0.55, 0.6;
    m.V *= scale;
    const CornerMesh cm = hex_corners(m, Eigen::VectorXd::Constant(m.H.rows(), scale / 3));
    UntangleOptions o;
    o.stop_when_untangled = false;
    const UntangleReport r = untangle(cm, locked, o, m.V);
    EXPECT_EQ(r.inverted_after, 0) << "scale " << scale;
    EXPECT_GT(scaled_jacobian(m).minCoeff(), 0.9) << "scale " << scale;
  }
}

TEST(Untangle, AnchorsPullTowardsTheirTargetsMoreAsTheWeightGrows) {
  // A regular grid is the shape optimum; an anchor on one interior vertex pulls it off that
  // optimum: the stronger the weight, the nearer the target (and a huge weight reaches it).
  const int p = 5, v = 1 + p * (1 + p * 1);  // vertex (1,1,1)/4
  const Eigen::RowVector3d target(0.3, 0.32, 0.28);
  double prev = 1e9;
  for (double w : {0.0, 0.05, 1.0, 1e4}) {
    HexMesh m = cube_grid(4);
    const std::vector<char> locked = boundary_of_grid(m);
    const CornerMesh cm = hex_corners(m, Eigen::VectorXd::Constant(m.H.rows(), 0.25));
    Anchors a;
    a.target = m.V;
    a.weight = Eigen::VectorXd::Zero(m.V.rows());
    a.target.row(v) = target;
    a.weight[v] = w;
    UntangleOptions o;
    o.stop_when_untangled = false;
    const UntangleReport r = untangle(cm, locked, o, m.V, nullptr, &a);
    EXPECT_EQ(r.inverted_after, 0);
    const double d = (m.V.row(v) - target).norm();
    if (w == 0) {
      EXPECT_NEAR(d, (Eigen::RowVector3d(0.25, 0.25, 0.25) - target).norm(), 1e-6) << "no pull: it stays";
    }
    EXPECT_LT(d, prev) << "weight " << w;
    prev = d;
  }
  EXPECT_LT(prev, 1e-3) << "a huge weight puts the vertex on its target";
}

TEST(Untangle, CappedEpsKeepsTheVolumeWhenOneVertexIsFarInverted) {
  // A free mesh (nothing locked, as in the polycube's exact step) with one interior vertex
  // thrown far out through the surface: its tets are inverted by tens of their volume.  Started
  // at 0.2 |min det|, eps makes the barrier so soft that the whole mesh shrinks; capped, the
  // untangled mesh keeps its volume (0.999998 of it).
  const TriMesh s = uv_sphere(1.0, 16);
  TetMesh t;
  TetParams tp;
  tp.max_volume_rel = 1e-3;
  ASSERT_TRUE(tetrahedralize(s, tp, t).ok());
  const Eigen::Index far = s.V.rows() + 3;
  ASSERT_LT(far, t.V.rows());
  const double volume = tet_volumes(t).sum();
  Eigen::MatrixX3d V = t.V;
  V.row(far) = -4.0 * V.row(far).normalized();
  const CornerMesh cm = tet_corners(t);
  ASSERT_LT(corner_determinants(cm, V).minCoeff(), -5.0);
  UntangleOptions o = shape_options(0.5, 20, 300);
  o.max_eps = 0.3;
  const UntangleReport r = untangle(cm, {}, o, V);
  EXPECT_EQ(r.inverted_after, 0);
  EXPECT_NEAR(tet_volumes(TetMesh{V, t.T}).sum() / volume, 1.0, 0.01);  // uncapped: 0, 261 tets inverted
}

TEST(Untangle, PrismCornerTurnsATriangleBackToItsDirection) {
  // One free triangle whose prism points to +z: its det has the sign of the triangle's normal
  // along z, and the untangler turns a flipped triangle back (no tet holds it).
  const Eigen::MatrixX3d ref = (Eigen::MatrixX3d(3, 3) << 0, 0, 0, 1, 0, 0, 0, 1, 0).finished();
  const Eigen::MatrixX3i F = (Eigen::MatrixX3i(1, 3) << 0, 1, 2).finished();
  const Eigen::MatrixX3d up = (Eigen::MatrixX3d(1, 3) << 0, 0, 1).finished();
  CornerMesh cm;
  add_prism_corners(ref, F, up, 0.5, 1.0, cm);
  ASSERT_EQ(cm.corners.rows(), 1);
  EXPECT_NEAR(corner_determinants(cm, ref)[0], 1.0, 1e-12) << "the reference itself: J = I";
  EXPECT_NEAR(cm.weight[0], 0.5 * 0.5, 1e-12) << "area times depth";
  Eigen::MatrixX3d V = ref;
  V.row(1) << -1, 0.2, 0.3;  // flipped: the normal now points to -z
  EXPECT_LT(corner_determinants(cm, V)[0], 0);
  std::vector<char> locked = {1, 0, 0};
  const UntangleReport r = untangle(cm, locked, shape_options(0.5, 20, 200), V);
  EXPECT_EQ(r.inverted_before, 1);
  EXPECT_EQ(r.inverted_after, 0);
  const Eigen::Vector3d n = (V.row(1) - V.row(0)).cross(V.row(2) - V.row(0)).transpose().normalized();
  EXPECT_GT(n.z(), 0.99) << "the shape energy lays the triangle across its direction";
  Eigen::MatrixX3d flat = ref;
  flat.row(2) = flat.row(1);
  add_prism_corners(flat, F, up, 0.5, 1.0, cm);
  EXPECT_EQ(cm.corners.rows(), 1) << "a triangle of zero area gets no prism (its reference has no inverse)";
  EXPECT_NEAR((V.row(1) - V.row(0)).norm(), 1.0, 0.05) << "with its reference shape";
}
