#include "hexmag/map_back.h"

#include <Eigen/LU>
#include <algorithm>
#include <limits>
#include <numeric>

namespace hexmag {

TetLocator::TetLocator(const TetMesh& mesh) : mesh_(mesh) {
  const Eigen::Index nt = mesh.T.rows();
  lo_.resize(nt);
  hi_.resize(nt);
  for (Eigen::Index t = 0; t < nt; ++t) {
    lo_[t] = hi_[t] = mesh.V.row(mesh.T(t, 0)).transpose();
    for (int k = 1; k < 4; ++k) {
      lo_[t] = lo_[t].cwiseMin(mesh.V.row(mesh.T(t, k)).transpose());
      hi_[t] = hi_[t].cwiseMax(mesh.V.row(mesh.T(t, k)).transpose());
    }
  }
  tree_ = BoxTree(lo_, hi_);
  if (mesh.V.rows() > 0) diag_ = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
}

Eigen::Vector4d TetLocator::barycentric(int t, const Eigen::Vector3d& p) const {
  const Eigen::Vector3d a = mesh_.V.row(mesh_.T(t, 0)).transpose();
  Eigen::Matrix3d D;
  for (int k = 0; k < 3; ++k) D.col(k) = mesh_.V.row(mesh_.T(t, k + 1)).transpose() - a;
  const Eigen::Vector3d x = D.partialPivLu().solve(p - a);
  return Eigen::Vector4d(1 - x.sum(), x[0], x[1], x[2]);
}

double TetLocator::search(const Eigen::Vector3d& p, double r, int& tet, Eigen::Vector4d& bary, double best) const {
  auto near = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return !(((p - hi).array() > r).any() || ((lo - p).array() > r).any());
  };
  tree_.visit(near, [&](int t) {
    if (!near(lo_[t], hi_[t])) return true;
    const Eigen::Vector4d b = barycentric(t, p);
    if (b.minCoeff() > best) {
      best = b.minCoeff();
      tet = t;
      bary = b;
      if (best >= 0) return false;  // inside: no tet can do better than hold p
    }
    return true;
  });
  return best;
}

void TetLocator::holding(const Eigen::Vector3d& p, double pad, double tol, std::vector<int>& tets,
                         std::vector<Eigen::Vector4d>& bary) const {
  auto near = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return !(((p - hi).array() > pad).any() || ((lo - p).array() > pad).any());
  };
  tree_.visit(near, [&](int t) {
    if (!near(lo_[t], hi_[t])) return true;
    const Eigen::Vector4d b = barycentric(t, p);
    if (b.minCoeff() >= -tol) {
      tets.push_back(t);
      bary.push_back(b);
    }
    return true;
  });
}

bool TetLocator::contains(const Eigen::Vector3d& p) const {
  if (tree_.nodes.empty()) return false;
  int t = -1;
  Eigen::Vector4d b;
  return search(p, 1e-12 * diag_, t, b, -std::numeric_limits<double>::infinity()) >= -1e-9;
}

bool TetLocator::locate(const Eigen::Vector3d& p, int& tet, Eigen::Vector4d& bary) const {
  tet = -1;
  if (tree_.nodes.empty()) return false;
  double best = search(p, 1e-12 * diag_, tet, bary, -std::numeric_limits<double>::infinity());
  if (best >= -1e-9) return true;
  for (double r = 1e-3 * diag_; r < 4 * diag_; r *= 4) {
    best = search(p, r, tet, bary, best);
    if (tet >= 0) break;
  }
  if (tet < 0) return false;
  bary = bary.cwiseMax(0.0);
  bary /= bary.sum();
  return false;
}

Status map_back(const TetMesh& deformed, const TetMesh& original, const Eigen::MatrixX3d& X, Eigen::MatrixX3d& Y,
                MapBackReport* report) {
  if (deformed.T.rows() != original.T.rows() || deformed.V.rows() != original.V.rows() || deformed.T != original.T)
    return Status::error("map back: the deformed and original tet meshes do not share their connectivity");
  if (deformed.T.rows() == 0) return Status::error("map back: the tet mesh is empty");
  const TetLocator loc(deformed);
  const double diag = (deformed.V.colwise().maxCoeff() - deformed.V.colwise().minCoeff()).norm();
  MapBackReport r;
  r.points = X.rows();
  Y.resize(X.rows(), 3);
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    int t = -1;
    Eigen::Vector4d b;
    const Eigen::Vector3d x = X.row(i).transpose();
    const bool inside = loc.locate(x, t, b);
    if (t < 0) return Status::error("map back: point " + std::to_string(i) + " could not be located");
    const Eigen::Vector4d clamped = b;
    if (!inside) {
      // a point a hair outside follows the nearest tet's affine map (extended beyond the tet),
      // so that where the map is the identity it stays put instead of being pulled onto the
      // boundary (which folded 15 hexes of pipe.off's polycube mesh, unmagnified)
      const Eigen::Vector4d unclamped = loc.barycentric(t, x);
      if (unclamped.allFinite()) b = unclamped;
    }
    Eigen::Vector3d y = Eigen::Vector3d::Zero(), z = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) {
      y += b[k] * original.V.row(original.T(t, k)).transpose();
      z += clamped[k] * deformed.V.row(deformed.T(t, k)).transpose();
    }
    Y.row(i) = y.transpose();
    if (!inside) {
      ++r.outside;
      r.max_outside_rel = std::max(r.max_outside_rel, (z - x).norm() / diag);
    }
  }
  if (report) *report = r;
  return {};
}

}  // namespace hexmag
