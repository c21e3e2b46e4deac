#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <map>

#include "hexmag/tetrahedralize.h"

namespace hexmag {

Eigen::VectorXd tet_volumes(const TetMesh& t) {
  Eigen::VectorXd v(t.T.rows());
  for (Eigen::Index i = 0; i < t.T.rows(); ++i) {
    const Eigen::Vector3d a = t.V.row(t.T(i, 0)), b = t.V.row(t.T(i, 1)), c = t.V.row(t.T(i, 2)),
                          d = t.V.row(t.T(i, 3));
    v[i] = (b - a).dot((c - a).cross(d - a)) / 6.0;
  }
  return v;
}

Eigen::Vector3d tet_centroid(const TetMesh& t, Eigen::Index i) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k = 0; k < 4; ++k) c += t.V.row(t.T(i, k)).transpose();
  return c / 4;
}

namespace {

// Face k of tet i (the one opposite corner k) as sorted vertex indices.
std::array<int, 3> tet_face_key(const TetMesh& t, Eigen::Index i, int k) {
  std::array<int, 3> f;
  for (int j = 0, n = 0; j < 4; ++j)
    if (j != k) f[n++] = t.T(i, j);
  std::sort(f.begin(), f.end());
  return f;
}

}  // namespace

std::vector<std::vector<int>> tet_neighbors(const TetMesh& t) {
  std::map<std::array<int, 3>, int> first;
  std::vector<std::vector<int>> nb(t.T.rows());
  for (Eigen::Index i = 0; i < t.T.rows(); ++i)
    for (int k = 0; k < 4; ++k) {
      const auto [it, fresh] = first.emplace(tet_face_key(t, i, k), static_cast<int>(i));
      if (!fresh) {
        nb[i].push_back(it->second);
        nb[it->second].push_back(static_cast<int>(i));
      }
    }
  return nb;
}

std::vector<int> face_tets(const TetMesh& t, const Eigen::MatrixX3i& faces) {
  std::map<std::array<int, 3>, int> tet_of;
  for (Eigen::Index i = 0; i < t.T.rows(); ++i)
    for (int k = 0; k < 4; ++k) tet_of.emplace(tet_face_key(t, i, k), static_cast<int>(i));
  std::vector<int> out(faces.rows(), -1);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    std::array<int, 3> key{faces(f, 0), faces(f, 1), faces(f, 2)};
    std::sort(key.begin(), key.end());
    if (const auto it = tet_of.find(key); it != tet_of.end()) out[f] = it->second;
  }
  return out;
}

}  // namespace hexmag
