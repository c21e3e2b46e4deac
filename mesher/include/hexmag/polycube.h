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
/// offending charts.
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

struct PolycubeLabelParams {
  /// Cost of a chart boundary per mean edge length, against the normal misfit 1 - n.d per mean
  /// triangle area: larger values give fewer, more compact charts.
  double compactness = 1.0;
  double min_chart_area = 0.002;  ///< charts under this fraction of the surface area are merged
  int max_repair_rounds = 30;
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
  bool valid() const { return opposite_adjacent == 0 && bad_corners == 0 && few_corner_charts == 0 && small_charts == 0; }
  /// What is wrong, e.g. "2 charts next to their opposite, 1 corner of 4 charts" ("" when valid).
  std::string problems() const;
};

/// The principal axes of the volume a closed, outward surface encloses (its second moments, by
/// the divergence theorem), largest spread first, as the columns of a rotation.
Eigen::Matrix3d volume_principal_axes(const TriMesh& surface);

/// Charts, corners and the validity counts of `lab.label` on `surface`.
void polycube_charts(const TriMesh& surface, double min_chart_area, PolycubeLabeling& lab);

/// Label the surface in `frame`, check the labelling and repair it.
/// @return error if the surface is empty or the labelling is still not a polycube after the
///         repair rounds (the message says what is left); `out` holds the last labelling
Status label_polycube(const TriMesh& surface, const Eigen::Matrix3d& frame, const PolycubeLabelParams& params,
                      PolycubeLabeling& out, StageStats* stats = nullptr);

/// Deformation of a tet mesh into its polycube (issue 8, step 2; Gregson et al. 2011): rounds in
/// which every boundary triangle's normal is turned to its label's direction, the rotations
/// spread into the volume and the positions follow by a Poisson solve (each tet's deformation
/// gradient as near its rotation as the mesh allows); then the exact step: every chart's vertices
/// get one coordinate along its axis, tied so that they move as one, and the foldover-free energy
/// against the original tets removes the inversions and distortion the snap caused.
struct PolycubeDeformParams {
  int rounds = 20;     ///< rotation rounds
  int smoothing = 30;  ///< Gauss-Seidel sweeps spreading the boundary tets' rotations inwards
  double step = 1.0;   ///< fraction of the turn taken per round
  UntangleOptions untangle = shape_options(0.5, 20, 300);
};

struct PolycubeMap {
  TetMesh polycube;                  ///< the tets deformed into the polycube, in the frame's coordinates
  std::vector<double> chart_offset;  ///< per chart: the coordinate of its plane along its axis
  long long inverted_tets = 0;
  double plane_error = 0;            ///< largest distance of a chart's vertex from its plane
  double misfit_deg = 0;             ///< largest angle of a triangle to its label after the rounds
};

/// @param[in] tets              the volume (its first surface_vertices vertices are the surface's)
/// @param[in] surface_faces     its boundary triangles, labelled by `lab`
/// @return error if a tet stays inverted (the map is then no map) or the labelling is no polycube
Status deform_to_polycube(const TetMesh& tets, const Eigen::MatrixX3i& surface_faces, const PolycubeLabeling& lab,
                          const PolycubeDeformParams& params, PolycubeMap& out, StageStats* stats = nullptr);

}  // namespace hexmag
