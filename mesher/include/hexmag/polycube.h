#pragma once
/// @file polycube.h
/// Polycube labelling (issue 8, step 1; Gregson et al. 2011, Livesu et al. 2013 "PolyCut"):
/// every triangle of a closed surface gets one of the six directions +X, -X, +Y, -Y, +Z, -Z of
/// a frame, first the one nearest its normal, then by a graph cut (alpha expansion) trading the
/// normals' fidelity against short chart boundaries.  A chart is an edge-connected set of
/// triangles of one label; it becomes one face of the polycube.  A labelling can be a polycube
/// only if no chart touches a chart of the opposite label, every corner (a vertex where three
/// or more charts meet) joins exactly three charts of three different axes, and every chart has
/// at least four corners; the labelling checks this and repairs what it can by relabelling the
/// offending charts, greedily first and, where that fails, by a search (search_rounds).
#include <string>
#include <vector>

#include "hexmag/status.h"
#include "hexmag/types.h"
#include "hexmag/untangle.h"

namespace hexmag {

/// Labels 0..5: +X, -X, +Y, -Y, +Z, -Z; label l runs along axis l / 2, positive when l is even.
inline int opposite_label(int l) { return l ^ 1; }

/// The unit direction of label l in `frame` (its columns are the X, Y, Z axes).
Eigen::Vector3d label_direction(const Eigen::Matrix3d& frame, int l);

/// The label whose direction in `frame` lies nearest n (the first of equals).
int nearest_label(const Eigen::Matrix3d& frame, const Eigen::Vector3d& n);

struct PolycubeLabelParams {
  /// Cost of a chart boundary per mean edge length, against the normal misfit 1 - n.d per mean
  /// triangle area: larger values give fewer, more compact charts.
  double compactness = 1.0;
  double min_chart_area = 0.002;  ///< charts under this fraction of the surface area are merged
  int max_repair_rounds = 30;
  /// Rounds of the search that runs when the greedy repair fails (0: none).  It starts from the
  /// graph cut's labelling again.  Each round relabels one of the smallest offending charts to a
  /// neighbour's label or to the label its normals fit best, taking the relabelling of least
  /// problem_score plus search_misfit_weight times the labels' misfit (area-weighted 1 - n.d
  /// added, as a fraction of the surface).  It takes it even when that is worse, but never a
  /// labelling already seen, and keeps the best one it meets.
  int search_rounds = 40;
  double search_misfit_weight = 4.0;
};

struct PolycubeLabeling {
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
  Eigen::VectorXi label;          ///< #F labels 0..5
  Eigen::VectorXi chart;          ///< #F chart of each triangle
  std::vector<int> chart_label;   ///< label of each chart
  std::vector<double> chart_area;
  std::vector<int> corners;       ///< surface vertices where three or more charts meet
  // what keeps the labelling from being a polycube (0 when valid)
  long long opposite_adjacent = 0;  ///< chart pairs of opposite labels that share an edge
  long long bad_corners = 0;        ///< corners of more than three charts, or of two on one axis
  long long few_corner_charts = 0;  ///< charts with fewer than four corners
  long long small_charts = 0;       ///< charts under min_chart_area
  std::vector<char> chart_beside_opposite;  ///< per chart: it shares an edge with its opposite
  /// per chart: too small, beside its opposite, at a bad corner or with fewer than four corners
  std::vector<char> chart_offends;
  int repairs = 0;                  ///< charts relabelled by the repair
  long long teeth = 0;              ///< triangles relabelled as teeth (two neighbours in one other label)
  bool valid() const { return opposite_adjacent == 0 && bad_corners == 0 && few_corner_charts == 0 && small_charts == 0; }
  /// What is wrong, e.g. "2 charts next to their opposite, 1 corner of 4 charts" ("" when valid).
  std::string problems() const;
};

/// One RGB colour per triangle by its label 0..5 (+X red, -X dark red, +Y green, -Y dark green, +Z
/// blue, -Z dark blue), for writing a labelling or a polycube to look at.
Eigen::MatrixX3i polycube_label_colours(const Eigen::VectorXi& label);

/// The principal axes of the volume a closed, outward surface encloses (its second moments, by
/// the divergence theorem), largest spread first, as the columns of a rotation.
Eigen::Matrix3d volume_principal_axes(const TriMesh& surface);

/// How far a labelling is from a polycube: 3 per pair of opposite neighbours, 2 per bad corner,
/// 1 per chart with fewer than four corners or too small (0 when valid).
double problem_score(const PolycubeLabeling& lab);

/// Charts, corners and the validity counts of `lab.label` on `surface`.
void polycube_charts(const TriMesh& surface, double min_chart_area, PolycubeLabeling& lab);

/// Label the surface in `frame`, check the labelling and repair it.
/// @return error if the surface is empty or the labelling is still not a polycube after the
///         repair rounds (the message says what is left); `out` holds the last labelling
Status label_polycube(const TriMesh& surface, const Eigen::Matrix3d& frame, const PolycubeLabelParams& params,
                      PolycubeLabeling& out, StageStats* stats = nullptr);

/// Deformation of a tet mesh into its polycube (issue 8, step 2): rounds in which every chart's
/// vertices are pulled towards the plane through their mean coordinate along the chart's axis,
/// by a pull that grows each round, against the foldover-free energy of the tets relative to
/// their original shape (untangle.h; it starts untangled, and its barrier keeps it so); then the
/// exact step: the planes at their vertices' mean coordinates, in the order the flattened
/// surface has round each chart, and snap_to_polycube.  Every surface triangle also enters the
/// energy as a prism towards its label's direction, whose barrier keeps it from turning away.
/// (Gregson et al. 2011's rotation rounds with Poisson solves, tried first, folded thousands of
/// tets where a chart lies far from its label: bunny00 9,694 inverted against 739, the remeshed
/// sphere with cylinder 9,120 against 0.)
/// First the chords are split (surface edges inside a chart between two of its boundary
/// vertices), then the interior edges and triangles whose corners all lie on the surface.
struct PolycubeDeformParams {
  int rounds = 14;             ///< pulls of weight flatten_weight * growth^round
  double flatten_weight = 1.0;  ///< per surface vertex, relative to the shape energy of the volume
  double growth = 2.5;
  UntangleOptions flatten = shape_options(0.5, 3, 100);  ///< each round's minimization
  UntangleOptions untangle = [] {
    UntangleOptions o = shape_options(0.5, 20, 300);
    o.max_eps = 0.3;
    return o;
  }();  ///< the exact step's and the quantization's
  /// Weight of the prisms over the surface triangles towards their labels, relative to the
  /// tets at the surface (0: none): their barrier keeps triangles from turning away.
  double orient_weight = 1.0;
};

struct PolycubeMap {
  /// The volume the map starts from: the tets given, with the flat ones split (their new
  /// vertices appended); polycube has its connectivity.
  TetMesh volume;
  TetMesh polycube;                  ///< the tets deformed into the polycube, in the frame's coordinates
  /// The surface of `volume`: the triangles given with the chords split, and each one's chart
  /// and label.
  Eigen::MatrixX3i faces;
  Eigen::VectorXi face_chart, face_label;
  long long chords = 0;              ///< surface edges split inside a chart between two of its boundary vertices
  long long split_tets = 0;          ///< interior edges and triangles split for joining surface vertices
  std::vector<double> chart_offset;  ///< per chart: the coordinate of its plane along its axis
  /// The planes: charts on one axis that share a vertex share a plane.  plane_of(v, k) is the
  /// plane vertex v's coordinate k lies on (-1: none); a corner has all three.
  Eigen::MatrixX3i plane_of;
  std::vector<int> plane_axis;        ///< per plane: 0, 1, 2
  std::vector<double> plane_offset;   ///< per plane: its coordinate along its axis
  std::vector<int> chart_plane;       ///< per chart: its plane
  /// Pairs of planes on one axis whose mean coordinates were too close, or the wrong way
  /// round, for the order the flattened volume has between them, and were moved apart.
  long long reordered_planes = 0;
  long long inverted_tets = 0;
  double plane_error = 0;            ///< largest distance of a chart's vertex from its plane
  double misfit_deg = 0;             ///< largest angle of a triangle to its label after the rounds
  /// Triangles labelled more than 90 degrees from their normals (before the rounds), and those
  /// whose normal still points away from their label's direction after the rounds.
  long long turned_labels = 0;
  long long turned_triangles = 0;
};

/// The polycube's surface (pm.faces on the vertices they use, in their order), to write.
TriMesh polycube_surface(const PolycubeMap& pm);

/// The polycube's exact shape for the given plane offsets (the deformation's last step, and the
/// quantization's): every vertex's tied coordinates to their planes' offsets, the vertices of
/// each polycube edge spaced along it from corner to corner by their arc lengths in
/// `reference`, each chart's inside untangled in its plane with its boundary held (its
/// triangles as prisms towards its label), then the volume's inside with the surface held.
/// When that leaves no tet inverted, the whole volume is untangled once more with its surface
/// sliding in the planes, kept if it stays so.  Otherwise the whole volume is untangled again
/// from the snap with its surface sliding, and the better of the two kept.
/// @param[in]     pm          the map's volume, faces, labels and planes
/// @param[in]     reference   the volume's positions in the frame's coordinates, the shapes to keep
/// @param[in]     hold_planes the planes keep their offsets in that second try (else they move)
/// @param[in,out] X          positions to start from (the flattened volume); the polycube's
/// @param[out]    iterations nullptr, or the L-BFGS iterations used
/// @return the tets left inverted
long long snap_to_polycube(const PolycubeMap& pm, const Eigen::MatrixX3d& reference, const std::vector<double>& plane_offset,
                           const UntangleOptions& options, bool hold_planes, Eigen::MatrixX3d& X,
                           long long* iterations = nullptr);

/// @param[in] tets              the volume (its first surface_vertices vertices are the surface's)
/// @param[in] surface_faces     its boundary triangles, labelled by `lab`
/// @param[in] start             nullptr, or positions of tets' vertices to start from (no tet
///                              inverted; e.g. align_to_axes's); the shapes kept are tets.V's
/// @return error if a tet stays inverted (the map is then no map) or the labelling is no polycube
Status deform_to_polycube(const TetMesh& tets, const Eigen::MatrixX3i& surface_faces, const PolycubeLabeling& lab,
                          const PolycubeDeformParams& params, PolycubeMap& out, StageStats* stats = nullptr,
                          const Eigen::MatrixX3d* start = nullptr);

/// Rounds that turn a volume towards the frame's axes before it is labelled (after Gregson et
/// al. 2011's rotations of the normals to their nearest axes, and Huang et al. 2014's
/// l1-polycube): each surface triangle is a prism towards the axis nearest its present normal,
/// averaged with its neighbours', by a pull that grows round by round against the
/// foldover-free shape energy of the tets relative to their original shape (untangle.h; its
/// barrier keeps every tet positive), and the directions are chosen again each round.  The
/// energy is blind to rotations, so a part lying across the axes (the magnified bunny's ears)
/// can turn as a whole, and the labelling then sees normals near their labels.  Experimental:
/// valleys close into folds, whose sides the labelling makes opposite neighbours, and of the
/// public models only the unmagnified bunny00 gains, at 6 rounds (bench/README.md, session 16).
struct PolycubeAlignParams {
  int rounds = 0;              ///< 0: no alignment
  double weight = 1.0;         ///< the first round's pull, relative to the tets at the surface
  double growth = 1.5;         ///< per round
  int smoothing = 3;           ///< passes averaging each triangle's normal with its edge neighbours' (within 60 degrees)
  UntangleOptions options = shape_options(0.5, 3, 100);  ///< each round's minimization
};

/// @param[in]  tets  the volume, none inverted
/// @param[in]  F     its boundary triangles, outward
/// @param[out] V     the aligned positions of tets' vertices (tets.V when it fails)
/// @return error if the options are absurd or a tet is inverted
Status align_to_axes(const TetMesh& tets, const Eigen::MatrixX3i& F, const Eigen::Matrix3d& frame,
                     const PolycubeAlignParams& params, Eigen::MatrixX3d& V, StageStats* stats = nullptr);

}  // namespace hexmag
