#pragma once
// Small hand-built meshes for the tests (OpenVolumeMesh-style fixtures).
#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>

#include "hexmag/hex_topology.h"
#include "hexmag/types.h"

namespace hexmag::test {

/// Structured nx x ny x nz grid of hexes scaled to size (sx, sy, sz), VTK order.
inline HexMesh grid(int nx, int ny, int nz, double sx = 1, double sy = 1, double sz = 1) {
  return box_hexes(nx, ny, nz, sx, sy, sz);
}

/// Closed, outward triangle surface of the box [0,sx] x [0,sy] x [0,sz] (12 triangles).
inline TriMesh box_surface(double sx = 1, double sy = 1, double sz = 1) {
  TriMesh s;
  s.V.resize(8, 3);
  s.V << 0, 0, 0, sx, 0, 0, sx, sy, 0, 0, sy, 0, 0, 0, sz, sx, 0, sz, sx, sy, sz, 0, sy, sz;
  s.F.resize(12, 3);
  s.F << 0, 2, 1, 0, 3, 2,  // z = 0
      4, 5, 6, 4, 6, 7,      // z = sz
      0, 1, 5, 0, 5, 4,      // y = 0
      1, 2, 6, 1, 6, 5,      // x = sx
      2, 3, 7, 2, 7, 6,      // y = sy
      3, 0, 4, 3, 4, 7;      // x = 0
  return s;
}

/// The tets whose centroids lie nearest to and farthest from p.
inline std::pair<Eigen::Index, Eigen::Index> nearest_and_farthest_tet(const TetMesh& t, const Eigen::Vector3d& p) {
  Eigen::Index near = 0, far = 0;
  double dn = 1e300, df = -1;
  for (Eigen::Index k = 0; k < t.T.rows(); ++k) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int j = 0; j < 4; ++j) c += t.V.row(t.T(k, j)).transpose() / 4;
    const double d = (c - p).norm();
    if (d < dn) dn = d, near = k;
    if (d > df) df = d, far = k;
  }
  return {near, far};
}

// A torus of radii R and r as an n x m grid of quads, each split into two triangles, outward.
inline TriMesh torus(double R, double r, int n, int m, const Eigen::RowVector3d& at = Eigen::RowVector3d::Zero()) {
  const double pi = std::acos(-1.0);
  TriMesh t;
  t.V.resize(n * m, 3);
  t.F.resize(2 * n * m, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * pi * i / n, v = 2 * pi * j / m;
      t.V.row(i * m + j) = at + Eigen::RowVector3d((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
      const int a = i * m + j, b = (i + 1) % n * m + j, c = (i + 1) % n * m + (j + 1) % m, d = i * m + (j + 1) % m;
      t.F.row(2 * (i * m + j)) << a, b, c;
      t.F.row(2 * (i * m + j) + 1) << a, c, d;
    }
  return t;
}

inline std::string shared_dir() { return HEXMAG_SHARED_DIR; }
inline std::string data_dir() { return HEXMAG_DATA_DIR; }
inline std::string tmp_path(const std::string& name) {
  const char* t = std::getenv("TMPDIR");
  return std::string(t ? t : "/tmp") + "/hexmag_test_" + name;
}

}  // namespace hexmag::test
