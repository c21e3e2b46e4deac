#pragma once
/// @file sizing.h
/// From element errors to a magnification field.  For Q1 the element error behaves like
/// eta_e^2 ~ c_e h^5 (an energy error density ~ h^2 times the volume h^3), so equidistribution
/// (every element of the next mesh with the same error) asks for sizes
///   h_new ~ (eta_e^2 / (V_e h_e^2))^(-1/5),
/// which, relative to the uniform size of the magnified volume, is the magnification factor
/// s = h_uniform / h_new >= 1.  The hex budget fixes h_uniform; the field is right up to a
/// constant, chosen to minimize the predicted error of the next mesh of the same hex count (the
/// magnified volume, and so h_uniform, grows with the factors).
#include <Eigen/Core>

#include "hexmag/types.h"

namespace hexmag::adapt {

struct SizingParams {
  double max_scale = 3.0;  ///< largest factor (the deformation cannot hold much more)
  double gradation = 1.3;  ///< largest ratio between the factors of face-adjacent tets
  int smoothing = 3;       ///< Jacobi smoothing sweeps of the tet field (before the gradation bound)
};

/// Factor per hex, >= 1 and <= max_scale.
/// @param[in] eta  #H element errors
Eigen::VectorXd hex_scale_field(const HexMesh& mesh, const Eigen::VectorXd& eta, const SizingParams& params);

/// The factor of each tet of `tets`: that of the hex holding its centroid (the nearest hex if
/// none does), smoothed over face-adjacent tets and limited to the gradation.
Eigen::VectorXd tet_scale_field(const TetMesh& tets, const HexMesh& mesh, const Eigen::VectorXd& hex_scale,
                                const SizingParams& params);

/// The 6 tets of each hex (for locating points in a hex mesh): tet 6e + k belongs to hex e.
TetMesh hex_to_tets(const HexMesh& mesh);

}  // namespace hexmag::adapt
