#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>

#include "hexmag/aabb.h"
#include "hexmag/polycube.h"
#include "hexmag/shapes.h"
#include "hexmag/surface_check.h"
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
