#include "hexmag/optimize.h"

#include <Eigen/Geometry>
#include <chrono>

#include "hexmag/aabb.h"
#include "hexmag/hex_topology.h"
#include "hexmag/quality.h"

namespace hexmag {

Status optimize_hex(const TriMesh& surface, const std::vector<char>& on_surface, const OptimizeParams& p,
                    HexMesh& mesh, OptimizeReport* report, StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  if (static_cast<Eigen::Index>(on_surface.size()) != mesh.V.rows())
    return Status::error("optimize: one surface flag per vertex expected");
  OptimizeReport r;
  Eigen::VectorXd sj = scaled_jacobian(mesh);
  r.inverted_before = (sj.array() <= 0).count();
  r.min_sj_before = sj.minCoeff();
  r.avg_sj_before = sj.mean();
  // reference cube per element: its mean edge length (defined even for inverted elements)
  Eigen::VectorXd h(mesh.H.rows());
  for (Eigen::Index e = 0; e < mesh.H.rows(); ++e) {
    double s = 0;
    for (const auto& ed : kHexEdges) s += (mesh.V.row(mesh.H(e, ed[0])) - mesh.V.row(mesh.H(e, ed[1]))).norm();
    h[e] = s / 12;
  }
  const CornerMesh cm = hex_corners(mesh, h);
  const Eigen::MatrixX3d start = mesh.V;
  const TriangleTree tree(surface.V, surface.F);
  // Rounds: every vertex moves, the surface ones in the tangent plane of their closest surface
  // point; then those are projected back onto the surface.
  const std::vector<char> none;
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(mesh.V.rows(), 3);
  auto project = [&]() {
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
      if (!on_surface[v]) continue;
      Eigen::Vector3d cp;
      int f = -1;
      tree.squared_distance(mesh.V.row(v).transpose(), &cp, &f);
      mesh.V.row(v) = cp.transpose();
      const Eigen::Vector3d a = surface.V.row(surface.F(f, 0)), b = surface.V.row(surface.F(f, 1)), c = surface.V.row(surface.F(f, 2));
      normals.row(v) = (b - a).cross(c - a).normalized().transpose();
    }
  };
  project();
  for (int round = 0; round < p.slide_rounds; ++round) {
    untangle(cm, none, p.untangle, mesh.V, &normals);
    project();
    ++r.slide_rounds;
  }
  // last: the interior settles with the surface where it is
  untangle(cm, on_surface, p.untangle, mesh.V);
  sj = scaled_jacobian(mesh);
  // never hand back something worse than what came in
  const long long inv = (sj.array() <= 0).count();
  if (inv > r.inverted_before || (inv == r.inverted_before && sj.minCoeff() < r.min_sj_before)) {
    mesh.V = start;
    sj = scaled_jacobian(mesh);
    r.slide_rounds = 0;
    r.kept_input = true;
  }
  r.inverted_after = (sj.array() <= 0).count();
  r.min_sj_after = sj.minCoeff();
  r.avg_sj_after = sj.mean();
  if (report) *report = r;
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->add("inverted_before", static_cast<double>(r.inverted_before));
    stats->add("min_sj_before", r.min_sj_before);
    stats->add("min_sj", r.min_sj_after);
    stats->add("avg_sj", r.avg_sj_after);
    stats->add("slide_rounds", r.slide_rounds);
  }
  if (r.inverted_after > 0)
    return Status::error("optimize: " + std::to_string(r.inverted_after) + " hexes stay inverted");
  return {};
}

}  // namespace hexmag
