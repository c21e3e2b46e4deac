#pragma once
/// @file boundary.h
/// Boundary conditions: node sets chosen by plane or box, boundary faces on a plane, Dirichlet
/// constraints, and consistent load vectors (nodal forces, surface traction, body force).
#include <Eigen/Core>
#include <array>
#include <functional>
#include <vector>

#include "hexmag/types.h"

namespace hexmag::fem {

/// Nodes with |x[axis] - value| <= tol.  axis 0, 1, 2.
std::vector<int> nodes_on_plane(const HexMesh& mesh, int axis, double value, double tol);
/// Nodes inside the closed box [lo, hi].
std::vector<int> nodes_in_box(const HexMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
/// Boundary faces (4 nodes, outward) whose nodes all lie on the plane.
std::vector<std::array<int, 4>> boundary_faces_on_plane(const HexMesh& mesh, int axis, double value, double tol);
/// Every boundary face, outward.
std::vector<std::array<int, 4>> boundary_faces(const HexMesh& mesh);

/// Prescribed displacements: dof 3v + i gets value.
struct Dirichlet {
  std::vector<int> dofs;
  std::vector<double> values;
  /// Fix the given components (mask bit i for component i) of the nodes to the value.
  void fix(const std::vector<int>& nodes, int component_mask = 7, double value = 0.0);
};

/// Area of a set of boundary faces (2x2 Gauss on the bilinear patch).
double faces_area(const HexMesh& mesh, const std::vector<std::array<int, 4>>& faces);

/// Consistent load of a uniform traction t on the faces: f_a += int N_a t dA.
/// @param[in,out] f  3#V load vector
void add_traction(const HexMesh& mesh, const std::vector<std::array<int, 4>>& faces,
                  const Eigen::Vector3d& t, int quadrature, Eigen::VectorXd& f);

/// Consistent load of a body force b(x) per unit volume: f_a += int N_a b dV.
void add_body_force(const HexMesh& mesh, const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& b,
                    int quadrature, Eigen::VectorXd& f);

}  // namespace hexmag::fem
