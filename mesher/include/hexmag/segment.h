#pragma once
/// @file segment.h
/// Segmentation of the input surface and regions of interest (paper section 3.1): resample,
/// mean-curvature-flow skeleton (Tagliasacchi et al. 2012), medial ball size per vertex, segments
/// from the skeleton's parts of coherent thickness, merged where their feature sizes agree; ROIs
/// are the segments clearly thinner than the mesh average.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag {

struct SegmentParams {
  int target_faces = 8000;         ///< working resolution after isotropic remeshing (0: keep input)
  /// Remeshing can make a surface intersect itself where two parts lie closer than an edge
  /// (CGAL's dino.off at 6,000, 8,000 and 12,000 faces: 11-20 face pairs; hand.off, refined from
  /// 2,390; armadillo.off, coarsened from 52,000).  Then the input itself is the working
  /// surface when it has at most this many faces (dino: 0.476 / 0.872 at 10,000 hexes), and the
  /// segmentation fails with the reason otherwise.
  int keep_input_faces = 20000;
  /// Where the working surface misses the input by more than remesh_tolerance_rel of the
  /// diagonal (a thin tip the uniform edges cut off: bunny00's ear, 11.9 per mille at 8,000
  /// faces), the fitting surface (Segmentation::fit_surface) is the input remeshed with edges
  /// half as long within one working edge of the faces missed, and so on, at most
  /// remesh_max_level times (edges 1/2^level as long); 0: no fitting surface.
  double remesh_tolerance_rel = 1e-3;
  int remesh_max_level = 3;
  double feature_angle_deg = 60;   ///< dihedral angle above which an edge is kept sharp
  int remesh_iterations = 3;
  /// CGAL's medially-centred flow (Voronoi poles): better centred skeletons, so better medial
  /// sizes.
  bool medially_centered = true;
  /// Adjacent segments merge while their feature sizes differ by less than this factor; this
  /// undoes skeleton splits that carry no change of thickness.
  double merge_ratio = 1.6;
  /// Weight of the boundary length in the graph cut that smooths segment boundaries (0: off).
  double smoothing = 1.0;
  double relabel_cost = 0.5;  ///< graph-cut cost for a face to leave its region (log-size units)
  double min_area_fraction = 0.005;  ///< smaller segments merge into their widest neighbour
  /// A segment under this area fraction whose size lies between a thinner and a thicker
  /// neighbour is a transition band and joins the neighbour nearer in size.
  double transition_area_fraction = 0.03;
  /// Automatic ROI: mean feature size / segment feature size >= min_scale.  The paper's rule is
  /// min_scale = 1 (any segment thinner than average); a factor below 1.25 buys little.
  double min_scale = 1.25;
  /// Cap on automatic scale factors: 2, the paper's (its Table 1: 1.5 to 2.2).  With 4, bunny00's
  /// ears got 3.98, held about half of the hexes, and the rest lost its paws: `hexmag mesh` at
  /// 10,000 hexes gave 0.500 / 0.857 with Hausdorff 26.5 / 52.5 per mille, against 0.330 / 0.881
  /// and 18.8 / 25.8 with 2; at 9,000 to 11,000 hexes every mesh of the six public models is
  /// valid with either cap; under 0.3 are anchor at 9,000 and 9,500 (0.268, 0.273) and elephant
  /// at 9,500 (0.286) with 4, elephant at 9,000 with 2 (0.191 with VolumeParams' 10 stalled
  /// updates, 0.501 with 4 of them) (bench/README.md, session 21).
  double max_scale = 2.0;
  /// Automatic ROI also needs roi_aspect >= this: a protrusion (limb, ear, tusk; 1.02 to 13 on
  /// the public models with the deterministic skeleton) rather than the tapering corner of a
  /// thick part (a 2 x 1.5 x 1 box's corners: 0.31 to 0.63) or a bump of a few dozen faces
  /// (elephant: 0.67 to 0.76), whose medial balls shrink too.
  double min_roi_aspect = 1.0;
  /// Automatic ROI also needs Segment::bulge > this; -1 or less is no test.  The default 0 keeps
  /// the surfaces of holes out: a magnified hole widens and thins the material round it instead
  /// of enlarging any.  The pipe's bore (bulge -0.69) lost 30% of its box's tet volume at 1.44x;
  /// anchor's socket (-0.54) at 1.56x grew its box's volume 1.38 times, not 1.56^3 = 3.8, and
  /// held 0.41 of the factor cubed in hexes.  Without its two sockets anchor's grid mesh is
  /// valid at 9,000 to 11,000 hexes with minima 0.26 to 0.53 (0.20 to 0.27 with them), every
  /// box at 0.56 of its factor cubed or more (bench/README.md, session 20).
  double min_roi_bulge = 0.0;
  /// Also compute the ray-cast shape diameter (Shapira et al. 2008) per face, as an independent
  /// measure of thickness for each segment (Segment::sdf_radius).
  bool ray_cast_sdf = false;
};

struct Segment {
  int id = 0;
  long long faces = 0;
  double area = 0;
  double feature_size = 0;            ///< mean medial ball size of its faces (s_j)
  std::vector<int> neighbors;         ///< ids of adjacent segments, increasing
  /// For each neighbour (same order), the closed loops of surface vertices along the shared
  /// boundary.
  std::vector<std::vector<std::vector<int>>> boundary_loops;
  bool roi = false;
  std::array<double, 3> scale = {1, 1, 1};  ///< magnification along the ROI box's axes
  double sdf_radius = 0;              ///< mean ray-cast SDF / 2 of its faces (if computed)
  /// sum a_f n_f.(c_f - c) / sum a_f |c_f - c| over its faces (area a_f, unit outward normal n_f,
  /// centroid c_f) about its area centroid c: 1 for a sphere, near 2/pi for a limb's tube, and
  /// negative where the surface wraps round empty space (a bore, a socket).
  double bulge = 0;
};

