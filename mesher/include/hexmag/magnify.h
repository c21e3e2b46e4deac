#pragma once
/// @file magnify.h
/// Magnification of the ROIs on the surface (paper section 3.2): each ROI's vertices are sent
/// to their box-guided targets, a band around them is free, the rest stays fixed, and an
/// as-rigid-as-possible deformation (Sorkine & Alexa 2007) fills in the band smoothly.
#include <array>
#include <string>
#include <vector>

#include "hexmag/roi_box.h"
#include "hexmag/segment.h"
#include "hexmag/tet_deform.h"
#include "hexmag/tetrahedralize.h"
#include "hexmag/untangle.h"

namespace hexmag {

struct MagnifyParams {
  /// Width of the free band around an ROI, in units of the width of the ROI box's base: vertices
  /// closer than that to the ROI move freely, farther ones stay fixed.  Measured on a sphere with
  /// a cylinder of radius 0.15 magnified 2x (exact labels): band 1.0 moved sphere points more
  /// than 0.3 from the junction by 1.17% of the diagonal, 0.5 leaves them in place; with the box
  /// height as unit the band covered most of the sphere.  Those moves do not reach the mesh,
  /// which is mapped back, but the gentler size transition does: `hexmag mesh` on the six
  /// public models at 9,000 to 11,000 hexes (five sizes) gives 30 valid meshes with 1.0, and 24
  /// with 0.5 (knot loses its core at 9,500 and 11,000, anchor is valid at 10,000 only); knot's
  /// average is 0.844-0.851 against 0.827-0.844 (bench/README.md, session 19).
  double band = 1.0;
  /// ROIs magnified together: each group (segment ids) moves by one similarity, its members'
  /// common factor about the mean of their box centres (weighted by control vertices), so two
  /// side by side cannot grow into each other (magnify_volume forms the groups).  Its members
  /// must have one uniform factor.
  std::vector<std::vector<int>> together;
  int arap_iterations = 10;
  double arap_tolerance = 1e-4;  ///< relative energy change that stops the ARAP iterations
};

struct RoiMagnification {
  int id = -1;
  RoiBox box;
  std::array<double, 3> scale = {1, 1, 1};
  int group = -1;                  ///< index in MagnifyParams::together, or -1: its own box
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();  ///< with a group: the centre of its similarity
  long long control_vertices = 0, band_vertices = 0;
};

struct SurfaceMagnification {
  Eigen::MatrixX3d V;                    ///< #V x 3 deformed positions of seg.surface
  std::vector<RoiMagnification> rois;
  std::vector<int> vertex_roi;           ///< #V index into rois of the ROI that moves it, or -1
};

/// Magnify every ROI of the segmentation by its scale factors.
/// @return error if an ROI has no box (no neighbour), a group's members differ in factor or are
///         not uniform, or the deformation fails
Status magnify_surface(const Segmentation& seg, const MagnifyParams& params, SurfaceMagnification& out,
                       StageStats* stats = nullptr);

struct VolumeParams {
  TetParams tet;
  /// Where the deformed surface intersects itself, or the interior cannot be untangled, the
  /// ROIs involved have (factor - 1) multiplied by this, and the deformation is redone.
  double reduction = 0.75;
  int max_reductions = 12;   ///< after these the ROIs involved are not magnified at all
  /// Two ROIs whose surfaces still intersect each other after this many reductions of both are
  /// side by side (elephant's tusk beside its trunk: cut from 2 to 1.13 and 1.18, the tusk then
  /// too thin for a single hex): they are magnified together instead (MagnifyParams::together),
  /// at the smaller of their two factors, and reduced together after that.  Only ROIs with one
  /// uniform factor merge; one with factors per axis is reduced as before.  -1: never.
  /// `hexmag mesh` at five sizes (9,000-11,000): with 3, elephant, anchor and knot all valid,
  /// least 0.364, the elephant's tusk box 1.64 of its factor cubed at 10,000; with 2, elephant
  /// 0.163 at 10,500 and the knot's averages 0.829-0.838; with 4, elephant 0.166 at 10,000.
  int merge_after = 3;
  /// Untangling of what the harmonic extension inverts.  theta = 0.5: on the 2x cylinder the
  /// default 1/128 left 3 of 13 tets inverted after 6 eps updates, 0.5 untangled all in 4.
  /// Up to 10 eps updates without progress: with 4, the sphere with cylinder at factor 2 kept
  /// one tet inverted, was cut to 1.75, and its polycube then failed (17 tets inverted); with
  /// 10 it untangles (171 tets) and the polycube's mesh is 0.543 / 0.955 with 52 components.
  UntangleOptions untangle = [] {
    UntangleOptions o;
    o.theta = 0.5;
    o.max_stalled = 10;
    return o;
  }();
};

struct RoiVolume {
  int id = -1;
  std::array<double, 3> scale_asked = {1, 1, 1}, scale_used = {1, 1, 1};
  std::vector<int> together;  ///< the other ROIs (ids) magnified with it by one similarity
  /// Volume of the tets whose original centroid lies in the ROI's box, before and after: for an
  /// ROI that fills its box the ratio is the product of the factors.
  double volume_before = 0, volume_after = 0;
  RoiBox box;
};

/// The map between the two spaces: original and deformed tet meshes with identical connectivity.
struct VolumeMagnification {
  TetMesh original;                 ///< tets of seg.surface; its first #V vertices are the surface's
  TetMesh deformed;                 ///< same T, deformed positions
  Eigen::Index surface_vertices = 0;
  std::vector<RoiVolume> rois;
  long long self_intersections = 0;  ///< intersecting face pairs of the final deformed surface
  /// magnify_by_scale: the surface faces of those pairs (up to 1000 pairs), to reduce the factors there
  std::vector<int> intersecting_faces;
  long long repaired_tets = 0;       ///< tets the interior update inverted (or flattened) and untangling fixed
  long long inverted_tets = 0;       ///< tets of volume <= 0 left in the result
  int reductions = 0;                ///< rounds of factor reduction that were needed
  int merges = 0;                    ///< rounds that merged ROIs into groups (VolumeParams::merge_after)
};

/// The paper's magnification stage (section 3.2): tetrahedralize the working surface, magnify
/// the ROIs on the surface (magnify_surface), reduce the factor of any ROI whose deformation
/// makes the surface intersect itself, move the interior with the surface (harmonic_interior)
/// and untangle what that inverts (untangle_interior).
/// @param[out] stages  if not null, receives one record per sub-stage (tetrahedralize, surface,
///                     self-intersection test, interior)
/// @return error if tetrahedralization or a deformation fails, or if the result still has a
///         self-intersection or an inverted tet
Status magnify_volume(const Segmentation& seg, const MagnifyParams& mparams, const VolumeParams& vparams,
                      VolumeMagnification& out, std::vector<StageStats>* stages = nullptr);

struct ScaleFieldParams {
  /// The deformation's energy: corner energies of every tet against its original shape scaled
  /// by its factor.  theta 0.5 weighs volume (the factor) as much as shape.
  UntangleOptions untangle = shape_options(0.5, 12, 300);
  /// Keep the working surface's planar patches planar: their vertices slide in their planes
  /// (along the line where two meet, held where three do) instead of being held where the
  /// factor is 1, so a polyhedral part keeps its outline and the refined region grows by
  /// compressing the rest (r-adaptation).  Without it a magnified region of a plate bends the
  /// plate's faces, the grid padding misses their creases and the mesh cuts the part's edges.
  /// Off by default: on the L-bracket it keeps the geometry (strain energy 0.4% below the finest
  /// uniform mesh's instead of 2% above) but refines less (error 0.092 at 26,304 dofs against
  /// 0.088 at 28,398); on the plate the hole's padding, one hex through the fixed thickness,
  /// comes out coarser (bench/README.md, "hexmag adapt").
  bool keep_planes = false;
  /// Planar patches normal to x, y or z stay planar and parallel to themselves but move as a
  /// whole (their vertices' normal coordinates are tied), so a part's outline grows with the
  /// region magnified inside it instead of compressing the rest (the plate's hole can grow, its
  /// outer faces move out, its thickness stays one value).  Other planar patches, and vertices
  /// that are also on one, slide as with keep_planes.
  bool float_planes = false;
};

/// Volumetric magnification by a scale field (the adaptive loop's route (b)): each tet t of
/// `original` should become tet_scale[t] times itself, up to a rotation.  Minimizes the
/// foldover-free energy of untangle.h with each tet's reference scaled by its factor, over every
/// vertex except the surface vertices whose tets all keep factor 1 (they stay put); with
/// keep_planes, the vertices of planar surface patches slide in their planes instead.  A field
/// that is constant gives a pure scaling.  Unlike the ROI boxes, any sizing field becomes a
/// deformation.
/// @param[in] original          the tet mesh of the working surface (its first surface_vertices
///                              vertices are the surface's)
/// @param[in] surface_faces     the working surface's triangles (for the self-intersection test)
/// @param[in] tet_scale         #T factors >= 1
/// @return error if a tet is inverted or the deformed surface intersects itself
Status magnify_by_scale(const TetMesh& original, const Eigen::MatrixX3i& surface_faces, Eigen::Index surface_vertices,
                        const Eigen::VectorXd& tet_scale, const ScaleFieldParams& params, VolumeMagnification& out,
                        StageStats* stats = nullptr);

/// Factors as "2x2x1.5" (three significant digits each), for reports and warnings.
std::string scale_text(const std::array<double, 3>& scale);

/// Distance from p to the ROI box (0 inside).
double box_distance(const RoiBox& box, const Eigen::Vector3d& p);

}  // namespace hexmag
