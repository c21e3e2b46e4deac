#include "hexmag/magnify.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <string>

#include "adapters/cgal_adapters.h"

namespace hexmag {

Status magnify_surface(const Segmentation& seg, const MagnifyParams& p, SurfaceMagnification& out,
                       StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  const TriMesh& m = seg.surface;
  const Eigen::Index nv = m.V.rows();
  out = SurfaceMagnification{};
  out.V = m.V;
  std::vector<int>& owner = out.vertex_roi;  // ROI whose box moves the vertex
  owner.assign(nv, -1);
  std::vector<int> control;
  std::vector<Eigen::Vector3d> targets;
  std::vector<double> reach;  // band width per ROI
  for (const auto& g : seg.segments) {
    if (!g.roi) continue;
    RoiMagnification r;
    r.id = g.id;
    r.scale = g.scale;
    Status s = roi_box(seg, g.id, r.box);
    if (!s) return Status::error("magnify: " + s.message());
    const int k = static_cast<int>(out.rois.size());
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      if (seg.face_segment[f] == g.id)
        for (int j = 0; j < 3; ++j) {
          const int v = m.F(f, j);
          if (owner[v] >= 0) continue;
          owner[v] = k;
          ++r.control_vertices;
        }
    reach.push_back(p.band * 2 * std::max(r.box.extent.x(), r.box.extent.y()));
    out.rois.push_back(r);
  }
  if (out.rois.empty()) {
    if (stats) stats->add("rois", 0);
    return {};
  }
  // groups: one similarity about the members' mean box centre
  for (size_t q = 0; q < p.together.size(); ++q) {
    std::vector<RoiMagnification*> members;
    for (auto& r : out.rois)
      if (std::find(p.together[q].begin(), p.together[q].end(), r.id) != p.together[q].end()) members.push_back(&r);
    if (members.size() < 2) continue;
    Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
    double weight = 0;
    for (const auto* r : members) {
      if (r->scale[1] != r->scale[0] || r->scale[2] != r->scale[0] || r->scale != members[0]->scale)
        return Status::error("magnify: ROIs magnified together need one uniform factor (ROI " + std::to_string(r->id) + ")");
      const double w = std::max<double>(1, static_cast<double>(r->control_vertices));
      pivot += w * r->box.centre;
      weight += w;
    }
    pivot /= weight;
    for (auto* r : members) {
      r->group = static_cast<int>(q);
      r->pivot = pivot;
    }
  }
  for (Eigen::Index v = 0; v < nv; ++v) {
    if (owner[v] < 0) continue;
    const auto& r = out.rois[owner[v]];
    control.push_back(static_cast<int>(v));
    const Eigen::Vector3d x = m.V.row(v).transpose();
    if (r.group >= 0)
      targets.push_back(r.pivot + r.scale[0] * (x - r.pivot));
    else
      targets.push_back(magnify_in_box(r.box, r.scale, x.transpose()).row(0).transpose());
  }
  // Free band: vertices within reach of an ROI's vertices (brute force: #V x #control).
  std::vector<int> region = control;
  for (Eigen::Index v = 0; v < nv; ++v) {
    if (owner[v] >= 0) continue;
    int near_roi = -1;
    for (int c : control) {
      const int k = owner[c];
      if ((m.V.row(v) - m.V.row(c)).norm() < reach[k]) {
        near_roi = k;
        break;
      }
    }
    if (near_roi >= 0) {
      region.push_back(static_cast<int>(v));
      owner[v] = near_roi;
      ++out.rois[near_roi].band_vertices;
    }
  }
  Eigen::MatrixX3d T(static_cast<Eigen::Index>(targets.size()), 3);
  for (size_t i = 0; i < targets.size(); ++i) T.row(static_cast<Eigen::Index>(i)) = targets[i].transpose();
  Status s = cgal::arap_deform(m, region, control, T, p.arap_iterations, p.arap_tolerance, out.V);
  if (!s) return Status::error("magnify: " + s.message());
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->add("rois", static_cast<double>(out.rois.size()));
    stats->add("control_vertices", static_cast<double>(control.size()));
    stats->add("free_vertices", static_cast<double>(region.size() - control.size()));
  }
  return {};
}

}  // namespace hexmag