struct Segmentation {
  TriMesh surface;                    ///< the resampled working surface
  /// The input resampled with finer edges where the working surface misses it (by more than
  /// SegmentParams::remesh_tolerance_rel), or empty when it does not: the hex boundary's
  /// vertices slide on it in the original space.
  TriMesh fit_surface;
  const TriMesh& fitting_surface() const { return fit_surface.F.rows() > 0 ? fit_surface : surface; }
  Eigen::VectorXd vertex_medial;      ///< #V medial ball size (distance to the skeletal point)
  Eigen::VectorXd face_medial;        ///< #F shape diameter value (mean of its vertices')
  Eigen::VectorXi face_segment;       ///< #F segment id in 0..#segments-1
  Eigen::VectorXd face_sdf;           ///< #F ray-cast shape diameter, or empty
  std::vector<Segment> segments;
  double mean_feature_size = 0;       ///< s: mean over all faces
  Eigen::MatrixX3d skeleton_points;   ///< #N x 3
  std::vector<std::array<int, 2>> skeleton_edges;
};

/// Segment a closed, manifold, outward surface and pick ROIs automatically.
/// @param[in] surf  #V x 3, #F x 3 (as check_surface leaves it)
/// @return error if remeshing or the skeleton fails
Status segment_surface(const TriMesh& surf, const SegmentParams& params, Segmentation& out,
                       StageStats* stats = nullptr);

/// Rebuild seg.segments (faces, area, feature size, neighbours, boundary loops) and the mean
/// feature size from seg.surface, seg.face_medial and seg.face_segment (labels 0..n-1, each used).
/// segment_surface ends with it; it also serves labels that come from elsewhere.
Status segments_from_labels(Segmentation& seg);

/// Choose ROIs: "none", "auto" (the rule of SegmentParams), or a comma-separated id list; then
/// apply explicit scales ("ID=2.0" uniform or "ID=9x4x1" along the ROI box's axes), which also
/// make their segments ROIs.  Errors name the bad id or spec.
Status select_rois(const std::string& roi, const std::vector<std::string>& scales,
                   const SegmentParams& params, Segmentation& seg);

/// The surface faces that ask for refinement, grouped: edge-connected clusters of the faces f
/// with member(f) and factor[f] >= min_factor; those of at least min_area_fraction of the
/// surface's area are kept, largest first (ties by first face), at most max_clusters.
struct FaceClusters {
  std::vector<int> cluster;         ///< #F cluster of each face, -1 for none
  std::vector<int> kept;            ///< the kept clusters, largest first
  std::vector<double> area;         ///< per cluster
  std::vector<double> mean_factor;  ///< per cluster, weighted by face area
  double surface_area = 0;
};
FaceClusters refinement_clusters(const TriMesh& surface, const Eigen::VectorXd& factor,
                                 const std::function<bool(int)>& member, double min_factor,
                                 double min_area_fraction, int max_clusters);

/// Thin parts as ROIs.  The skeleton gives no branch to a flat bump such as the bunny's paws, so
/// they stay in the body's segment and, thinner than about three elements, come out of the grid
/// without a core: the hex boundary cuts them off (bunny00 at 10,000 hexes: 54 per mille).  Here
/// each face's ray-cast shape diameter t_f is set against the element size h that a uniform mesh
/// of `target_hexes` elements has once the segmentation's ROIs are magnified (their volume
/// estimated as area x feature size / 2, a tube's); faces outside every ROI with
/// elements_across * h / t_f >= min_factor form edge-connected clusters, and each cluster of at
/// least min_area_fraction of the surface becomes a new ROI segment whose factor is that ratio
/// (area-weighted over its faces, at most max_scale).
struct ThinRoiParams {
  long long target_hexes = 10000;
  double elements_across = 3;
  double min_factor = 1.25;
  double max_scale = 2;  ///< as SegmentParams::max_scale
  /// Smaller clusters are no ROI.  At 0.002, bunny00's paws (0.54 and 0.38% of the area, pressed
  /// against the chin, so their magnification is cut back to 1.16-1.24) and fandisk's three
  /// (0.98, 0.21 and 0.21%) were taken, and bunny00's Hausdorff distance rose from 10.1 to 30.7 per
  /// mille.  At 0.02, of the six public models' parts, only the elephant's tail and a tube near
  /// (0.10, 0.04, -0.07) are taken, 8.2 and 8.1% of its area (bench/README.md, session 27).
  double min_area_fraction = 0.02;
  int max_rois = 8;
};

/// @param[in,out] seg    a segmentation (ROIs chosen); face_sdf is computed when empty
/// @param[out]    added  if not null, the number of ROIs added
/// @return error if the shape diameter fails or the labels cannot be rebuilt
Status add_thin_rois(Segmentation& seg, const ThinRoiParams& params, int* added = nullptr);

/// Elongation of a segment: area / (2 pi s_j^2), the length-to-radius ratio of a tube of radius
/// s_j with that area.
double roi_aspect(const Segment& g);

/// One colour per face: ROIs saturated, other segments pale (for a PLY a user can open).
Eigen::MatrixX3i segment_colors(const Segmentation& seg);

}  // namespace hexmag
