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
#include <vector>

#include "hexmag/segment.h"
#include "hexmag/status.h"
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

/// Raise every factor of a tet field to at least each face-adjacent tet's / gradation.
/// @param[in] neighbors  tet_neighbors(tets), or nullptr to compute them
void grade_tet_field(const TetMesh& tets, double gradation, Eigen::VectorXd& s,
                     const std::vector<std::vector<int>>* neighbors = nullptr);

/// The 6 tets of each hex (for locating points in a hex mesh): tet 6e + k belongs to hex e.
TetMesh hex_to_tets(const HexMesh& mesh);

/// Route (a) of the loop, the paper's: the working-surface faces whose tet asks for a factor of
/// at least min_factor, grouped into edge-connected clusters, become ROI segments (every other
/// face one segment), each magnified by its faces' area-weighted mean factor; magnify_volume
/// then fits each its box.  Clusters under min_area_fraction of the surface are dropped; only
/// the max_rois largest are kept.
struct RoiClusterParams {
  double min_factor = 1.25;
  double min_area_fraction = 0.005;
  int max_rois = 8;
};

/// @param[in]  base       the working surface's segmentation (its surface is the tets' boundary:
///                        its vertices are the first rows of tets.V)
/// @param[in]  tet_scale  #T factors >= 1 on `tets`
/// @param[out] out        base relabelled: segment 0 the faces outside every cluster, 1..k the
///                        clusters, which are its ROIs
/// @return the number of ROIs (0: nothing asks for refinement; out is base without ROIs), or
///         an error if a surface face belongs to no tet
Status rois_from_scale(const Segmentation& base, const TetMesh& tets, const Eigen::VectorXd& tet_scale,
                       const RoiClusterParams& params, Segmentation& out, int* rois = nullptr);

}  // namespace hexmag::adapt
