// Segmentation and ROIs (paper section 3.1) on generated shapes of known feature size.
#include <gtest/gtest.h>

#include <cmath>

#include "hexmag/quality.h"
#include "hexmag/segment.h"
#include "hexmag/shapes.h"
#include "hexmag/surface_check.h"
#include "test_util.h"

using namespace hexmag;

namespace {

Segmentation run(const TriMesh& in, SegmentParams p = {}) {
  TriMesh s = in;
  EXPECT_TRUE(check_surface("shape", s, SurfaceCheckParams{}).ok());
  Segmentation seg;
  const Status st = segment_surface(s, p, seg);
  EXPECT_TRUE(st.ok()) << st.message();
  return seg;
}

// The quarter plate with a hole, segmented into its hole wall (segment 1) and the rest (0).
Segmentation plate_hole_and_rest() {
  Segmentation plate = run(plate_with_hole_quarter(1, 0.3, 0.1, 0.04));
  for (Eigen::Index f = 0; f < plate.surface.F.rows(); ++f) {
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
    for (int k = 0; k < 3; ++k) c += plate.surface.V.row(plate.surface.F(f, k)) / 3;
    plate.face_segment[f] = std::hypot(c.x(), c.y()) < 0.31 ? 1 : 0;
  }
  EXPECT_TRUE(segments_from_labels(plate).ok());
  return plate;
}

int roi_count(const Segmentation& s) {
  int n = 0;
  for (const auto& g : s.segments) n += g.roi;
  return n;
}

}  // namespace

TEST(Segment, SphereWithCylinderHasTheCylinderAsOnlyRoi) {
  const double R = 1, r = 0.15, L = 1;
  SegmentParams p;
  p.max_scale = 10;
  const Segmentation seg = run(sphere_with_cylinder(R, r, L, 48), p);
  ASSERT_EQ(roi_count(seg), 1);
  const Segment* roi = nullptr;
  for (const auto& g : seg.segments)
    if (g.roi) roi = &g;
  // The ROI is the cylinder: nearly all its faces lie above the junction plane, and it holds most
  // of the cylinder's faces (the skeleton blends the first radius or so above the junction into
  // the sphere) and all of its upper half.
  const double z0 = std::sqrt(R * R - r * r);
  long long roi_above = 0, cyl = 0, cyl_in_roi = 0;
  for (Eigen::Index f = 0; f < seg.surface.F.rows(); ++f) {
    const double z = (seg.surface.V(seg.surface.F(f, 0), 2) + seg.surface.V(seg.surface.F(f, 1), 2) +
                      seg.surface.V(seg.surface.F(f, 2), 2)) / 3;
    const bool in_roi = seg.face_segment[f] == roi->id;
    roi_above += in_roi && z > z0 - 0.05;
    if (z > z0 + 0.02) {
      ++cyl;
      cyl_in_roi += in_roi;
    }
    if (z > z0 + L / 2) {
      EXPECT_TRUE(in_roi) << "upper cylinder face " << f << " at z " << z << " outside the ROI";
    }
  }
  EXPECT_GE(roi_above, 0.95 * roi->faces);
  ASSERT_GT(cyl, 100);
  EXPECT_GE(cyl_in_roi, 0.8 * cyl) << cyl_in_roi << " of " << cyl << " cylinder faces in the ROI";
  // Scale within 30% of the ratio of medial sizes, R / r.
  EXPECT_NEAR(roi->scale[0], R / r, 0.3 * R / r);
  EXPECT_NEAR(roi->feature_size, r, 0.35 * r);
}

TEST(Segment, PlainSphereAndBoxHaveNoRoi) {
  EXPECT_EQ(roi_count(run(uv_sphere(1.0, 48))), 0);
  // a box, subdivided so that remeshing has something to work with
  TriMesh box = test::box_surface(2.0, 1.5, 1.0);
  EXPECT_EQ(roi_count(run(box)), 0);
}

TEST(Segment, RepeatedCallsAreIdentical) {
  // CGAL's skeleton orders its edge collapses by heap address; it runs in a deterministic arena,
  // so a second call in one process (with a different heap behind it) gives the same result.
  const TriMesh s = sphere_with_cylinder(1, 0.2, 0.8, 32);
  const Segmentation a = run(s);
  std::vector<std::vector<double>> clutter;  // change the heap between the two calls
  for (int i = 0; i < 1000; ++i) clutter.emplace_back(static_cast<size_t>(i % 97 + 1), 1.0);
  const Segmentation b = run(s);
  EXPECT_EQ(a.surface.V, b.surface.V);
  EXPECT_EQ(a.skeleton_points, b.skeleton_points);
  EXPECT_EQ(a.face_segment, b.face_segment);
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (size_t i = 0; i < a.segments.size(); ++i) EXPECT_EQ(a.segments[i].scale, b.segments[i].scale);
}

