#pragma once
/// @file features.h
/// Sharp features of a triangle surface: its creases (edges whose dihedral angle exceeds a
/// threshold) and corners (vertices where three or more creases meet), with closest-point
/// queries, so hex vertices put on a crease or a corner can be kept there.
#include <array>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "hexmag/aabb.h"
#include "hexmag/types.h"
#include "hexmag/untangle.h"

namespace hexmag {

/// Dihedral angle (degrees) above which an edge is a crease, for the grid padding and the
/// optimizer alike.
constexpr double kCreaseAngleDeg = 45;

class FeatureEdges {
 public:
  /// @param angle_deg  an edge is a crease when its two faces' normals differ by more than this
  explicit FeatureEdges(const TriMesh& surface, double angle_deg = kCreaseAngleDeg);
  bool empty() const { return a_.empty(); }
  long long creases() const { return static_cast<long long>(a_.size()); }
  long long corners() const { return static_cast<long long>(corners_.size()); }
  /// Distance from p to the nearest crease; that point and the crease's unit direction there.
  /// Infinite when there is no crease.
  double closest(const Eigen::Vector3d& p, Eigen::Vector3d* cp = nullptr, Eigen::Vector3d* dir = nullptr) const;
  /// Distance from p to the nearest corner, and that corner; infinite when there is none.
  double closest_corner(const Eigen::Vector3d& p, Eigen::Vector3d* corner = nullptr) const;

 private:
  std::vector<Eigen::Vector3d> a_, b_;  // crease segments
  std::vector<Eigen::Vector3d> corners_;
  BoxTree tree_;
};

/// The patches of a surface: edge-connected triangles between creases (dihedral angle over
/// crease_deg), numbered in the order of their first triangle.
std::vector<int> surface_patches(const TriMesh& surface, double crease_deg, int& count);

/// The patches of a surface a hex mesh's boundary vertices belong to: those of each vertex's
/// boundary quads (one: inside a patch, two: on their crease, three or more: at a corner).
struct SurfaceLabels {
  std::vector<int> face_patch;                   ///< #F of the surface: its patch; empty: no labels
  int count = 0;                                 ///< number of patches
  std::vector<std::vector<int>> vertex_patches;  ///< #V of the hex mesh, sorted; empty inside
  bool empty() const { return face_patch.empty(); }
};

/// A surface cut into patches, for closest points restricted to one patch, to the crease between
/// two given patches, or to a corner of three: a hex boundary vertex labelled with its quads'
/// patches stays on its own part of the surface instead of jumping to the nearest one (a vertex
/// of a plate's face beside a hole, pulled onto the hole's wall).
class PatchSurface {
 public:
  /// @param face_patch  #F patch of each triangle (0 .. count-1)
  PatchSurface(const TriMesh& surface, const std::vector<int>& face_patch, int count);
  int count() const { return static_cast<int>(trees_.size()); }
  /// Distance from x to patch P; that point and the unit normal of its triangle.  Infinite for an
  /// unknown or empty patch.
  double closest_on_patch(int P, const Eigen::Vector3d& x, Eigen::Vector3d* cp = nullptr,
                          Eigen::Vector3d* normal = nullptr) const;
  /// Distance from x to the crease between patches P and Q; that point and the crease's unit
  /// direction there.  Infinite when they do not meet.
  double closest_on_crease(int P, int Q, const Eigen::Vector3d& x, Eigen::Vector3d* cp = nullptr,
                           Eigen::Vector3d* dir = nullptr) const;
  /// Distance from x to the nearest surface vertex in three or more of `labels`' patches; that
  /// vertex.  Infinite when there is none.
  double closest_corner(const std::vector<int>& labels, const Eigen::Vector3d& x, Eigen::Vector3d* cp = nullptr) const;

 private:
  TriMesh surface_;
  std::vector<std::vector<int>> faces_;                                   // per patch
  std::vector<std::unique_ptr<TriangleTree>> trees_;                      // per patch
  std::map<std::pair<int, int>, std::vector<std::array<int, 2>>> creases_;  // by patch pair
  std::vector<int> corners_;                                              // vertices of >= 3 patches
  std::vector<std::vector<int>> vertex_patches_;
};

/// Planar patches of a surface: maximal edge-connected sets of triangles whose normals lie
/// within `angle_deg` of the seed triangle's and whose vertices lie within `dist_rel` of the
/// bounding-box diagonal from its plane; patches smaller than `min_area_rel` of the surface's
/// area are dropped (a lone triangle of a curved surface is no face to keep flat).
struct PlanarPatches {
  Eigen::VectorXi face_patch;            ///< #F patch of each triangle, -1 when in none
  std::vector<Eigen::Vector3d> normal;   ///< unit normal of each patch
  std::vector<double> area;              ///< area of each patch
};
PlanarPatches planar_patches(const TriMesh& surface, double angle_deg = 1, double dist_rel = 1e-4,
                             double min_area_rel = 1e-3);

/// The planes each surface vertex must stay in so that the planar patches stay planar while the
/// vertex moves: up to two independent patch normals as a Slide row (n1, n2 orthonormal), and a
/// lock where three or more independent planes meet (a corner).  Normals closer than 20 degrees
/// to the span of those already taken are skipped.
/// @param[in]     surface  the surface (its vertices are the first rows of slide and locked)
/// @param[in,out] slide    rows set for the vertices of patches (sized to at least #V by the caller)
/// @param[in,out] locked   set to 1 at corners
/// @return the number of vertices constrained
long long planar_patch_constraints(const TriMesh& surface, const PlanarPatches& patches, Slide& slide,
                                   std::vector<char>& locked);

/// Ties for planar patches normal to a coordinate axis (within 1e-6): at each vertex all of
/// whose patches are such, coordinate k of the patch normal to axis k joins that patch's group
/// (patches of one plane share a group), so each patch can move along its normal as a whole
/// and stays an axis-aligned plane (Slide::tie).  Vertices with any other patch get no tie.
/// @param[in,out] tie  #V x 3, -1 where not tied (rows beyond the surface's are left alone)
/// @return the number of vertices tied
long long axis_plane_ties(const TriMesh& surface, const PlanarPatches& patches, Eigen::MatrixX3i& tie);

}  // namespace hexmag
