// Adapter: TetGen 1.5 (library API, built with -DTETLIBRARY).  The only file that includes
// tetgen.h.
#include <tetgen.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <string>

#include "hexmag/surface_check.h"
#include "hexmag/tetrahedralize.h"

namespace hexmag {
namespace {

// TetGen reports failures by throwing an int; see tetgen.h terminatetetgen().
std::string tetgen_error(int code) {
  switch (code) {
    case 1: return "TetGen ran out of memory";
    case 2: return "TetGen internal error";
    case 3: return "the surface intersects itself (TetGen found a self-intersection)";
    case 4: return "a feature is smaller than TetGen's tolerance (very small or sliver faces)";
    case 5: return "two facets are too close to each other";
    case 10: return "TetGen rejected the input surface";
    default: return "TetGen failed with code " + std::to_string(code);
  }
}

}  // namespace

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
  tetgenio in, res;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(surf.V.rows());
  in.pointlist = new REAL[3 * in.numberofpoints];
  for (int i = 0; i < in.numberofpoints; ++i)
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = surf.V(i, k);
  in.numberoffacets = static_cast<int>(surf.F.rows());
  in.facetlist = new tetgenio::facet[in.numberoffacets];
  for (int f = 0; f < in.numberoffacets; ++f) {
    tetgenio::facet& fc = in.facetlist[f];
    tetgenio::init(&fc);
    fc.numberofpolygons = 1;
    fc.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&fc.polygonlist[0]);
    fc.polygonlist[0].numberofvertices = 3;
    fc.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) fc.polygonlist[0].vertexlist[k] = surf.F(f, k);
  }
  std::ostringstream sw;
  sw << "pzQ";  // PLC, 0-based, quiet
  if (p.keep_surface) sw << "Y";
  if (p.radius_edge > 0) sw << "q" << p.radius_edge;
  if (p.max_volume_rel > 0) sw << "a" << p.max_volume_rel * diag * diag * diag;
  std::string switches = sw.str();
  try {
    ::tetrahedralize(&switches[0], &in, &res);
  } catch (int code) {
    return Status::error("tetrahedralize: " + tetgen_error(code));
  } catch (...) {
    return Status::error("tetrahedralize: TetGen failed");
  }
  if (res.numberoftetrahedra <= 0 || res.numberofcorners != 4)
    return Status::error("tetrahedralize: TetGen produced no tetrahedra");
  out.V.resize(res.numberofpoints, 3);
  for (int i = 0; i < res.numberofpoints; ++i)
    for (int k = 0; k < 3; ++k) out.V(i, k) = res.pointlist[3 * i + k];
  out.T.resize(res.numberoftetrahedra, 4);
  for (int t = 0; t < res.numberoftetrahedra; ++t)
    for (int k = 0; k < 4; ++k) out.T(t, k) = res.tetrahedronlist[4 * t + k];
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
