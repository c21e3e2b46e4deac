#pragma once
/// @file magnify.h
/// Magnification of the ROIs on the surface (paper section 3.2): each ROI's vertices are sent
/// to their box-guided targets, a band around them is free, the rest stays fixed, and an
/// as-rigid-as-possible deformation (Sorkine & Alexa 2007) fills in the band smoothly.
#include <array>
#include <vector>

#include "hexmag/roi_box.h"
#include "hexmag/segment.h"

namespace hexmag {

struct MagnifyParams {
  /// Width of the free band around an ROI, in units of the width of the ROI box's base: vertices
  /// closer than that to the ROI move freely, farther ones stay fixed.  Measured on a sphere with
  /// a cylinder of radius 0.15 magnified 2x (exact labels): band 1.0 moved sphere points more
  /// than 0.3 from the junction by 1.17% of the diagonal, 0.5 leaves them in place; with the box
  /// height as unit the band covered most of the sphere.
  double band = 0.5;
  int arap_iterations = 10;
  double arap_tolerance = 1e-4;  ///< relative energy change that stops the ARAP iterations
};

struct RoiMagnification {
  int id = -1;
  RoiBox box;
  std::array<double, 3> scale = {1, 1, 1};
  long long control_vertices = 0, band_vertices = 0;
};

struct SurfaceMagnification {
  Eigen::MatrixX3d V;                    ///< #V x 3 deformed positions of seg.surface
  std::vector<RoiMagnification> rois;
};

/// Magnify every ROI of the segmentation by its scale factors.
/// @return error if an ROI has no box (no neighbour) or the deformation fails
Status magnify_surface(const Segmentation& seg, const MagnifyParams& params, SurfaceMagnification& out,
                       StageStats* stats = nullptr);

}  // namespace hexmag
