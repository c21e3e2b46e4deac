#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <random>

#include "hexmag/hex_topology.h"
#include "hexmag/quality.h"
#include "test_util.h"

using namespace hexmag;

TEST(HexTables, EdgeFacesContainTheirEdge) {
  for (int e = 0; e < 12; ++e)
    for (int s = 0; s < 2; ++s) {
      const auto& f = kHexFaces[kHexEdgeFaces[e][s]];
      int hits = 0;
      for (int k = 0; k < 4; ++k) {
        const int a = f[k], b = f[(k + 1) % 4];
        hits += (a == kHexEdges[e][0] && b == kHexEdges[e][1]) ||
                (a == kHexEdges[e][1] && b == kHexEdges[e][0]);
      }
      EXPECT_EQ(hits, 1) << "edge " << e << " face " << kHexEdgeFaces[e][s];
    }
}

TEST(HexTables, FacesPointOutOfTheUnitCube) {
  const HexMesh m = test::grid(1, 1, 1);
  const Eigen::Vector3d c(0.5, 0.5, 0.5);
  for (const auto& f : kHexFaces) {
    const Eigen::Vector3d p0 = m.V.row(m.H(0, f[0])), p1 = m.V.row(m.H(0, f[1])),
                          p3 = m.V.row(m.H(0, f[3]));
    const Eigen::Vector3d n = (p1 - p0).cross(p3 - p0);
    EXPECT_GT(n.dot(p0 - c), 0);
  }
}

TEST(HexTopology, GridCounts) {
  const int nx = 3, ny = 4, nz = 5;
  const HexTopology t = hex_topology(test::grid(nx, ny, nz));
  const int faces = (nx + 1) * ny * nz + nx * (ny + 1) * nz + nx * ny * (nz + 1);
  const int edges = nx * (ny + 1) * (nz + 1) + (nx + 1) * ny * (nz + 1) + (nx + 1) * (ny + 1) * nz;
  EXPECT_EQ(static_cast<int>(t.faces.size()), faces);
  EXPECT_EQ(static_cast<int>(t.edges.size()), edges);
  EXPECT_EQ(static_cast<int>(t.boundary_faces.size()), 2 * (nx * ny + ny * nz + nx * nz));
  EXPECT_TRUE(t.nonmanifold_faces.empty());
  int interior4 = 0, boundary1 = 0;
  for (size_t e = 0; e < t.edges.size(); ++e) {
    if (!t.edge_on_boundary[e]) {
      EXPECT_EQ(t.edge_valence[e], 4);
      ++interior4;
    }
    boundary1 += t.edge_on_boundary[e] && t.edge_valence[e] == 1;
  }
  EXPECT_EQ(interior4, (nx - 1) * (ny - 1) * nz + (nx - 1) * ny * (nz - 1) + nx * (ny - 1) * (nz - 1));
  EXPECT_EQ(boundary1, 4 * (nx + ny + nz));
}

TEST(HexTopology, BoundaryFacesOrientedOutward) {
  const HexMesh m = test::grid(2, 3, 2, 2.0, 3.0, 1.0);
  const HexTopology t = hex_topology(m);
  const Eigen::Vector3d c(1.0, 1.5, 0.5);
  for (int q : t.boundary_faces) {
    const auto& f = t.faces[q];
    const Eigen::Vector3d p0 = m.V.row(f[0]), p1 = m.V.row(f[1]), p3 = m.V.row(f[3]);
    EXPECT_GT((p1 - p0).cross(p3 - p0).dot(p0 - c), 0);
  }
}

// A box of 2 x 1 x 1 hexes split by 3 is the box of 6 x 3 x 3: the same points, each new one
// named by the coarse vertices it lies between, and the hexes valid.
TEST(SplitHexes, ABoxSplitIsTheFinerBox) {
  const HexMesh coarse = box_hexes(2, 1, 1, 2, 1, 1);
  const HexSplit s = split_hexes(coarse, 3);
  const HexMesh fine = box_hexes(6, 3, 3, 2, 1, 1);
  ASSERT_EQ(s.mesh.V.rows(), fine.V.rows());
  ASSERT_EQ(s.mesh.H.rows(), 54);
  ASSERT_EQ(s.support.size(), static_cast<size_t>(s.mesh.V.rows()));
  EXPECT_TRUE(s.mesh.V.topRows(coarse.V.rows()).isApprox(coarse.V)) << "the coarse vertices keep their indices";
  for (Eigen::Index v = 0; v < s.mesh.V.rows(); ++v)
    EXPECT_LT((fine.V.rowwise() - s.mesh.V.row(v)).rowwise().norm().minCoeff(), 1e-12) << "vertex " << v;
  std::map<size_t, int> by_support;
  for (const auto& from : s.support) ++by_support[from.size()];
  // 12 coarse vertices; 2 per coarse edge (20 edges); 4 per face (11 faces); 8 per hex (2)
  EXPECT_EQ(by_support[1], 12);
  EXPECT_EQ(by_support[2], 40);
  EXPECT_EQ(by_support[4], 44);
  EXPECT_EQ(by_support[8], 16);
  const HexTopology t = hex_topology(s.mesh);
  EXPECT_TRUE(t.nonmanifold_faces.empty());
  EXPECT_EQ(t.boundary_faces.size(), 2u * (18 + 18 + 9));
  // the children of hex e are k^3 e ..: the first hex's lie in x <= 1
  for (Eigen::Index c = 0; c < 27; ++c)
    for (int k = 0; k < 8; ++k) EXPECT_LE(s.mesh.V(s.mesh.H(c, k), 0), 1 + 1e-12);
}

// On distorted hexes sharing a face, the split is the trilinear map's: the children fill each
// parent's volume exactly (the 2 x 2 x 2 Gauss rule is exact for a trilinear hex), and the
// shared face's new vertices are shared.
TEST(SplitHexes, DistortedHexesAreSplitByTheirTrilinearMap) {
  HexMesh coarse = box_hexes(2, 1, 1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.12, 0.12);
  for (Eigen::Index v = 0; v < coarse.V.rows(); ++v)
    for (int d = 0; d < 3; ++d) coarse.V(v, d) += jitter(rng);
  auto corners = [](const HexMesh& m, Eigen::Index e) {
    Eigen::Matrix<double, 8, 3> X;
    for (int k = 0; k < 8; ++k) X.row(k) = m.V.row(m.H(e, k));
    return X;
  };
  for (const int k : {2, 3, 4}) {
    const HexSplit s = split_hexes(coarse, k);
    EXPECT_EQ(s.mesh.V.rows(), (2 * k + 1) * (k + 1) * (k + 1)) << "k = " << k;
    for (Eigen::Index e = 0; e < 2; ++e) {
      double children = 0;
      for (Eigen::Index c = e * k * k * k; c < (e + 1) * k * k * k; ++c) children += hex_volume(corners(s.mesh, c));
      EXPECT_NEAR(children, hex_volume(corners(coarse, e)), 1e-12) << "k = " << k << ", hex " << e;
    }
    const Eigen::VectorXd sj = scaled_jacobian(s.mesh);
    EXPECT_GT(sj.minCoeff(), 0) << "k = " << k;
  }
  EXPECT_EQ(split_hexes(coarse, 1).mesh.V, coarse.V);
  EXPECT_EQ(split_hexes(coarse, 1).mesh.H, coarse.H);
}
