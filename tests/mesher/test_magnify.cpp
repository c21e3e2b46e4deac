#include <gtest/gtest.h>

#include <cmath>

#include "hexmag/magnify.h"
#include "hexmag/shapes.h"
#include "hexmag/surface_check.h"

using namespace hexmag;

TEST(MagnifySurface, CylinderTwiceAsLongAndWideSphereStill) {
  // The shape: sphere R = 1, cylinder r = 0.15, L = 1, cylinder magnified 2x.
  const double r = 0.15, L = 1, z0 = std::sqrt(1 - r * r);
  TriMesh s = sphere_with_cylinder(1, r, L, 48);
  ASSERT_TRUE(check_surface("shape", s, SurfaceCheckParams{}).ok());
  Segmentation seg;
  ASSERT_TRUE(segment_surface(s, SegmentParams{}, seg).ok());
  // The stage is tested on exact labels (cylinder: faces above the junction plane), not on the
  // skeleton's, whose boundary near the junction moves with CGAL's heap layout: in one clean
  // clone it dipped onto the sphere and the sphere moved 1.45% of the diagonal.
  for (Eigen::Index f = 0; f < seg.surface.F.rows(); ++f) {
    double z = 0;
    for (int k = 0; k < 3; ++k) z += seg.surface.V(seg.surface.F(f, k), 2) / 3;
    seg.face_segment[f] = z > z0 ? 1 : 0;
  }
  ASSERT_TRUE(segments_from_labels(seg).ok());
  ASSERT_EQ(seg.segments.size(), 2u);
  const int roi = 1;
  ASSERT_TRUE(select_rois("none", {std::to_string(roi) + "=2"}, SegmentParams{}, seg).ok());
  SurfaceMagnification mag;
  StageStats st;
  const Status status = magnify_surface(seg, MagnifyParams{}, mag, &st);
  ASSERT_TRUE(status.ok()) << status.message();
  const Eigen::MatrixX3d& V0 = seg.surface.V;
  const Eigen::MatrixX3d& V1 = mag.V;
  // Length: the cap rises to about z0 + 2L (base on the junction plane).
  EXPECT_NEAR(V1.col(2).maxCoeff() - z0, 2 * L, 0.15 * 2 * L);
  // Radius at mid-height of the original cylinder doubles.
  double r0 = 0, r1 = 0;
  int n = 0;
  for (Eigen::Index v = 0; v < V0.rows(); ++v)
    if (std::abs(V0(v, 2) - (z0 + 0.5 * L)) < 0.05 && std::hypot(V0(v, 0), V0(v, 1)) > 0.9 * r) {
      r0 += std::hypot(V0(v, 0), V0(v, 1));
      r1 += std::hypot(V1(v, 0), V1(v, 1));
      ++n;
    }
  ASSERT_GT(n, 10);
  EXPECT_NEAR(r1 / r0, 2.0, 0.15 * 2.0);
  // Sphere vertices farther than 0.3 from the junction move less than 1% of the diagonal.
  const double diag = (V0.colwise().maxCoeff() - V0.colwise().minCoeff()).norm();
  double worst = 0;
  for (Eigen::Index v = 0; v < V0.rows(); ++v) {
    if (V0(v, 2) > z0 + 0.01) continue;  // cylinder
    if ((V0.row(v) - Eigen::RowVector3d(0, 0, z0)).norm() <= 0.3) continue;
    worst = std::max(worst, (V1.row(v) - V0.row(v)).norm());
  }
  EXPECT_LT(worst, 0.01 * diag);
  // The deformed surface is still closed and does not intersect itself.
  TriMesh d{V1, seg.surface.F};
  const Status sc = check_surface("deformed", d, SurfaceCheckParams{});
  EXPECT_TRUE(sc.ok()) << sc.message();
  RecordProperty("sphere_max_move_rel", std::to_string(worst / diag));
}
