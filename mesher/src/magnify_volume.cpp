// The magnification stage as a whole: tet mesh, surface deformation with factor reduction,
// interior update and untangling (paper section 3.2).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <set>

#include "adapters/cgal_adapters.h"
#include "hexmag/features.h"
#include "hexmag/magnify.h"
#include "hexmag/untangle.h"

namespace hexmag {

double box_distance(const RoiBox& box, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = box.axes.transpose() * (p - box.centre);
  const Eigen::Vector3d lo(-box.extent.x(), -box.extent.y(), 0), hi = box.extent;
  return (q - q.cwiseMax(lo).cwiseMin(hi)).norm();
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The ROI that moves p most, estimated as the largest displacement / distance over the surface
// vertices each ROI moves (a harmonic displacement decays about as 1 / distance); -1 if none.
int dominant_roi(const SurfaceMagnification& sm, const Eigen::MatrixX3d& V0, const Eigen::Vector3d& p) {
  int best = -1;
  double score = 0;
  for (size_t v = 0; v < sm.vertex_roi.size(); ++v) {
    if (sm.vertex_roi[v] < 0) continue;
    const Eigen::Index i = static_cast<Eigen::Index>(v);
    const double moved = (sm.V.row(i) - V0.row(i)).norm();
    const double sv = moved / ((V0.row(i).transpose() - p).norm() + 1e-300);
    if (sv > score) {
      score = sv;
      best = sm.vertex_roi[v];
    }
  }
  return best;
}

}  // namespace

std::string scale_text(const std::array<double, 3>& s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.3gx%.3gx%.3g", s[0], s[1], s[2]);
  return buf;
}

Status magnify_volume(const Segmentation& seg, const MagnifyParams& mp, const VolumeParams& vp,
                      VolumeMagnification& out, std::vector<StageStats>* stages) {
  out = VolumeMagnification{};
  StageStats st_tet("tetrahedralize"), st_surf("magnify surface"), st_si("self-intersection"),
      st_int("interior");
  Status s = tetrahedralize(seg.surface, vp.tet, out.original, &st_tet);
  if (!s) return s;
  out.surface_vertices = seg.surface.V.rows();
  Segmentation work = seg;
  std::vector<int> roi_segment;  // index in rois -> segment id
  for (const auto& g : seg.segments)
    if (g.roi) {
      RoiVolume r;
      r.id = g.id;
      r.scale_asked = r.scale_used = g.scale;
      out.rois.push_back(r);
      roi_segment.push_back(g.id);
    }
  const int nr = static_cast<int>(out.rois.size());
  std::vector<int> reduced(nr, 0);
  MagnifyParams work_mp = mp;
  // group[k]: the least index of the ROIs magnified with k (k itself when alone)
  std::vector<int> group(nr);
  for (int k = 0; k < nr; ++k) group[k] = k;
  for (const auto& ids : mp.together) {  // groups given beforehand
    int g = nr;
    for (int k = 0; k < nr; ++k)
      if (std::count(ids.begin(), ids.end(), out.rois[k].id)) g = std::min(g, k);
    for (int k = 0; k < nr; ++k)
      if (std::count(ids.begin(), ids.end(), out.rois[k].id)) group[k] = g;
  }
  auto scale_of = [&](int k) -> std::array<double, 3>& { return work.segments[roi_segment[k]].scale; };
  auto members = [&](int k) {  // the ROIs of k's group, k among them
    std::vector<int> m;
    for (int j = 0; j < nr; ++j)
      if (group[j] == group[k]) m.push_back(j);
    return m;
  };
  // (factor - 1) of ROI k times reduction^reduced[k]; the last round leaves the ROI unmagnified.
  // The members of a group go together and keep the least factor among them.
  auto reduce = [&](std::set<int> which, StageStats& st, const std::string& why) {
    for (int k : std::set<int>(which))
      for (int j : members(k)) which.insert(j);
    for (int k : which) {
      ++reduced[k];
      auto& sc = scale_of(k);
      for (int a = 0; a < 3; ++a) {
        sc[a] = reduced[k] >= vp.max_reductions ? 1.0 : 1 + (sc[a] - 1) * vp.reduction;
      }
    }
    for (int k : which)
      for (int j : members(k))
        if (scale_of(j)[0] < scale_of(k)[0]) scale_of(k) = scale_of(j);
    for (int k : which)
      st.warn("ROI " + std::to_string(out.rois[k].id) + ": " + why + "; factor reduced to " + scale_text(scale_of(k)));
  };
  auto uniformly_magnified = [&](int k) {  // by one factor other than 1
    const auto& sc = scale_of(k);
    return sc[0] != 1 && sc[1] == sc[0] && sc[2] == sc[0];
  };
  // ROIs a and b, of two groups, are merged: one similarity at the lesser factor.  @return done
  auto merge = [&](int a, int b, StageStats& st) {
    if (group[a] == group[b] || vp.merge_after < 0 || reduced[a] < vp.merge_after || reduced[b] < vp.merge_after ||
        !uniformly_magnified(a) || !uniformly_magnified(b))
      return false;
    const int ga = group[a], gb = group[b], g = std::min(ga, gb);
    const std::array<double, 3> sc = scale_of(a)[0] < scale_of(b)[0] ? scale_of(a) : scale_of(b);
    for (int j = 0; j < nr; ++j)
      if (group[j] == ga || group[j] == gb) {
        group[j] = g;
        scale_of(j) = sc;
      }
    st.warn("ROIs " + std::to_string(out.rois[a].id) + " and " + std::to_string(out.rois[b].id) + " intersect each other after " +
            std::to_string(std::min(reduced[a], reduced[b])) + " reductions: magnified together at " + scale_text(sc));
    work_mp.together.clear();
    for (int k = 0; k < nr; ++k) {
      if (group[k] != k) continue;  // each group once, by its least index
      std::vector<int> ids;
      for (int j : members(k)) ids.push_back(out.rois[j].id);
      if (ids.size() > 1) work_mp.together.push_back(ids);
    }
    return true;
  };
  out.deformed = out.original;
  const CornerMesh corners = tet_corners(out.original);
  std::vector<char> locked(out.original.V.rows(), 0);
  std::fill(locked.begin(), locked.begin() + out.surface_vertices, 1);
  for (int round = 0;; ++round) {
    if (round > (vp.max_reductions + 1) * std::max(nr, 1) + 1)
      return Status::error("magnify: no factor reduction removed the self-intersections and inverted tets");
    // 1. the surface
    auto t0 = std::chrono::steady_clock::now();
    SurfaceMagnification sm;
    StageStats st_one;
    s = magnify_surface(work, work_mp, sm, &st_one);
    if (!s) return s;
    st_surf.seconds += seconds_since(t0);
    if (round == 0) st_surf.figures = st_one.figures;
    for (int k = 0; k < nr; ++k) out.rois[k].box = sm.rois[k].box;
    // 2. self-intersections of the deformed surface, traced to the ROIs whose vertices moved
    t0 = std::chrono::steady_clock::now();
    std::vector<std::array<int, 2>> pairs;
    const TriMesh deformed_surface{sm.V, seg.surface.F};
    out.self_intersections = cgal::self_intersecting_pairs(deformed_surface, 1000, &pairs);
    st_si.seconds += seconds_since(t0);
    if (out.self_intersections > 0) {
      std::set<int> which;
      for (const auto& pr : pairs)
        for (int f : pr)
          for (int j = 0; j < 3; ++j)
            if (sm.vertex_roi[seg.surface.F(f, j)] >= 0) which.insert(sm.vertex_roi[seg.surface.F(f, j)]);
      if (which.empty()) return Status::error("magnify: the deformed surface intersects itself away from every ROI");
      // two ROIs that still meet after their reductions are merged instead of reduced again
      bool merged = false;
      for (const auto& pr : pairs)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) {
            const int a = sm.vertex_roi[seg.surface.F(pr[0], i)], b = sm.vertex_roi[seg.surface.F(pr[1], j)];
            if (a >= 0 && b >= 0 && merge(a, b, st_si)) merged = true;
          }
      if (merged) {
        ++out.merges;
        continue;
      }
      ++out.reductions;
      reduce(which, st_si, std::to_string(out.self_intersections) + " self-intersecting face pairs");
      continue;
    }
    // 3. the interior follows the surface; untangle what it inverts
    t0 = std::chrono::steady_clock::now();
    out.deformed.V = out.original.V;
    out.deformed.V.topRows(out.surface_vertices) = sm.V;
    s = harmonic_interior(out.original, out.surface_vertices, out.deformed.V);
    if (!s) return Status::error("magnify: " + s.message());
    const UntangleReport u = untangle(corners, locked, vp.untangle, out.deformed.V);
    st_int.seconds += seconds_since(t0);
    out.repaired_tets = u.inverted_before - u.inverted_after;
    out.inverted_tets = u.inverted_after;
    if (u.inverted_after > 0) {
      const Eigen::VectorXd vol = tet_volumes(out.deformed);
      std::set<int> which;
      for (Eigen::Index t = 0; t < vol.size(); ++t)
        if (vol[t] <= 0) {
          const int k = dominant_roi(sm, seg.surface.V, tet_centroid(out.original, t));
          if (k >= 0) which.insert(k);
        }
      // an ROI already at factor 1 moves nothing: then the others are to blame
      auto magnified = [&](int k) {
        const auto& sc = work.segments[roi_segment[k]].scale;
        return sc[0] != 1 || sc[1] != 1 || sc[2] != 1;
      };
      for (auto it = which.begin(); it != which.end();) it = magnified(*it) ? std::next(it) : which.erase(it);
      if (which.empty())
        for (int k = 0; k < nr; ++k)
          if (magnified(k)) which.insert(k);
      if (which.empty()) return Status::error("magnify: tets stay inverted with every ROI unmagnified");
      ++out.reductions;
      reduce(which, st_int, std::to_string(u.inverted_after) + " tets stay inverted after untangling");
      continue;
    }
    st_int.add("untangled_tets", static_cast<double>(out.repaired_tets));
    st_int.add("untangle_iterations", static_cast<double>(u.inner));
    break;
  }
  // 4. the report
  const Eigen::VectorXd v0 = tet_volumes(out.original), v1 = tet_volumes(out.deformed);
  for (Eigen::Index t = 0; t < v0.size(); ++t) {
    const Eigen::Vector3d c = tet_centroid(out.original, t);
    for (auto& r : out.rois)
      if (box_distance(r.box, c) == 0) {
        r.volume_before += v0[t];
        r.volume_after += v1[t];
      }
  }
  for (int k = 0; k < nr; ++k) {
    out.rois[k].scale_used = scale_of(k);
    for (int j : members(k))
      if (j != k) out.rois[k].together.push_back(out.rois[j].id);
  }
  st_si.add("reductions", out.reductions);
  st_si.add("merges", out.merges);
  st_si.add("self_intersections", static_cast<double>(out.self_intersections));
  st_int.add("inverted_tets", static_cast<double>(out.inverted_tets));
  st_int.add("min_volume_ratio", (v1.array() / v0.array()).minCoeff());
  if (stages) {
    for (auto* st : {&st_tet, &st_surf, &st_si, &st_int}) stages->push_back(*st);
  }
  return {};
}

