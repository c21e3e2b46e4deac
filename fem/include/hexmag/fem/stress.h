#pragma once
/// @file stress.h
/// Stresses from a displacement field: at any reference point of an element, and recovered at
/// the nodes by averaging the element-corner values of the elements around each node.
#include <Eigen/Core>

#include "hexmag/fem/material.h"
#include "hexmag/types.h"

namespace hexmag::fem {

using Stress = Eigen::Matrix<double, 6, 1>;  ///< Voigt order xx, yy, zz, yz, xz, xy

/// Cauchy stress of element h at reference point xi (linear elasticity).
Stress element_stress(const HexMesh& mesh, const Material& m, const Eigen::VectorXd& u, int h,
                      const Eigen::Vector3d& xi);

/// Nodal stresses: the mean over incident elements of each element's stress at that corner.
/// @return #V x 6 (Voigt)
Eigen::MatrixXd nodal_stress(const HexMesh& mesh, const Material& m, const Eigen::VectorXd& u);

/// von Mises equivalent stress of each row of a #N x 6 Voigt stress matrix.
Eigen::VectorXd von_mises(const Eigen::MatrixXd& stress);

}  // namespace hexmag::fem
