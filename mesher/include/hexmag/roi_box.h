#pragma once
/// @file roi_box.h
/// The box that guides an ROI's magnification (paper section 3.2, Figure 4): its base lies on the
/// plane fitted to the ROI's boundary with its thickest neighbour, its height runs into the ROI.
#include <array>
#include <vector>

#include "hexmag/segment.h"
#include "hexmag/status.h"

namespace hexmag {

struct RoiBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();   ///< C: centre of the base rectangle, on P
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< columns u, v (in P), n (P's normal, into the ROI)
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();    ///< half-widths along u, v; height along n
  int neighbor = -1;                                   ///< the segment whose boundary gave P
};

/// Box of ROI segment `roi`: P fitted by least squares to the boundary shared with the neighbour
/// of largest feature size; the largest distance of the ROI's vertices from P is the height, and
/// those above a tenth of it, projected on P, give the rectangle (oriented by their principal
/// axes in P).
/// @return error if the segment has no neighbour (nothing to anchor the box to)
Status roi_box(const Segmentation& seg, int roi, RoiBox& box);

/// Target positions of points under the box's magnification by factors (along u, v, n) about the
/// base centre, so the base stays on P.  The paper splits B into five tetrahedra and maps each
/// point by its barycentric coordinates in the magnified box; for a box scaled along its own axes
/// every one of the five maps is this same affine map, which is what is applied.
/// @param[in] X  #P x 3 points;  @return #P x 3 targets
Eigen::MatrixX3d magnify_in_box(const RoiBox& box, const std::array<double, 3>& scale, const Eigen::MatrixX3d& X);

}  // namespace hexmag
