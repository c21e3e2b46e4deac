#include "hexmag/roi_box.h"

#include <Eigen/Eigenvalues>
#include <set>

namespace hexmag {

Status roi_box(const Segmentation& seg, int roi, RoiBox& box) {
  if (roi < 0 || roi >= static_cast<int>(seg.segments.size()))
    return Status::error("roi box: segment " + std::to_string(roi) + " does not exist");
  const Segment& g = seg.segments[roi];
  if (g.neighbors.empty()) return Status::error("roi box: segment " + std::to_string(roi) + " has no neighbour");
  // the neighbour of largest feature size and the boundary shared with it
  size_t k = 0;
  for (size_t i = 1; i < g.neighbors.size(); ++i)
    if (seg.segments[g.neighbors[i]].feature_size > seg.segments[g.neighbors[k]].feature_size) k = i;
  box.neighbor = g.neighbors[k];
  std::vector<int> loop;
  for (const auto& chain : g.boundary_loops[k]) loop.insert(loop.end(), chain.begin(), chain.end());
  if (loop.size() < 3) return Status::error("roi box: the boundary of segment " + std::to_string(roi) + " is too short to fit a plane");
  const Eigen::MatrixX3d& V = seg.surface.V;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int v : loop) c += V.row(v).transpose();
  c /= static_cast<double>(loop.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int v : loop) {
    const Eigen::Vector3d d = V.row(v).transpose() - c;
    cov += d * d.transpose();
  }
  Eigen::Vector3d n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  // the ROI's vertices, and n pointing into the ROI
  std::set<int> verts;
  for (Eigen::Index f = 0; f < seg.surface.F.rows(); ++f)
    if (seg.face_segment[f] == roi)
      for (int j = 0; j < 3; ++j) verts.insert(seg.surface.F(f, j));
  double side = 0;
  for (int v : verts) side += (V.row(v).transpose() - c).dot(n);
  if (side < 0) n = -n;
  // Height first; the rectangle then comes from the vertices above a tenth of it, since the ones
  // at the foot are where the segment boundary dips onto the neighbour, and they skewed the
  // rectangle of a sphere's cylinder by up to 0.1 off its axis.
  double h = 0;
  for (int v : verts) h = std::max(h, (V.row(v).transpose() - c).dot(n));
  if (!(h > 0)) return Status::error("roi box: segment " + std::to_string(roi) + " does not rise above its boundary plane");
  std::vector<Eigen::Vector3d> proj;
  Eigen::Vector3d pm = Eigen::Vector3d::Zero();
  for (int v : verts) {
    const Eigen::Vector3d d = V.row(v).transpose() - c;
    if (d.dot(n) < 0.1 * h) continue;
    proj.push_back(d - d.dot(n) * n);
    pm += proj.back();
  }
  pm /= static_cast<double>(proj.size());
  Eigen::Matrix3d pc = Eigen::Matrix3d::Zero();
  for (const auto& q : proj) pc += (q - pm) * (q - pm).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(pc);
  Eigen::Vector3d u = es.eigenvectors().col(2);  // largest spread
  u = (u - u.dot(n) * n).normalized();
  const Eigen::Vector3d w = n.cross(u);
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (const auto& q : proj) {
    umin = std::min(umin, q.dot(u));
    umax = std::max(umax, q.dot(u));
    vmin = std::min(vmin, q.dot(w));
    vmax = std::max(vmax, q.dot(w));
  }
  box.axes.col(0) = u;
  box.axes.col(1) = w;
  box.axes.col(2) = n;
  box.centre = c + 0.5 * (umin + umax) * u + 0.5 * (vmin + vmax) * w;
  box.extent = Eigen::Vector3d(0.5 * (umax - umin), 0.5 * (vmax - vmin), h);
  return {};
}

Eigen::MatrixX3d magnify_in_box(const RoiBox& box, const std::array<double, 3>& scale, const Eigen::MatrixX3d& X) {
  const Eigen::Matrix3d A = box.axes * Eigen::Vector3d(scale[0], scale[1], scale[2]).asDiagonal() * box.axes.transpose();
  Eigen::MatrixX3d Y(X.rows(), 3);
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    Y.row(i) = (box.centre + A * (X.row(i).transpose() - box.centre)).transpose();
  return Y;
}

}  // namespace hexmag
