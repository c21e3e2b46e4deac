#include <Eigen/Geometry>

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

}  // namespace hexmag