// A cylinder thinner than the working edges: the uniform remeshing cuts its end (24.9 per
// mille of the diagonal at 1,000 faces, measured); the fitting surface follows the input within
// the tolerance (0.97), and the working surface and its segments are those without it.
TEST(Segment, TheFittingSurfaceFollowsTheInputWhereTheWorkingSurfaceMissesIt) {
  const TriMesh in = sphere_with_cylinder(1, 0.1, 1, 48);
  SegmentParams p;
  p.target_faces = 1000;
  const Segmentation seg = run(in, p);
  const double diag = (in.V.colwise().maxCoeff() - in.V.colwise().minCoeff()).norm();
  const double spacing = 2e-3 * diag;
  EXPECT_GT(hausdorff_distance(in, seg.surface, spacing).first, 10e-3 * diag) << "the working surface cuts the cylinder";
  ASSERT_GT(seg.fit_surface.F.rows(), seg.surface.F.rows());
  EXPECT_EQ(&seg.fitting_surface(), &seg.fit_surface);
  const auto [in_to_fit, fit_to_in] = hausdorff_distance(in, seg.fit_surface, spacing);
  EXPECT_LE(in_to_fit, 1.5e-3 * diag) << "within the tolerance, 1e-3 of the diagonal, and the sampling's slack";
  EXPECT_LE(fit_to_in, 1.5e-3 * diag);
  TriMesh closed = seg.fit_surface;
  EXPECT_TRUE(check_surface("fitting surface", closed, SurfaceCheckParams{}).ok()) << "closed and manifold";
  // without it: no fitting surface, the same working surface and segments
  p.remesh_tolerance_rel = 0;
  const Segmentation plain = run(in, p);
  EXPECT_EQ(plain.fit_surface.F.rows(), 0);
  EXPECT_EQ(&plain.fitting_surface(), &plain.surface);
  EXPECT_EQ(plain.surface.V, seg.surface.V);
  EXPECT_EQ(plain.surface.F, seg.surface.F);
  EXPECT_EQ(plain.face_segment, seg.face_segment);
}

TEST(Segment, NeighboursAndBoundaryLoops) {
  const Segmentation seg = run(sphere_with_cylinder(1, 0.15, 1, 48));
  ASSERT_EQ(seg.segments.size(), 2u);
  const Segment& a = seg.segments[0];
  ASSERT_EQ(a.neighbors, std::vector<int>{1});
  ASSERT_EQ(a.boundary_loops.size(), 1u);
  ASSERT_EQ(a.boundary_loops[0].size(), 1u);  // one closed loop around the cylinder
  const auto& loop = a.boundary_loops[0][0];
  EXPECT_GT(loop.size(), 10u);
  // The loop circles the cylinder: its vertices lie at about the cylinder radius from the axis.
  for (int v : loop) {
    const double rho = std::hypot(seg.surface.V(v, 0), seg.surface.V(v, 1));
    EXPECT_LT(rho, 0.5);
  }
}

TEST(Segment, UserRoisAndScales) {
  Segmentation seg = run(sphere_with_cylinder(1, 0.15, 1, 32));
  const SegmentParams p;
  ASSERT_TRUE(select_rois("none", {}, p, seg).ok());
  EXPECT_EQ(roi_count(seg), 0);
  ASSERT_TRUE(select_rois("0", {"1=9x4x1"}, p, seg).ok());
  EXPECT_TRUE(seg.segments[0].roi);
  EXPECT_TRUE(seg.segments[1].roi);
  EXPECT_EQ(seg.segments[1].scale, (std::array<double, 3>{9, 4, 1}));
  ASSERT_TRUE(select_rois("none", {"1=2.5"}, p, seg).ok());
  EXPECT_EQ(seg.segments[1].scale, (std::array<double, 3>{2.5, 2.5, 2.5}));
  EXPECT_FALSE(select_rois("7", {}, p, seg).ok());
  EXPECT_FALSE(select_rois("x", {}, p, seg).ok());
  EXPECT_FALSE(select_rois("none", {"1=2x3"}, p, seg).ok());
  EXPECT_FALSE(select_rois("none", {"1=abc"}, p, seg).ok());
  EXPECT_FALSE(select_rois("none", {"1=1e9"}, p, seg).ok());
  EXPECT_FALSE(select_rois("none", {"9=2"}, p, seg).ok());
}

