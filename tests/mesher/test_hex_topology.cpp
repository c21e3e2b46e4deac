#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "hexmag/hex_topology.h"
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
