#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "hexmag/roi_box.h"
#include "hexmag/shapes.h"
#include "hexmag/surface_check.h"

using namespace hexmag;

namespace {

Segmentation cylinder_seg() {
  TriMesh s = sphere_with_cylinder(1, 0.15, 1, 48);
  EXPECT_TRUE(check_surface("shape", s, SurfaceCheckParams{}).ok());
  SegmentParams p;
  p.max_scale = 10;
  Segmentation seg;
  EXPECT_TRUE(segment_surface(s, p, seg).ok());
  return seg;
}

int roi_id(const Segmentation& seg) {
  for (const auto& g : seg.segments)
    if (g.roi) return g.id;
  return -1;
}

}  // namespace

TEST(RoiBox, CylinderBoxStandsOnTheJunction) {
  const Segmentation seg = cylinder_seg();
  const int roi = roi_id(seg);
  ASSERT_GE(roi, 0);
  RoiBox box;
  const Status s = roi_box(seg, roi, box);
  ASSERT_TRUE(s.ok()) << s.message();
  // n along +z, base near the junction plane z0, the rectangle a little wider than the cylinder,
  // the top at the cap.  The segment boundary dips onto the sphere on one side, by an amount
  // that moves with CGAL's heap-dependent skeleton, and tilts the fitted plane: measured n.z
  // 0.976 to 0.999, half-widths 0.18-0.26, centre up to 0.12 off the axis, top 1.99-2.03.  A
  // plane fit that ignores the dip is left for the magnification issue.
  const double z0 = std::sqrt(1 - 0.15 * 0.15);
  EXPECT_GT(box.axes.col(2).z(), 0.95);
  EXPECT_NEAR(box.centre.x(), 0.0, 0.15);
  EXPECT_NEAR(box.centre.y(), 0.0, 0.15);
  EXPECT_NEAR(box.centre.z(), z0, 0.25);
  EXPECT_GE(box.extent.x(), 0.14);
  EXPECT_LE(box.extent.x(), 0.3);
  EXPECT_GE(box.extent.y(), 0.14);
  EXPECT_LE(box.extent.y(), 0.3);
  EXPECT_NEAR(box.centre.z() + box.extent.z(), z0 + 1.0, 0.06);  // top of the cap
  EXPECT_NEAR(box.axes.determinant(), 1.0, 1e-12);
}

TEST(RoiBox, MagnificationKeepsTheBaseAndScalesAlongTheAxes) {
  RoiBox box;
  box.centre = Eigen::Vector3d(1, 2, 3);
  box.axes = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  box.extent = Eigen::Vector3d(0.5, 0.3, 2.0);
  Eigen::MatrixX3d X(3, 3);
  X.row(0) = box.centre.transpose();                                                  // base centre: fixed
  X.row(1) = (box.centre + 0.5 * box.axes.col(0)).transpose();                        // on the base
  X.row(2) = (box.centre + 2.0 * box.axes.col(2) + 0.1 * box.axes.col(1)).transpose();  // top
  const Eigen::MatrixX3d Y = magnify_in_box(box, {2, 3, 4}, X);
  EXPECT_LT((Y.row(0) - X.row(0)).norm(), 1e-14);
  EXPECT_LT((Y.row(1).transpose() - (box.centre + 1.0 * box.axes.col(0))).norm(), 1e-14);
  EXPECT_LT((Y.row(2).transpose() - (box.centre + 8.0 * box.axes.col(2) + 0.3 * box.axes.col(1))).norm(), 1e-13);
}

TEST(RoiBox, SegmentWithoutNeighbourIsAnError) {
  Segmentation seg;
  seg.segments.resize(1);
  RoiBox box;
  EXPECT_FALSE(roi_box(seg, 0, box).ok());
  EXPECT_FALSE(roi_box(seg, 3, box).ok());
}
