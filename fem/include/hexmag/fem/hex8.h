#pragma once
/// @file hex8.h
/// The trilinear (Q1) hexahedron in VTK node order (see types.h): shape functions on the
/// reference cube [-1, 1]^3, and element stiffness and consistent mass for isotropic elasticity.
/// Degrees of freedom are ordered node-major: dof 3a + i is component i of node a.
#include <Eigen/Core>
#include <vector>

#include "hexmag/fem/gauss.h"
#include "hexmag/fem/material.h"

namespace hexmag::fem {

/// Reference coordinates of the 8 corners (+-1), VTK order.
extern const double kHex8Corners[8][3];

/// Shape functions at xi: 8 values summing to 1.
Eigen::Matrix<double, 8, 1> hex8_shape(const Eigen::Vector3d& xi);
/// Derivatives dN_a / dxi_k at xi: 8 x 3.
Eigen::Matrix<double, 8, 3> hex8_shape_gradient(const Eigen::Vector3d& xi);

/// Tensor-product rule on the reference cube with shape values and gradients tabulated.
struct Hex8Quadrature {
  std::vector<double> weights;                         ///< n^3
  std::vector<Eigen::Matrix<double, 8, 1>> N;          ///< n^3 shape-value columns
  std::vector<Eigen::Matrix<double, 8, 3>> dN;         ///< n^3 reference gradients
  std::vector<Eigen::Vector3d> xi;                     ///< n^3 points
};
/// n points per direction (n^3 in all), 1 <= n <= 64.
Hex8Quadrature hex8_quadrature(int n);

using ElementMatrix = Eigen::Matrix<double, 24, 24>;
using Corners = Eigen::Matrix<double, 8, 3>;

/// Element stiffness K_e = sum_q w_q det J_q B_q^T D B_q.
/// @param[in]  X  8 x 3 corner positions, VTK order, positive orientation
/// @param[out] K  24 x 24, symmetric
/// @return false if det J <= 0 at a quadrature point (inverted or degenerate element)
bool hex8_stiffness(const Corners& X, const Material& m, const Hex8Quadrature& q, ElementMatrix& K);

/// Stiffness and (if M is given) consistent mass in one pass over the quadrature points.
bool hex8_matrices(const Corners& X, const Material& m, const Hex8Quadrature& q, ElementMatrix& K,
                   ElementMatrix* M);

/// Consistent mass M_e = rho sum_q w_q det J_q N_q N_q^T (x I_3).
bool hex8_mass(const Corners& X, const Material& m, const Hex8Quadrature& q, ElementMatrix& M);

/// Jacobian determinants at the 8 corners (the mapping's orientation test): all > 0 for a valid
/// element, all < 0 for one listed with the opposite handedness, mixed signs for a tangled one.
Eigen::Matrix<double, 8, 1> hex8_corner_jacobians(const Corners& X);

}  // namespace hexmag::fem
