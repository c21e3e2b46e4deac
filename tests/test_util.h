#pragma once
// Small hand-built meshes for the tests (OpenVolumeMesh-style fixtures).
#include <cstdlib>
#include <string>

#include "hexmag/types.h"

namespace hexmag::test {

/// Structured nx x ny x nz grid of unit-spaced hexes scaled to size (sx, sy, sz), VTK order.
inline HexMesh grid(int nx, int ny, int nz, double sx = 1, double sy = 1, double sz = 1) {
  HexMesh m;
  auto id = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  m.V.resize((nx + 1) * (ny + 1) * (nz + 1), 3);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        m.V.row(id(i, j, k)) << sx * i / nx, sy * j / ny, sz * k / nz;
  m.H.resize(nx * ny * nz, 8);
  int h = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        m.H.row(h++) << id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
            id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1);
  return m;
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

inline std::string shared_dir() { return HEXMAG_SHARED_DIR; }
inline std::string data_dir() { return HEXMAG_DATA_DIR; }
inline std::string tmp_path(const std::string& name) {
  const char* t = std::getenv("TMPDIR");
  return std::string(t ? t : "/tmp") + "/hexmag_test_" + name;
}

}  // namespace hexmag::test