// A part outside every ROI becomes one once it is thinner than three elements.  With no ROI
// chosen, the sphere-with-cylinder's cylinder (diameter 0.3, the sphere's 2) is not thin at
// 10,000 hexes (h about 0.075: 3 h / 0.3 = 0.75) and is at 400 (h about 0.22: 2.2, the sphere
// 0.33), with the factor 3 h / (2 r).
TEST(Segment, ThinPartsBecomeRois) {
  const double R = 1, r = 0.15, L = 1;
  Segmentation seg = run(sphere_with_cylinder(R, r, L, 48));
  ASSERT_TRUE(select_rois("none", {}, SegmentParams{}, seg).ok());
  const Eigen::Index nf = seg.surface.F.rows();
  ThinRoiParams p;
  p.target_hexes = 10000;
  int added = -1;
  Segmentation fine = seg;
  ASSERT_TRUE(add_thin_rois(fine, p, &added).ok());
  EXPECT_EQ(added, 0);
  EXPECT_EQ(roi_count(fine), 0);
  // 400 hexes: h = cbrt(volume / 400), volume about 4/3 pi
  p.target_hexes = 400;
  p.max_scale = 10;
  Segmentation coarse = seg;
  ASSERT_TRUE(add_thin_rois(coarse, p, &added).ok());
  ASSERT_EQ(added, 1);
  ASSERT_EQ(roi_count(coarse), 1);
  EXPECT_EQ(coarse.face_segment.size(), nf);
  const Segment* roi = nullptr;
  for (const auto& g : coarse.segments)
    if (g.roi) roi = &g;
  const double z0 = std::sqrt(R * R - r * r);
  long long above = 0, upper = 0, upper_in = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    double z = 0;
    for (int k = 0; k < 3; ++k) z += coarse.surface.V(coarse.surface.F(f, k), 2) / 3;
    const bool in = coarse.face_segment[f] == roi->id;
    above += in && z > z0 - 0.1;
    if (z > z0 + 0.3 && z < z0 + L - 0.05) {
      ++upper;
      upper_in += in;
    }
  }
  EXPECT_GE(above, 0.95 * roi->faces) << "the new ROI lies on the cylinder";
  ASSERT_GT(upper, 50);
  EXPECT_GE(upper_in, 0.9 * upper);
  const double h = std::cbrt((4.0 / 3.0 * M_PI * R * R * R + M_PI * r * r * L) / 400);
  EXPECT_NEAR(roi->scale[0], 3 * h / (2 * r), 0.3 * 3 * h / (2 * r));
  // a segmentation ROI keeps its flag and factor, and its faces are not taken
  Segmentation both = seg;
  both.segments[0].roi = true;
  both.segments[0].scale = {1.5, 1.5, 1.5};
  ASSERT_TRUE(add_thin_rois(both, p, &added).ok());
  long long kept = 0;
  for (const auto& g : both.segments) kept += g.roi && g.scale[0] == 1.5;
  EXPECT_EQ(kept, 1);
}

TEST(Segment, BulgeIsPositiveOnPartsAndNegativeOnHoles) {
  // The plate's hole wall wraps round empty space; the cylinder of the sphere with cylinder and
  // a plain sphere wrap round material.
  Segmentation plate = plate_hole_and_rest();
  ASSERT_EQ(plate.segments.size(), 2u);
  EXPECT_LT(plate.segments[1].bulge, -0.2);  // -0.256: a quarter of the hole
  EXPECT_GT(plate.segments[0].bulge, 0.2);
  const Segmentation swc = run(sphere_with_cylinder(1, 0.15, 1, 48));
  for (const auto& g : swc.segments) EXPECT_GT(g.bulge, 0.2) << "segment " << g.id;
  const Segmentation ball = run(uv_sphere(1, 32));
  ASSERT_EQ(ball.segments.size(), 1u);
  EXPECT_NEAR(ball.segments[0].bulge, 1.0, 0.01);
}

TEST(Segment, MinBulgeLeavesHolesOutOfTheAutomaticRois) {
  // The selection rule alone: the hole wall given half the mean feature size qualifies as an
  // automatic ROI until a bulge threshold of 0, the default, leaves it out.
  Segmentation plate = plate_hole_and_rest();
  plate.segments[1].feature_size = 0.5 * plate.mean_feature_size;
  plate.segments[0].feature_size = plate.mean_feature_size;
  SegmentParams p;
  p.min_roi_aspect = 0;
  p.min_roi_bulge = -1;
  ASSERT_TRUE(select_rois("auto", {}, p, plate).ok());
  ASSERT_TRUE(plate.segments[1].roi) << "without the bulge test the hole is an ROI";
  p.min_roi_bulge = SegmentParams{}.min_roi_bulge;
  EXPECT_EQ(p.min_roi_bulge, 0) << "holes are left out by default";
  ASSERT_TRUE(select_rois("auto", {}, p, plate).ok());
  EXPECT_FALSE(plate.segments[1].roi);
}
