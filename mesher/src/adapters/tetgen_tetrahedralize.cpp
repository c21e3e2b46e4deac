// Adapter: TetGen 1.5 (library API, built with -DTETLIBRARY).  The only file that includes
// tetgen.h.
#include <tetgen.h>

#include <string>

#include "tetgen_adapter.h"

namespace hexmag::tetgen {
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

Status tetrahedralize(const TriMesh& surf, const std::string& switches, TetMesh& out) {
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
  std::string sw = switches;
  try {
    ::tetrahedralize(&sw[0], &in, &res);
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
  return {};
}

}  // namespace hexmag::tetgen
