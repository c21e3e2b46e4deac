#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "hexmag/shapes.h"
#include "hexmag/surface_check.h"
#include "hexmag/tetrahedralize.h"
#include "test_util.h"

using namespace hexmag;

namespace {

// Boundary triangles of a tet mesh (faces used by one tet), each as its sorted vertex triple.
std::set<std::array<int, 3>> boundary(const TetMesh& t) {
  std::map<std::array<int, 3>, int> count;
  static const int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  for (Eigen::Index i = 0; i < t.T.rows(); ++i)
    for (const auto& f : faces) {
      std::array<int, 3> k = {t.T(i, f[0]), t.T(i, f[1]), t.T(i, f[2])};
      std::sort(k.begin(), k.end());
      ++count[k];
    }
  std::set<std::array<int, 3>> b;
  for (const auto& [k, n] : count)
    if (n == 1) b.insert(k);
  return b;
}

std::set<std::array<int, 3>> triangles(const TriMesh& s) {
  std::set<std::array<int, 3>> b;
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    std::array<int, 3> k = {s.F(f, 0), s.F(f, 1), s.F(f, 2)};
    std::sort(k.begin(), k.end());
    b.insert(k);
  }
  return b;
}

void check_fill(const TriMesh& surf, const TetParams& p, bool check_bound = true) {
  TriMesh s = surf;
  SurfaceReport rep;
  ASSERT_TRUE(check_surface("shape", s, SurfaceCheckParams{}, &rep).ok());
  TetMesh t;
  StageStats st;
  const Status status = tetrahedralize(s, p, t, &st);
  ASSERT_TRUE(status.ok()) << status.message();
  const Eigen::VectorXd vol = tet_volumes(t);
  EXPECT_GT(vol.minCoeff(), 0.0);
  EXPECT_NEAR(vol.sum(), rep.volume, 1e-10 * rep.volume);
  ASSERT_GE(t.V.rows(), s.V.rows());
  EXPECT_TRUE((t.V.topRows(s.V.rows()).array() == s.V.array()).all()) << "surface vertices moved";
  EXPECT_EQ(boundary(t), triangles(s)) << "the surface triangles are not exactly the tet boundary";
  if (check_bound && p.max_volume_rel > 0) {
    const double diag = (s.V.colwise().maxCoeff() - s.V.colwise().minCoeff()).norm();
    EXPECT_LE(vol.maxCoeff(), p.max_volume_rel * diag * diag * diag * (1 + 1e-9));
  }
}

}  // namespace

TEST(Tetrahedralize, BoxKeepsItsSurfaceAndVolume) {
  // 12 surface triangles and no Steiner point on them: the volume bound cannot hold at the surface
  check_fill(test::box_surface(2, 1, 0.5), TetParams{}, false);
}

TEST(Tetrahedralize, SphereWithCylinder) {
  TetParams p;
  p.max_volume_rel = 2e-4;
  check_fill(sphere_with_cylinder(1, 0.15, 1, 32), p);
}

TEST(Tetrahedralize, NoVolumeBound) {
  TetParams p;
  p.max_volume_rel = 0;
  p.radius_edge = 0;
  check_fill(uv_sphere(1, 24), p);
}

TEST(Tetrahedralize, SelfIntersectingSurfaceIsAnError) {
  // Two overlapping boxes listed as one surface.
  const TriMesh a = test::box_surface();
  TriMesh m;
  m.V.resize(16, 3);
  m.V << a.V, (a.V.rowwise() + Eigen::RowVector3d(0.5, 0.3, 0.2));
  m.F.resize(24, 3);
  m.F << a.F, (a.F.array() + 8).matrix();
  TetMesh t;
  const Status s = tetrahedralize(m, TetParams{}, t);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("self-intersecting"), std::string::npos) << s.message();
  TriMesh open = test::box_surface();
  open.F.conservativeResize(11, 3);
  EXPECT_NE(tetrahedralize(open, TetParams{}, t).message().find("not closed"), std::string::npos);
}

TEST(Tetrahedralize, BadParameters) {
  TetMesh t;
  TetParams p;
  p.radius_edge = 0.9;
  EXPECT_FALSE(tetrahedralize(test::box_surface(), p, t).ok());
  EXPECT_FALSE(tetrahedralize(TriMesh{}, TetParams{}, t).ok());
}
