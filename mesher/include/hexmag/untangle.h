#pragma once
/// @file untangle.h
/// Untangling and shape optimization of a volume mesh with fixed connectivity (Garanzha,
/// Kaporin, Kudryavtseva, Protais, Ray, Sokolov 2021, "Foldover-free maps in 50 lines of code"):
/// every element corner has a Jacobian J relative to a reference shape; the energy
///   sum_c w_c [ (1 - theta) tr(J^T J) / chi(det J, eps)^(2/3) + theta (det^2 J + 1) / chi(det J, eps) ],
///   chi(D, eps) = (D + sqrt(eps^2 + D^2)) / 2,
/// is finite for inverted corners while eps > 0; minimizing it by L-BFGS while eps shrinks
/// drives every det J positive, then improves the shapes (the first term is the Winslow/
/// conformal distortion, scale-free; the second keeps volumes).
#include <limits>
#include <vector>

#include "hexmag/types.h"

namespace hexmag {

/// Mesh elements as corners.  Corner c is the tet corners.row(c) = (v0, v1, v2, v3); its
/// Jacobian is J = [x1 - x0, x2 - x0, x3 - x0] * inverse_reference[c].
struct CornerMesh {
  Eigen::MatrixX4i corners;                       ///< #C x 4 vertex indices
  std::vector<Eigen::Matrix3d> inverse_reference;  ///< #C inverse reference edge matrices
  Eigen::VectorXd weight;                          ///< #C weights (reference volumes)
  Eigen::VectorXi element;                         ///< #C element of each corner (-1: a prism)
  /// Empty, or #C x 3: a corner whose last vertex is -1 takes this row as its third edge, so
  /// that its det is that of a prism over the triangle (v0, v1, v2): positive while the
  /// triangle faces the row's side (the polycube's charts, polycube.h).
  Eigen::MatrixX3d fixed_edge;
  /// Empty, or #C: inverse_reference[c] is scale[c] times the identity (hex corners, whose
  /// reference is a cube), so J = scale * E and the energy skips two 3x3 products a corner.
  Eigen::VectorXd scale;
};

/// Append one prism corner per triangle of F to `cm`: edges v1 - v0, v2 - v0 and the fixed
/// direction[f] * depth, its reference the triangle in `reference` with its unit normal * depth,
/// weighted by the triangle's area * depth * weight (a triangle of zero area gets none: its
/// reference has no inverse).  Its det is positive while the triangle's normal points to
/// direction[f]'s side, and its energy least when the triangle lies across direction[f] with its
/// reference shape.
/// @param[in] F          #F x 3 triangles, outward
/// @param[in] direction  #F x 3 unit vectors
void add_prism_corners(const Eigen::MatrixX3d& reference, const Eigen::MatrixX3i& F, const Eigen::MatrixX3d& direction,
                       double depth, double weight, CornerMesh& cm);

/// One corner per tet, the reference being the tet itself in `reference`: J is the deformation
/// gradient of the map from reference to the positions being optimized.
CornerMesh tet_corners(const TetMesh& reference);

/// Eight corners per hex (VTK order; each corner with its three edges in the x, y, z order of
/// the element), the reference a cube of edge h: J = edge matrix / h.
/// @param[in] h  #H target edge lengths (one per hex)
CornerMesh hex_corners(const HexMesh& mesh, const Eigen::VectorXd& h);

/// Determinant of each corner's Jacobian at positions V.  @return #C values
Eigen::VectorXd corner_determinants(const CornerMesh& cm, const Eigen::MatrixX3d& V);

struct UntangleOptions {
  double theta = 1.0 / 128;  ///< weight of the volume term
  int max_outer = 40;        ///< eps updates
  /// Give up after this many eps updates without fewer inverted corners (a boundary held fixed
  /// can make untangling impossible; measured on bunny00 with the ear at 3.75x: 13 tets stayed
  /// inverted through 40 updates, 3.5 s).
  int max_stalled = 5;
  int max_inner = 200;       ///< L-BFGS iterations per eps
  int memory = 8;            ///< L-BFGS history
  /// Stop as soon as every det J > 0 (untangling only); otherwise go on while the energy falls
  /// by more than 1e-4 relative per outer iteration (shape optimization too).
  bool stop_when_untangled = true;
  /// Cap on the first eps.  Garanzha et al. start it at 0.2 |most negative det|; where one sliver
  /// is far inverted that makes the barrier so soft that the volume term (det^2 + 1) / chi is
  /// least near det 0 and every tet shrinks.
  double max_eps = std::numeric_limits<double>::infinity();
};

/// Options that go on improving the shapes after untangling, with the volume weight theta and
/// caps of max_outer eps updates of max_inner L-BFGS iterations each.
inline UntangleOptions shape_options(double theta, int max_outer, int max_inner) {
  UntangleOptions o;
  o.theta = theta;
  o.stop_when_untangled = false;
  o.max_outer = max_outer;
  o.max_inner = max_inner;
  return o;
}

struct UntangleReport {
  long long inverted_before = 0, inverted_after = 0;  ///< corners with det J <= 0
  double min_det_before = 0, min_det_after = 0;
  int outer = 0;
  long long inner = 0;  ///< L-BFGS iterations in all
};

/// Vertices that may only move in a plane (n1: its normal) or along a line (n1 and n2: two
/// orthogonal normals of the line); zero rows leave a direction free.  Coordinates may also be
/// tied into groups that move as one.
struct Slide {
  Eigen::MatrixX3d n1, n2;  ///< #V x 3 unit vectors (or zero), or empty
  /// Empty, or #V x 3 group ids: coordinate k of vertex v belongs to group tie(v, k) (-1: none),
  /// and the coordinates of a group move together, so those that start equal stay equal (the
  /// faces of a polycube, each in its plane x_k = d).  A group with a locked vertex stays put.
  Eigen::MatrixX3i tie;
};

/// An optional fitting term added to the energy: sum_v weight[v] |x_v - target.row(v)|^2 (a
/// penalty pulling chosen vertices towards target positions, e.g. a surface to fit).
struct Anchors {
  Eigen::MatrixX3d target;  ///< #V x 3
  Eigen::VectorXd weight;   ///< #V, 0 for vertices not anchored
};

/// Minimize the energy over the positions of the vertices not locked.
/// @param[in]     locked  #V flags (1: the vertex does not move); empty: none locked
/// @param[in,out] V       #V x 3 positions
/// @param[in]     slide   nullptr, or the directions each vertex may not move along
/// @param[in]     anchors nullptr, or the fitting term
UntangleReport untangle(const CornerMesh& cm, const std::vector<char>& locked, const UntangleOptions& options,
                        Eigen::MatrixX3d& V, const Slide* slide = nullptr, const Anchors* anchors = nullptr);

}  // namespace hexmag
