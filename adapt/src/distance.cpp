#include "hexmag/adapt/distance.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "hexmag/map_back.h"

namespace hexmag::adapt {

Eigen::VectorXd distance_tet_scale(const VolumeMagnification& vm, const HexMesh& mesh, const QualityReport& q,
                                   const TriMesh& input, const DistanceRefineParams& p, long long* hexes, long long* faces) {
  const double target = p.target_permille, cap = p.sizing.max_scale;
  auto factor = [&](double d) { return std::min(cap, std::sqrt(d / target)); };
  Eigen::VectorXd ts = Eigen::VectorXd::Ones(vm.original.T.rows());
  const TetLocator locator(vm.original);
  auto raise = [&](const Eigen::Vector3d& x, double f) {
    int t = -1;
    Eigen::Vector4d bary;
    locator.locate(x, t, bary);
    if (t >= 0) ts[t] = std::max(ts[t], f);
  };
  // Each boundary hex over the target raises the tets holding its centre and its corners (a
  // tet may be larger than the hex: a field read at the tets' centroids can miss it).
  long long nh = 0;
  for (Eigen::Index e = 0; e < q.surface_distance.size() && e < mesh.H.rows(); ++e) {
    if (!(q.surface_distance[e] > target)) continue;
    ++nh;
    const double f = factor(q.surface_distance[e]);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d x = mesh.V.row(mesh.H(e, k)).transpose();
      c += x / 8;
      raise(x, f);
    }
    raise(c, f);
  }
  // The other direction: input triangles far from the hex boundary (a part cut off or missing)
  // raise the tet holding their centroid.
  std::vector<double> far;
  const double diag = (input.V.colwise().maxCoeff() - input.V.colwise().minCoeff()).norm();
  hausdorff_distance(input, hex_boundary_surface(mesh), QualityParams{}.hausdorff_spacing_rel * diag, nullptr, &far);
  long long nf = 0;
  for (Eigen::Index f = 0; f < input.F.rows(); ++f) {
    const double d = far[f] / diag * 1000;
    if (!(d > target)) continue;
    ++nf;
    raise((input.V.row(input.F(f, 0)) + input.V.row(input.F(f, 1)) + input.V.row(input.F(f, 2))).transpose() / 3, factor(d));
  }
  grade_tet_field(vm.original, p.sizing.gradation, ts);
  if (hexes) *hexes = nh;
  if (faces) *faces = nf;
  return ts;
}

namespace {

// The vertices of the given surface faces and of the tets within `rings` rings of tets of them.
std::vector<int> vertices_near(const std::vector<int>& faces, const Eigen::MatrixX3i& F, const TetMesh& tets,
                               const std::vector<std::vector<int>>& vertex_tets, int rings) {
  std::vector<int> verts;
  for (const int f : faces)
    for (int k = 0; k < 3; ++k) verts.push_back(F(f, k));
  for (int ring = 0; ring < rings; ++ring) {
    std::vector<int> next = verts;
    for (const int v : verts)
      for (const int t : vertex_tets[v])
        for (int k = 0; k < 4; ++k) next.push_back(tets.T(t, k));
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    verts = std::move(next);
  }
  return verts;
}

}  // namespace

