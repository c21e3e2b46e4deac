#include "hexmag/tetrahedralize.h"

#include <chrono>
#include <sstream>
#include <string>

#include "adapters/tetgen_adapter.h"
#include "hexmag/surface_check.h"

namespace hexmag {

Status tetrahedralize(const TriMesh& surf, const TetParams& p, TetMesh& out, StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  if (surf.F.rows() < 4) return Status::error("tetrahedralize: the surface has fewer than 4 faces");
  if (p.radius_edge != 0 && p.radius_edge < 1.1)
    return Status::error("tetrahedralize: radius-edge bound must be >= 1.1 (TetGen does not terminate below)");
  // TetGen as Debian builds it aborts on an assertion for some bad inputs (a self-intersecting
  // surface under -Y did, in the tests), so the surface is checked first: closed, manifold,
  // one-or-more components, no self-intersection.
  {
    TriMesh copy = surf;
    SurfaceCheckParams cp;
    cp.allow_components = true;
    cp.fix_orientation = false;
    Status s = check_surface("tetrahedralize input", copy, cp);
    if (!s) return Status::error("tetrahedralize: " + s.message());
    if (copy.V.rows() != surf.V.rows()) return Status::error("tetrahedralize: the surface has unreferenced vertices");
  }
  const double diag = (surf.V.colwise().maxCoeff() - surf.V.colwise().minCoeff()).norm();
  std::ostringstream sw;
  sw << "pzQ";  // PLC, 0-based, quiet
  if (p.keep_surface) sw << "Y";
  if (p.radius_edge > 0) sw << "q" << p.radius_edge;
  if (p.max_volume_rel > 0) sw << "a" << p.max_volume_rel * diag * diag * diag;
  Status s = tetgen::tetrahedralize(surf, sw.str(), out);
  if (!s) return s;
  // Orient every tet positively (TetGen's own convention is the opposite handedness).
  const Eigen::VectorXd vol = tet_volumes(out);
  long long degenerate = 0;
  for (Eigen::Index t = 0; t < out.T.rows(); ++t) {
    if (vol[t] < 0) std::swap(out.T(t, 2), out.T(t, 3));
    if (vol[t] == 0) ++degenerate;
  }
  if (degenerate > 0)
    return Status::error("tetrahedralize: " + std::to_string(degenerate) + " tetrahedra of zero volume");
  if (p.keep_surface && out.V.rows() >= surf.V.rows() &&
      !(out.V.topRows(surf.V.rows()).array() == surf.V.array()).all())
    return Status::error("tetrahedralize: TetGen moved surface vertices despite -Y");
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->add("tets", static_cast<double>(out.T.rows()));
    stats->add("vertices", static_cast<double>(out.V.rows()));
    stats->add("steiner_points", static_cast<double>(out.V.rows() - surf.V.rows()));
  }
  return {};
}

}  // namespace hexmag
