#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>

#include "hexmag/aabb.h"
#include "hexmag/polycube.h"
#include "hexmag/shapes.h"
#include "hexmag/surface_check.h"
#include "hexmag/tetrahedralize.h"
#include "test_util.h"

using namespace hexmag;

namespace {

// every chart's area-weighted mean normal lies within `deg` degrees of its label's direction
double worst_chart_angle(const TriMesh& s, const PolycubeLabeling& lab) {
  std::vector<Eigen::Vector3d> sum(lab.chart_label.size(), Eigen::Vector3d::Zero());
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d a = s.V.row(s.F(f, 0)), b = s.V.row(s.F(f, 1)), c = s.V.row(s.F(f, 2));
    sum[lab.chart[f]] += (b - a).cross(c - a);
  }
  double worst = 0;
  for (size_t c = 0; c < sum.size(); ++c)
    worst = std::max(worst, std::acos(std::clamp(sum[c].normalized().dot(label_direction(lab.frame, lab.chart_label[c])), -1.0, 1.0)));
  return worst * 180 / std::acos(-1.0);
}

}  // namespace

TEST(PolycubeLabel, BoxGetsItsSixFacesExactly) {
  const TriMesh s = test::box_surface(2, 1.5, 1);
  PolycubeLabeling lab;
  const Status st = label_polycube(s, Eigen::Matrix3d::Identity(), PolycubeLabelParams{}, lab);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(lab.valid());
  EXPECT_EQ(lab.chart_label.size(), 6u);
  EXPECT_EQ(lab.corners.size(), 8u);
  EXPECT_EQ(lab.repairs, 0);
  for (Eigen::Index f = 0; f < s.F.rows(); ++f)
    EXPECT_GT(triangle_normal(s.V, s.F, f).dot(label_direction(lab.frame, lab.label[f])), 1 - 1e-12);
}

TEST(PolycubeLabel, SphereIsACubeOfSixChartsAndEightCorners) {
  const TriMesh s = uv_sphere(1.0, 48);
  PolycubeLabeling lab;
  const Status st = label_polycube(s, Eigen::Matrix3d::Identity(), PolycubeLabelParams{}, lab);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(lab.chart_label.size(), 6u);
  EXPECT_EQ(lab.corners.size(), 8u);
  std::set<int> labels(lab.chart_label.begin(), lab.chart_label.end());
  EXPECT_EQ(labels.size(), 6u) << "one chart per direction";
  EXPECT_LT(worst_chart_angle(s, lab), 5.0);
  double total = 0;
  for (const double a : lab.chart_area) total += a;
  for (const double a : lab.chart_area) EXPECT_NEAR(a, total / 6, 0.1 * total / 6) << "about equal charts";
}

TEST(PolycubeLabel, SphereWithCylinderIsValidInARotatedFrame) {
  TriMesh s = sphere_with_cylinder(1, 0.3, 1, 48);
  ASSERT_TRUE(check_surface("shape", s, SurfaceCheckParams{}).ok());
  const Eigen::Matrix3d frame = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  PolycubeLabeling lab;
  const Status st = label_polycube(s, frame, PolycubeLabelParams{}, lab);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(lab.valid()) << lab.problems();
  EXPECT_GE(lab.chart_label.size(), 6u);
  EXPECT_LT(worst_chart_angle(s, lab), 45.0);
}

TEST(PolycubeLabel, InvalidLabellingsAreCounted) {
  // one of the box's two top triangles labelled -Z: two opposite charts side by side
  const TriMesh s = test::box_surface(1, 1, 1);
  PolycubeLabeling lab;
  ASSERT_TRUE(label_polycube(s, Eigen::Matrix3d::Identity(), PolycubeLabelParams{}, lab).ok());
  for (Eigen::Index f = 0; f < s.F.rows(); ++f)
    if (lab.label[f] == 4) {
      lab.label[f] = 5;
      break;
    }
  polycube_charts(s, 0.002, lab);
  EXPECT_FALSE(lab.valid());
  EXPECT_EQ(lab.opposite_adjacent, 1) << "the -Z triangle touches the +Z one";
  EXPECT_NE(lab.problems().find("opposite"), std::string::npos) << lab.problems();
}

namespace {

// Label and deform a closed surface; the polycube's charts must be planar and no tet inverted.
PolycubeMap deform(const TriMesh& s, const Eigen::Matrix3d& frame, PolycubeLabeling& lab) {
  TetMesh tets;
  EXPECT_TRUE(tetrahedralize(s, TetParams{}, tets).ok());
  EXPECT_TRUE(label_polycube(s, frame, PolycubeLabelParams{}, lab).ok());
  PolycubeMap pm;
  StageStats st("polycube");
  const Status status = deform_to_polycube(tets, s.F, lab, PolycubeDeformParams{}, pm, &st);
  EXPECT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(pm.inverted_tets, 0);
  const Eigen::VectorXd vol = tet_volumes(pm.polycube);
  EXPECT_GT(vol.minCoeff(), 0);
  EXPECT_LT(pm.plane_error, 1e-9);
  return pm;
}

}  // namespace

TEST(PolycubeDeform, SphereBecomesABoxOfSixPlanes) {
  const TriMesh s = uv_sphere(1.0, 32);
  PolycubeLabeling lab;
  const PolycubeMap pm = deform(s, Eigen::Matrix3d::Identity(), lab);
  ASSERT_EQ(pm.chart_offset.size(), 6u);
  // +X and -X planes (and so on) a similar distance apart: a cube-like box
  double width[3] = {0, 0, 0};
  for (size_t c = 0; c < 6; ++c) width[lab.chart_label[c] / 2] += (lab.chart_label[c] % 2 == 0 ? 1 : -1) * pm.chart_offset[c];
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(width[k], 1.0) << "axis " << k;
    EXPECT_LT(width[k], 2.0) << "axis " << k;
  }
  // every surface vertex lies on the box: on one of the six planes
  const Eigen::MatrixX3d X = pm.polycube.V.topRows(s.V.rows());
  for (Eigen::Index v = 0; v < X.rows(); ++v) {
    double nearest = 1e300;
    for (size_t c = 0; c < 6; ++c) nearest = std::min(nearest, std::abs(X(v, lab.chart_label[c] / 2) - pm.chart_offset[c]));
    EXPECT_LT(nearest, 1e-9) << "vertex " << v;
  }
}

TEST(PolycubeDeform, SphereWithCylinderInARotatedFrame) {
  TriMesh s = sphere_with_cylinder(1, 0.3, 1, 32);
  ASSERT_TRUE(check_surface("shape", s, SurfaceCheckParams{}).ok());
  PolycubeLabeling lab;
  const PolycubeMap pm = deform(s, volume_principal_axes(s), lab);
  EXPECT_EQ(pm.chart_offset.size(), lab.chart_label.size());
}