Status refine_by_distance(const Segmentation& seg, const TriMesh& input, const PipelineParams& params,
                          const DistanceRefineParams& rp, PipelineResult& res, DistanceRefineReport& report,
                          std::vector<StageStats>* stages, const std::function<void(const char*)>& progress) {
  report = DistanceRefineReport{};
  std::vector<StageStats> local;
  std::vector<StageStats>& st = stages ? *stages : local;
  // the quality report of a mesh, timed
  auto measure = [&](const HexMesh& mesh, QualityReport& q, double& seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    const Status m = quality_report(mesh, &input, QualityParams{}, q);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return m;
  };
  if (progress) progress("measuring");
  QualityReport& q = report.quality;
  Status s = measure(res.mesh, q, report.quality_seconds);
  if (!s) return s;
  report.before = report.after = q.hausdorff_mesh_to_ref;
  if (!(rp.target_permille > 0) || res.extractor != "grid" || !res.optimized) return {};
  // the tets of each vertex, to set the factors round the faces that would meet
  std::vector<std::vector<int>> vertex_tets(res.vm.original.V.rows());
  for (Eigen::Index t = 0; t < res.vm.original.T.rows(); ++t)
    for (int k = 0; k < 4; ++k) vertex_tets[res.vm.original.T(t, k)].push_back(static_cast<int>(t));
  // Every round magnifies the first magnified volume (not the last round's) by a field that
  // accumulates: the factors the last mesh asks for multiply those of the rounds before, at
  // most total_max_scale, so a place still too far is magnified further and one that came close
  // keeps its factor.  The field is measured on the last mesh made, kept or not.
  const VolumeMagnification base = res.vm;
  Eigen::VectorXd acc = Eigen::VectorXd::Ones(base.original.T.rows());
  HexMesh last_mesh = res.mesh;
  QualityReport last_q = q;
  for (int round = 1; round <= rp.rounds; ++round) {
    if (std::max(q.hausdorff_mesh_to_ref, q.hausdorff_ref_to_mesh) <= rp.target_permille) break;
    if (progress) progress("magnifying where the hex boundary misses the surface");
    const std::string suffix = " (refined " + std::to_string(round) + ")";
    StageStats ms("magnify by distance" + suffix);
    const auto t0 = std::chrono::steady_clock::now();
    long long hexes = 0, faces = 0;
    const Eigen::VectorXd asked = distance_tet_scale(base, last_mesh, last_q, input, rp, &hexes, &faces);
    const Eigen::VectorXd before = acc;
    Eigen::VectorXd ts = acc.cwiseProduct(asked).cwiseMin(std::max(rp.total_max_scale, 1.0));
    grade_tet_field(base.original, rp.sizing.gradation, ts);
    VolumeMagnification vm;
    Status m;
    int retries = 0;
    for (;; ++retries) {
      m = magnify_by_scale(base.deformed, seg.surface.F, base.surface_vertices, ts, rp.scale_field, vm);
      if (m || vm.intersecting_faces.empty() || retries == rp.intersection_retries) break;
      for (const int v : vertices_near(vm.intersecting_faces, seg.surface.F, base.original, vertex_tets, 2))
        for (const int t : vertex_tets[v]) ts[t] = retries == 0 ? before[t] : 1;
    }
    ms.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ms.add("hexes_over", static_cast<double>(hexes));
    ms.add("input_faces_over", static_cast<double>(faces));
    ms.add("tets_scaled", static_cast<double>((ts.array() > 1 + 1e-9).count()));
    ms.add("max_scale", ts.maxCoeff());
    ms.add("intersection_retries", retries);
    ms.add("h_dis_before", last_q.hausdorff_mesh_to_ref);
    ++report.rounds;
    if (!m) {
      ms.warn(m.message() + ": the mesh kept stays");
      st.push_back(ms);
      break;
    }
    st.push_back(ms);
    acc = ts;
    vm.original = base.original;
    vm.rois = base.rois;
    PipelineResult next;
    next.vm = std::move(vm);
    // the core offset, lattice shift and closing of the first mesh, given up as soon as hexes stay
    // inverted in the magnified space: a remeshing that needs another lattice is not worth its
    // time (the elephant's and fandisk's second lattices, 20 s each for nothing; the meshes
    // kept, bear's and bunny00's, came from the first)
    PipelineParams pp = params;
    pp.extractor = "grid";
    pp.core_offsets = {res.core_offset};
    pp.grid_shifts = {res.grid_shift};
    pp.grid.split = res.grid_split;
    pp.grid.fill_outside = res.core_fill;  // the first mesh's closing or none, not a second candidate
    pp.grid_fill_below = 0;
    pp.grid_give_up_last = true;
    const size_t first = st.size();
    s = run_pipeline_on(seg, pp, next, &st, progress);
    for (size_t i = first; i < st.size(); ++i) st[i].name += suffix;
    if (!s) {
      // a stage that failed outright (the elephant's core falling apart on the coarse lattice of
      // --split 2) fails the remeshing, not the mesh kept
      if (st.size() == first) st.push_back(StageStats("remesh" + suffix));
      st.back().warn(s.message() + ": the mesh kept stays");
      s = Status{};
      break;
    }
    if (!next.optimized) {
      st.back().warn(next.optimized.message() + ": the mesh kept stays");
      break;
    }
    QualityReport q2;
    double q2_seconds = 0;
    if (!(s = measure(next.mesh, q2, q2_seconds))) return s;
    StageStats& last = st.back();
    last.add("h_dis", q2.hausdorff_mesh_to_ref);
    // a round whose mesh is farther than the one it was measured on ends the rounds (fandisk's
    // and anchor's first: 14.5 -> 18.2 and 13.2 -> 15.3, whose second rounds failed after 13 and
    // 21 s of intersection retries); a closer one is measured even if not kept (the knot's
    // rounds, 8.72 -> 8.35 -> 8.01 -> 7.97, all with averages 0.844 under the first mesh's 0.846;
    // all at 10,000 hexes, on the working surface, before the fitting surface)
    const bool closer = q2.hausdorff_mesh_to_ref < last_q.hausdorff_mesh_to_ref;
    last_mesh = next.mesh;
    last_q = q2;
    // issue 5's quality bounds, 0.3 and 0.85, are not given up for the distance
    const bool worse = q2.min_scaled_jacobian < std::min(0.3, q.min_scaled_jacobian) ||
                       q2.avg_scaled_jacobian < std::min(0.85, q.avg_scaled_jacobian);
    if (q2.hausdorff_mesh_to_ref >= q.hausdorff_mesh_to_ref || worse) {
      char why[240];
      std::snprintf(why, sizeof why,
                    "the remeshed boundary is %.3g per mille from the input (kept %.3g), its scaled Jacobian %.3g / %.3g (kept %.3g / %.3g): the mesh kept stays",
                    q2.hausdorff_mesh_to_ref, q.hausdorff_mesh_to_ref, q2.min_scaled_jacobian, q2.avg_scaled_jacobian,
                    q.min_scaled_jacobian, q.avg_scaled_jacobian);
      last.warn(why);
      if (!closer) break;
      continue;
    }
    // the remeshing is the grid's: why a polycube asked for failed stays in the result
    next.polycube_failure = std::move(res.polycube_failure);
    next.polycube = std::move(res.polycube);
    res = std::move(next);
    q = std::move(q2);
    report.quality_seconds = q2_seconds;
    ++report.kept;
    report.after = q.hausdorff_mesh_to_ref;
  }
  return {};
}

}  // namespace hexmag::adapt