Status magnify_by_scale(const TetMesh& original, const Eigen::MatrixX3i& surface_faces, Eigen::Index surface_vertices,
                        const Eigen::VectorXd& tet_scale, const ScaleFieldParams& p, VolumeMagnification& out,
                        StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  if (tet_scale.size() != original.T.rows()) return Status::error("magnify by scale: one factor per tet expected");
  if (!tet_scale.allFinite() || tet_scale.minCoeff() <= 0) return Status::error("magnify by scale: factors must be positive");
  out = VolumeMagnification{};
  out.original = original;
  out.deformed = original;
  out.surface_vertices = surface_vertices;
  CornerMesh cm = tet_corners(original);
  for (Eigen::Index t = 0; t < original.T.rows(); ++t) {
    const double s = tet_scale[t];
    cm.inverse_reference[t] /= s;
    cm.weight[t] *= s * s * s;
  }
  // Planar faces stay planar: their vertices slide in their planes (the planes as they are at
  // the start), so a polyhedral part keeps its faces and creases, which the grid padding finds;
  // the refined region grows by compressing the rest of the part in its fixed outline.
  std::vector<char> locked(original.V.rows(), 0);
  Slide slide{Eigen::MatrixX3d::Zero(original.V.rows(), 3), Eigen::MatrixX3d::Zero(original.V.rows(), 3), {}};
  long long plane_vertices = 0;
  std::vector<char> tied(original.V.rows(), 0);
  if (p.keep_planes || p.float_planes) {
    const TriMesh surface{original.V.topRows(surface_vertices), surface_faces};
    const PlanarPatches patches = planar_patches(surface);
    std::vector<char> skip = locked;
    if (p.float_planes) {
      slide.tie = Eigen::MatrixX3i::Constant(original.V.rows(), 3, -1);
      plane_vertices += axis_plane_ties(surface, patches, slide.tie);
      for (Eigen::Index v = 0; v < surface_vertices; ++v)
        if ((slide.tie.row(v).array() >= 0).any()) skip[v] = tied[v] = 1;
    }
    plane_vertices += planar_patch_constraints(surface, patches, slide, skip);
    for (Eigen::Index v = 0; v < surface_vertices; ++v)
      if (skip[v] && !tied[v]) locked[v] = 1;
  }
  // The other surface vertices whose tets all keep factor 1 stay where they are (as the surface
  // outside the ROIs' bands does in magnify_volume).
  long long held = 0;
  {
    std::vector<double> vmax(original.V.rows(), 0);
    for (Eigen::Index t = 0; t < original.T.rows(); ++t)
      for (int k = 0; k < 4; ++k) vmax[original.T(t, k)] = std::max(vmax[original.T(t, k)], tet_scale[t]);
    for (Eigen::Index v = 0; v < surface_vertices; ++v)
      if (vmax[v] <= 1 + 1e-9 && !locked[v] && !tied[v] && slide.n1.row(v).isZero()) {
        locked[v] = 1;
        ++held;
      }
  }
  // With nothing held and fixed planes, start from the mean factor (a uniform scaling about the
  // centroid, which keeps every tet valid and the planes planar); otherwise, and always with
  // floating planes (they find their own places), from the original positions.  On the plate's
  // loop the scaled start reached the finest uniform error one iteration later.
  if (held == 0 && !p.float_planes) {
    const Eigen::VectorXd vol = tet_volumes(original);
    const Eigen::RowVector3d c = original.V.colwise().mean();
    const double mean = std::cbrt((tet_scale.array().cube() * vol.array()).sum() / vol.sum());
    out.deformed.V = ((original.V.rowwise() - c) * mean).rowwise() + c;
  }
  const UntangleReport u = untangle(cm, locked, p.untangle, out.deformed.V, plane_vertices > 0 ? &slide : nullptr);
  out.inverted_tets = u.inverted_after;
  {
    std::vector<std::array<int, 2>> pairs;
    out.self_intersections = cgal::self_intersecting_pairs(TriMesh{out.deformed.V.topRows(surface_vertices), surface_faces}, 1000, &pairs);
    for (const auto& [a, b] : pairs) {
      out.intersecting_faces.push_back(a);
      out.intersecting_faces.push_back(b);
    }
  }
  if (stats) {
    stats->seconds = seconds_since(t0);
    stats->add("tets", static_cast<double>(original.T.rows()));
    stats->add("max_scale", tet_scale.maxCoeff());
    stats->add("plane_vertices", static_cast<double>(plane_vertices));
    stats->add("iterations", static_cast<double>(u.inner));
    stats->add("inverted_tets", static_cast<double>(u.inverted_after));
    stats->add("self_intersections", static_cast<double>(out.self_intersections));
  }
  if (out.inverted_tets > 0)
    return Status::error("magnify by scale: " + std::to_string(out.inverted_tets) + " tets stay inverted");
  if (out.self_intersections > 0)
    return Status::error("magnify by scale: the deformed surface intersects itself (" + std::to_string(out.self_intersections) + " face pairs)");
  return {};
}

}  // namespace hexmag
