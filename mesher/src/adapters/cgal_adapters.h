#pragma once
// Entry points of the CGAL adapter files, declared with Eigen types only so that no CGAL header
// leaks into the rest of the code.
#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag::cgal {

/// Number of intersecting face pairs of a closed manifold triangle surface (adjacent faces that
/// share only their common edge or vertex do not count), capped at max_pairs.
/// @param[out] pairs  if not null, the face index pairs counted (at most max_pairs)
long long self_intersecting_pairs(const TriMesh& surf, long long max_pairs,
                                  std::vector<std::array<int, 2>>* pairs = nullptr);

/// Curve skeleton: node positions, edges, and for every surface vertex the node it collapsed to.
struct SkeletonGraph {
  Eigen::MatrixX3d points;                 ///< #N x 3
  std::vector<std::array<int, 2>> edges;   ///< #E node pairs
  std::vector<int> vertex_node;            ///< #V surface vertex -> node
};

/// Isotropic remeshing (CGAL PMP) to the target edge length; edges sharper than the feature
/// angle (dihedral, degrees) are detected first and kept as constraints.
/// @param level  empty, or #F of `in`: face f is remeshed to edge_length / 2^level[f].  The
///               faces of each level are remeshed as one patch, the coarsest first, each patch's
///               border kept (so the levels meet along the input's own edges).
Status isotropic_remesh(const TriMesh& in, double edge_length, double feature_angle_deg, int iterations,
                        TriMesh& out, const std::vector<int>& level = {});

/// Raw ray-cast shape diameter per face (CGAL sdf_values, no normalization): a diameter in mesh
/// units, 0 where no ray hit.
Status shape_diameter(const TriMesh& surf, Eigen::VectorXd& sdf);

/// Alpha-expansion graph cut: labels minimizing sum of label_costs[label][v] plus edge_costs[e]
/// for every edge whose ends differ.  labels holds the start and receives the result.
double alpha_expansion(const std::vector<std::pair<std::size_t, std::size_t>>& edges,
                       const std::vector<double>& edge_costs, const std::vector<std::vector<double>>& label_costs,
                       std::vector<std::size_t>& labels);

/// As-rigid-as-possible deformation (CGAL Surface_mesh_deformation): the vertices of `region`
/// move, those of `control` (a subset) go to `targets` (#control x 3), all others stay fixed.
/// @param[out] out  #V x 3 deformed positions
Status arap_deform(const TriMesh& surf, const std::vector<int>& region, const std::vector<int>& control,
                   const Eigen::MatrixX3d& targets, int iterations, double tolerance, Eigen::MatrixX3d& out);

/// Mean-curvature-flow skeleton (CGAL, Tagliasacchi et al. 2012) of a closed manifold surface.
/// With medially_centered the flow is pulled towards the Voronoi poles (CGAL's default).  CGAL
/// orders its collapses by heap address; the flow runs in a DeterministicHeap so that the result
/// depends on the input alone (before, two calls on one input in one process gave 48 and 49
/// nodes, and a command-line option could change a model's segment count).
Status mcf_skeleton(const TriMesh& surf, bool medially_centered, SkeletonGraph& skel);

}  // namespace hexmag::cgal
