#include "hexmag/features.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace hexmag {

FeatureEdges::FeatureEdges(const TriMesh& s, double angle_deg) {
  const double cos_max = std::cos(angle_deg * std::acos(-1.0) / 180.0);
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (Eigen::Index f = 0; f < s.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int u = s.F(f, k), v = s.F(f, (k + 1) % 3);
      edge_faces[{std::min(u, v), std::max(u, v)}].push_back(static_cast<int>(f));
    }
  auto normal = [&](int f) { return triangle_normal(s.V, s.F, f); };
  std::map<int, int> valence;
  std::vector<Eigen::Vector3d> lo, hi;
  for (const auto& [e, fs] : edge_faces) {
    if (fs.size() != 2 || normal(fs[0]).dot(normal(fs[1])) >= cos_max) continue;
    a_.push_back(s.V.row(e.first).transpose());
    b_.push_back(s.V.row(e.second).transpose());
    lo.push_back(a_.back().cwiseMin(b_.back()));
    hi.push_back(a_.back().cwiseMax(b_.back()));
    ++valence[e.first];
    ++valence[e.second];
  }
  for (const auto& [v, n] : valence)
    if (n >= 3) corners_.push_back(s.V.row(v).transpose());
  tree_ = BoxTree(lo, hi);
}

double FeatureEdges::closest(const Eigen::Vector3d& p, Eigen::Vector3d* cp, Eigen::Vector3d* dir) const {
  double best = std::numeric_limits<double>::infinity();
  int bi = -1;
  Eigen::Vector3d bp = p;
  tree_.visit(
      [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
        return (p - p.cwiseMax(lo).cwiseMin(hi)).squaredNorm() < best;
      },
      [&](int i) {
        const Eigen::Vector3d d = b_[i] - a_[i];
        const double t = std::clamp((p - a_[i]).dot(d) / std::max(d.squaredNorm(), 1e-300), 0.0, 1.0);
        const Eigen::Vector3d q = a_[i] + t * d;
        const double d2 = (p - q).squaredNorm();
        if (d2 < best) {
          best = d2;
          bi = i;
          bp = q;
        }
        return true;
      });
  if (bi < 0) return std::numeric_limits<double>::infinity();
  if (cp) *cp = bp;
  if (dir) *dir = (b_[bi] - a_[bi]).normalized();
  return std::sqrt(best);
}

double FeatureEdges::closest_corner(const Eigen::Vector3d& p, Eigen::Vector3d* corner) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : corners_) {
    const double d = (p - c).norm();
    if (d < best) {
      best = d;
      if (corner) *corner = c;
    }
  }
  return best;
}

}  // namespace hexmag
