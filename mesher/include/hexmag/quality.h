#pragma once
/// @file quality.h
/// The hex-mesh quality report: scaled Jacobian, singularities, base complex, Hausdorff distance,
/// sizes.  These are the paper's Table 1 columns (Xu et al. 2017) and HexaLab's vocabulary.
#include <array>
#include <map>
#include <vector>

#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag {

/// The 8 x 3 corner positions of hex h of `mesh`, in VTK order.
Eigen::Matrix<double, 8, 3> hex_points(const HexMesh& mesh, Eigen::Index h);

/// Scaled Jacobian of one hexahedron, Verdict's v_hex_scaled_jacobian (SAND2007-2853, 6.9): the
/// smallest of the 9 determinants of normalized edge triples, one at each corner (the three edges
/// leaving it in right-handed order) and one of the three principal axes at the centre.  1 for a
/// cube, <= 0 for an inverted or degenerate element; a corner with a zero-length edge counts 0.
/// @param[in] X  8 x 3 corner positions in VTK order
double hex_scaled_jacobian(const Eigen::Matrix<double, 8, 3>& X);

/// The smallest of the determinants hex_scaled_jacobian takes whose bit is set in `which` (bit c
/// for corner c, bit 8 for the centre; max double when none is): moving one vertex changes only
/// those of its corner, its three neighbours and the centre, so a search moving it can keep the
/// other four.  hex_scaled_jacobian(X) is hex_scaled_jacobian_of(X, 0x1ff).
double hex_scaled_jacobian_of(const Eigen::Matrix<double, 8, 3>& X, unsigned which);

/// The bits of hex_scaled_jacobian_of that hold the determinants moving the hex's vertex at local
/// index k changes.
unsigned hex_determinants_moved_by(int k);

/// Volume of a trilinear hexahedron (det J by the 2x2x2 Gauss rule, exact).
/// @param[in] X  8 x 3 corner positions in VTK order
double hex_volume(const Eigen::Matrix<double, 8, 3>& X);

/// Per-element scaled Jacobian.  @return #H values
Eigen::VectorXd scaled_jacobian(const HexMesh& mesh);

struct QualityParams {
  int histogram_bins = 10;            ///< bins of the scaled-Jacobian histogram over [-1, 1]
  double hausdorff_spacing_rel = 2e-3;  ///< sample spacing / reference bbox diagonal
};

struct QualityReport {
  long long hex_count = 0, vertex_count = 0;
  double min_scaled_jacobian = 0, avg_scaled_jacobian = 0;
  long long inverted_count = 0;           ///< elements with scaled Jacobian <= 0
  long long worst_hex = 0;                ///< the hex of least scaled Jacobian (the first of equals)
  Eigen::Vector3d worst_hex_at = Eigen::Vector3d::Zero();  ///< its centre (mean of its corners)
  std::vector<long long> sj_histogram;    ///< counts over histogram_bins equal bins of [-1, 1]
  long long singular_edges_interior = 0;  ///< interior edges of valence != 4
  /// boundary edges of valence != 2.  As in HexaLab and the literature this counts feature edges
  /// too: a structured box has its 12 box edges (valence 1) here.  The dihedral angle is no
  /// guide on organic meshes, whose regular boundary edges spread over 100-260 degrees.
  long long singular_edges_boundary = 0;
  std::map<int, long long> interior_valence;  ///< valence -> count, singular interior edges
  std::map<int, long long> boundary_valence;  ///< valence -> count, singular boundary edges
  long long singular_curves = 0;      ///< maximal non-branching chains of equal-valence singular edges
  /// hex groups bounded by the boundary and by the separatrix sheets traced from every singular
  /// edge across regular edges (Gao et al. 2015, the paper's #Com)
  long long base_complex_components = 0;
  long long nonmanifold_faces = 0;        ///< faces shared by more than 2 hexes (broken mesh)
  double volume = 0;                      ///< sum of element volumes (2x2x2 Gauss rule)
  /// With a reference: the volume it encloses, and volume over that.  Under 1 where parts of
  /// the input are missing (`hexmag mesh` at 10,000 hexes: bunny00 0.988 through the polycube,
  /// the knot 0.980, the elephant 0.922, whose tail is missing); over 1 would mean hexes over
  /// one another or a mesh outside the input.
  double reference_volume = 0, volume_ratio = 0;
  /// Handles of the hex boundary, and with a reference of the reference (surface_genus; -1: not
  /// a closed surface).  Fewer on the boundary: handles thinner than the elements were closed or
  /// cut (`hexmag mesh` at 10,000 hexes: the elephant's 3 handles, trunk and tusks, all lost; the
  /// knot keeps its 1).
  long long boundary_genus = -1, reference_genus = -1;
  double edge_min = 0, edge_avg = 0, edge_max = 0;
  double bbox_diag = 0;
  bool has_hausdorff = false;
  double hausdorff_permille = 0;       ///< max of both directions, per mille of reference diag
  double hausdorff_mesh_to_ref = 0;    ///< per mille
  double hausdorff_ref_to_mesh = 0;    ///< per mille
  Eigen::Vector3d hausdorff_mesh_to_ref_at = Eigen::Vector3d::Zero();  ///< boundary sample farthest from the reference
  Eigen::Vector3d hausdorff_ref_to_mesh_at = Eigen::Vector3d::Zero();  ///< reference sample farthest from the boundary
  /// #H with a reference (empty without): per mille of its diagonal, the distance from it of the
  /// farthest sample on the hex's boundary faces (0 for a hex with none), the mesh -> reference
  /// direction hex by hex, to show where the boundary misses the surface
  Eigen::VectorXd surface_distance;
  long long hexes_off_surface = 0;  ///< hexes whose surface_distance is over 3 per mille (issue 5's bound)
};

/// Measure a hex mesh.
/// @param[in] mesh       #V x 3, #H x 8 (VTK order)
/// @param[in] reference  nullptr, or the surface the mesh should fit (for the Hausdorff distance)
/// @return error if the mesh is empty or has an index out of range
Status quality_report(const HexMesh& mesh, const TriMesh* reference, const QualityParams& params,
                      QualityReport& report);

/// Two-sided Hausdorff distance between triangle surfaces, by sampling each at the given spacing
/// (vertices, edges and interior points) and querying the other exactly (AABB tree).
/// @param[out] where  nullptr, or the sample of a farthest from b and the sample of b farthest from a
/// @param[out] a_far  nullptr, or #F of a: the distance from b of each triangle's farthest sample
/// @return {a -> b, b -> a} in absolute units
std::pair<double, double> hausdorff_distance(const TriMesh& a, const TriMesh& b, double spacing,
                                             std::array<Eigen::Vector3d, 2>* where = nullptr,
                                             std::vector<double>* a_far = nullptr);

/// Boundary of a hex mesh as triangles: each boundary quad becomes 4 triangles around its centre,
/// which follows the bilinear face more closely than either diagonal split and does not depend
/// on a choice of diagonal.
/// @return (#V + #Q) x 3 (the mesh's vertices, then one centre per boundary quad), 4 #Q x 3
///         triangles, outward
TriMesh hex_boundary_surface(const HexMesh& mesh);

/// With a reference whose genus the hex boundary does not have: what changed, as a warning
/// ("the hex boundary has genus 0, the input 3: 3 handles ... closed or cut"); else empty.
std::string genus_change(const QualityReport& r);

/// The report as an aligned text table, one figure a line.
std::string format_quality_table(const QualityReport& r);

}  // namespace hexmag
