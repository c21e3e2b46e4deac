#pragma once
/// @file tetrahedralize.h
/// Tetrahedral mesh of the volume inside a closed surface (TetGen 1.5, constrained Delaunay).
#include <vector>

#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag {

struct TetParams {
  /// max tet volume / bbox_diag^3 (0: no bound).  With keep_surface, tets touching the surface
  /// are bounded by the surface's own resolution (no Steiner point may split a surface face).
  double max_volume_rel = 1e-4;
  double radius_edge = 1.5;      ///< TetGen -q radius-edge bound, >= 1.1 (0: no quality bound)
  /// Keep the surface exactly (TetGen -Y): every surface vertex is a tet vertex, every surface
  /// triangle a tet face, and no Steiner point lies on the surface.
  bool keep_surface = true;
};

/// Fill a closed, outward surface with tetrahedra.
/// @param[in]  surf  #V x 3, #F x 3 outward triangles (as check_surface leaves them)
/// @param[out] tets  #TV x 3 positions whose first #V rows are surf.V (with keep_surface),
///                   #T x 4 positively oriented tets
/// @return error if the surface is open, non-manifold, self-intersecting or inward (checked before
///         TetGen, which aborts on some such inputs), or naming TetGen's own complaint
Status tetrahedralize(const TriMesh& surf, const TetParams& params, TetMesh& tets,
                      StageStats* stats = nullptr);

/// Signed volume of each tet: det[v1 - v0, v2 - v0, v3 - v0] / 6.  @return #T values
Eigen::VectorXd tet_volumes(const TetMesh& tets);

/// Centroid of tet t (mean of its four corners).
Eigen::Vector3d tet_centroid(const TetMesh& tets, Eigen::Index t);

/// The tet each triangle of `faces` (vertex indices into tets.V) bounds, -1 for a triangle that
/// is no tet's face; the tets' boundary triangles bound one tet each.
std::vector<int> face_tets(const TetMesh& tets, const Eigen::MatrixX3i& faces);

/// The tets sharing a face with each tet, in the order of its faces (opposite corner 0..3).
std::vector<std::vector<int>> tet_neighbors(const TetMesh& tets);

}  // namespace hexmag
