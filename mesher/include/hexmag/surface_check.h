#pragma once
/// @file surface_check.h
/// Validation of an input triangle surface before it is meshed: the mesher needs one closed,
/// manifold, outward-oriented, non-self-intersecting surface with finite coordinates.
#include <string>

#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag {

struct SurfaceCheckParams {
  bool self_intersections = true;     ///< test with CGAL's does_self_intersect (O(F log F))
  bool fix_orientation = true;        ///< orient faces consistently outward (with a warning)
  bool allow_components = false;      ///< accept several closed components
  double degenerate_area_rel = 1e-14; ///< a face whose area < this * bbox_diag^2 is degenerate
};

/// What check_surface found.  Counts are of the input as given.
struct SurfaceReport {
  long long vertices = 0, faces = 0;
  long long unreferenced_vertices = 0;  ///< removed (with a warning)
  long long nonfinite_vertices = 0;     ///< NaN or infinite coordinates
  long long degenerate_faces = 0;       ///< repeated corner or (near-)zero area
  long long border_edges = 0;           ///< edges with one face: the surface is open
  long long nonmanifold_edges = 0;      ///< edges with more than two faces
  long long nonmanifold_vertices = 0;   ///< vertices whose faces form more than one fan
  long long components = 0;             ///< edge-connected components
  long long self_intersecting_pairs = -1;  ///< face pairs that intersect; -1 when not tested
  long long flipped_faces = 0;          ///< faces re-oriented to make the surface outward
  long long genus = -1;                 ///< handles (surface_genus), once the surface is closed and manifold
  double area = 0, volume = 0, bbox_diag = 0;
};

/// Check (and, where safe, repair) a triangle surface: removes unreferenced vertices and orients
/// the faces consistently outward; every other problem is an error.
/// @param[in]     name  file name for messages
/// @param[in,out] surf  #V x 3, #F x 3; on success closed, manifold and outward
/// @return error listing every problem found ("bunny.off: not closed: 12 border edges; ...")
Status check_surface(const std::string& name, TriMesh& surf, const SurfaceCheckParams& params,
                     SurfaceReport* report = nullptr, StageStats* stats = nullptr);

/// read_surface followed by check_surface.
Status load_surface(const std::string& path, TriMesh& surf, const SurfaceCheckParams& params,
                    SurfaceReport* report = nullptr, StageStats* stats = nullptr);

}  // namespace hexmag
