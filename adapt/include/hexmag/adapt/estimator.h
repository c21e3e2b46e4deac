#pragma once
/// @file estimator.h
/// Zienkiewicz-Zhu error estimator for Q1 linear elasticity (Zienkiewicz & Zhu 1987): the
/// recovered stress sigma* is the nodal average of the element stresses (fem::nodal_stress),
/// interpolated by the shape functions; the element error is the energy norm of sigma* - sigma_h,
///   eta_e^2 = int_e (sigma* - sigma_h) : C^-1 : (sigma* - sigma_h) dV,
/// and the global relative error eta / sqrt(||u_h||_E^2 + eta^2), ||u_h||_E^2 = u^T K u.
/// A field whose stress is constant (a linear displacement) has sigma* = sigma_h: eta = 0.
#include <Eigen/Core>

#include "hexmag/fem/material.h"
#include "hexmag/types.h"

namespace hexmag::adapt {

struct ErrorEstimate {
  Eigen::VectorXd eta;             ///< #H element errors (energy norm)
  double eta_total = 0;            ///< sqrt(sum eta_e^2)
  double energy_norm = 0;          ///< ||u_h||_E = sqrt(int sigma_h : C^-1 : sigma_h)
  double relative = 0;             ///< eta / sqrt(||u_h||_E^2 + eta^2)
  Eigen::MatrixXd recovered;       ///< #V x 6 recovered nodal stress (Voigt xx yy zz yz xz xy)
};

/// @param[in] mesh        positively oriented hexes
/// @param[in] u           3#V displacements, node-major
/// @param[in] quadrature  Gauss points per direction for the element integrals
ErrorEstimate zz_estimate(const HexMesh& mesh, const fem::Material& m, const Eigen::VectorXd& u, int quadrature = 3);

/// Energy density sigma : C^-1 : sigma of a Voigt stress (isotropic compliance).
double complementary_energy_density(const Eigen::Matrix<double, 6, 1>& sigma, const fem::Material& m);

}  // namespace hexmag::adapt
