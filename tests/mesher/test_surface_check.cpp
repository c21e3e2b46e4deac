#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

#include "hexmag/aabb.h"
#include "hexmag/io.h"
#include "hexmag/shapes.h"
#include "hexmag/surface_check.h"
#include "test_util.h"

using namespace hexmag;

namespace {

TriMesh two_boxes(double gap) {
  const TriMesh a = test::box_surface();
  TriMesh m;
  m.V.resize(16, 3);
  m.V << a.V, (a.V.rowwise() + Eigen::RowVector3d(1 + gap, 0, 0));
  m.F.resize(24, 3);
  m.F << a.F, (a.F.array() + 8).matrix();
  return m;
}

Status check(TriMesh& s, SurfaceReport* r = nullptr, StageStats* st = nullptr) {
  return check_surface("in.off", s, SurfaceCheckParams{}, r, st);
}

void expect_error(TriMesh s, const std::string& part) {
  const Status st = check(s);
  ASSERT_FALSE(st.ok()) << "expected an error containing '" << part << "'";
  EXPECT_EQ(st.message().rfind("in.off: ", 0), 0u) << st.message();
  EXPECT_NE(st.message().find(part), std::string::npos) << st.message();
  EXPECT_EQ(st.message().find('\n'), std::string::npos) << "one line: " << st.message();
}

}  // namespace

TEST(SurfaceCheck, ClosedBoxPasses) {
  TriMesh s = test::box_surface(2, 1, 1);
  SurfaceReport r;
  ASSERT_TRUE(check(s, &r).ok());
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.flipped_faces, 0);
  EXPECT_EQ(r.self_intersecting_pairs, 0);
  EXPECT_NEAR(r.volume, 2.0, 1e-14);
  EXPECT_NEAR(r.area, 10.0, 1e-14);
}

TEST(SurfaceCheck, Open) {
  TriMesh s = test::box_surface();
  s.F.conservativeResize(11, 3);
  expect_error(s, "not closed: 3 border edges");
}

TEST(SurfaceCheck, NonManifoldEdge) {
  TriMesh s = test::box_surface();
  // A fin: a third face on the edge 0-1, with a new apex below the box.
  s.V.conservativeResize(9, 3);
  s.V.row(8) << 0.5, -0.5, -1.0;
  s.F.conservativeResize(13, 3);
  s.F.row(12) << 0, 1, 8;
  expect_error(s, "1 non-manifold edge");
}

TEST(SurfaceCheck, NonManifoldVertex) {
  // Two tetrahedra sharing one vertex: closed, edge-manifold, but not a manifold at the vertex.
  TriMesh s;
  s.V.resize(7, 3);
  s.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1;
  s.F.resize(8, 3);
  s.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3,  //
      0, 5, 4, 0, 4, 6, 0, 6, 5, 4, 5, 6;
  expect_error(s, "1 non-manifold vertex");
}

TEST(SurfaceCheck, SeveralComponents) { expect_error(two_boxes(1.0), "2 components"); }

TEST(SurfaceCheck, ComponentsAllowedWhenAsked) {
  TriMesh s = two_boxes(1.0);
  SurfaceCheckParams p;
  p.allow_components = true;
  EXPECT_TRUE(check_surface("in.off", s, p).ok());
}

TEST(SurfaceCheck, DegenerateFaces) {
  TriMesh s = test::box_surface();
  s.V.row(1) = s.V.row(0);  // collapse an edge: two faces lose their area
  expect_error(s, "degenerate face");
}

TEST(SurfaceCheck, SelfIntersection) {
  // Overlapping boxes: each is closed, and with the components check off the overlap is caught.
  TriMesh s = two_boxes(-0.5);
  SurfaceCheckParams p;
  p.allow_components = true;
  const Status st = check_surface("in.off", s, p);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("self-intersecting"), std::string::npos) << st.message();
  // A single closed surface folded through itself: the top of a thin slab pushed below its bottom.
  TriMesh f = test::box_surface(1, 1, 0.1);
  f.V.row(6) << 0.6, 0.6, -0.5;
  const Status sf = check(f);
  ASSERT_FALSE(sf.ok());
  EXPECT_NE(sf.message().find("self-intersecting"), std::string::npos) << sf.message();
}

TEST(SurfaceCheck, NaNAndInfinity) {
  TriMesh s = test::box_surface();
  s.V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  expect_error(s, "1 vertex with NaN or infinite coordinates");
  TriMesh t = test::box_surface();
  t.V(2, 0) = std::numeric_limits<double>::infinity();
  expect_error(t, "NaN or infinite");
}

TEST(SurfaceCheck, Empty) { expect_error(TriMesh{}, "empty"); }

TEST(SurfaceCheck, InconsistentOrientationIsFixedWithWarning) {
  TriMesh s = test::box_surface();
  std::swap(s.F(4, 1), s.F(4, 2));
  SurfaceReport r;
  StageStats st;
  ASSERT_TRUE(check(s, &r, &st).ok());
  EXPECT_EQ(r.flipped_faces, 1);
  EXPECT_EQ(st.warnings.size(), 1u);
  EXPECT_EQ(s.F, test::box_surface().F);
}

TEST(SurfaceCheck, InwardSurfaceIsTurnedOutward) {
  TriMesh s = test::box_surface();
  s.F.col(1).swap(s.F.col(2));
  SurfaceReport r;
  ASSERT_TRUE(check(s, &r).ok());
  EXPECT_EQ(r.flipped_faces, 12);
  EXPECT_GT(r.volume, 0.99);
  SurfaceCheckParams strict;
  strict.fix_orientation = false;
  TriMesh t = test::box_surface();
  t.F.col(1).swap(t.F.col(2));
  EXPECT_FALSE(check_surface("in.off", t, strict).ok());
}

TEST(SurfaceCheck, UnreferencedVerticesRemoved) {
  TriMesh s = test::box_surface();
  s.V.conservativeResize(10, 3);
  s.V.row(8) << 5, 5, 5;
  s.V.row(9) << 6, 6, 6;
  StageStats st;
  SurfaceReport r;
  ASSERT_TRUE(check(s, &r, &st).ok());
  EXPECT_EQ(r.unreferenced_vertices, 2);
  EXPECT_EQ(s.V.rows(), 8);
}

TEST(SurfaceCheck, LoadNamesTheFile) {
  const std::string p = test::tmp_path("open.off");
  TriMesh s = test::box_surface();
  s.F.conservativeResize(10, 3);
  ASSERT_TRUE(write_surface(p, s).ok());
  TriMesh in;
  const Status st = load_surface(p, in, SurfaceCheckParams{});
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.message().rfind(p + ": not closed", 0), 0u) << st.message();
}

// The genus of each public model as V - E + F of its file gives it (counted apart, by a script
// over the .off files): the elephant's trunk and tusks close three loops, anchor has four holes.
TEST(SurfaceCheck, PublicModelsPass) {
  const std::map<std::string, long long> genus{{"bunny00", 0}, {"bear", 0}, {"elephant", 3},
                                               {"knot", 1},    {"fandisk", 0}, {"anchor", 4}};
  for (const auto& [name, g] : genus) {
    const std::string path = test::data_dir() + "/meshes/" + name + ".off";
    TriMesh s;
    SurfaceReport r;
    const Status st = load_surface(path, s, SurfaceCheckParams{}, &r);
    EXPECT_TRUE(st.ok()) << st.message();
    EXPECT_EQ(r.components, 1) << name;
    EXPECT_GT(r.volume, 0) << name;
    EXPECT_EQ(r.genus, g) << name;
  }
}

TEST(SurfaceGenus, CountsTheHandles) {
  EXPECT_EQ(surface_genus(test::box_surface().F), 0);
  const TriMesh t = test::torus(1.0, 0.3, 24, 12);
  EXPECT_EQ(surface_genus(t.F), 1);
  // two tori apart: the handles of both components
  TriMesh two;
  const TriMesh u = test::torus(1.0, 0.3, 16, 8, Eigen::RowVector3d(5, 0, 0));
  two.V.resize(t.V.rows() + u.V.rows(), 3);
  two.V << t.V, u.V;
  two.F.resize(t.F.rows() + u.F.rows(), 3);
  two.F << t.F, (u.F.array() + static_cast<int>(t.V.rows())).matrix();
  EXPECT_EQ(surface_genus(two.F), 2);
  SurfaceReport r;
  SurfaceCheckParams p;
  p.allow_components = true;
  ASSERT_TRUE(check_surface("two.off", two, p, &r).ok());
  EXPECT_EQ(r.genus, 2);
  // a torus with one quad missing is open: no genus
  TriMesh open = t;
  open.F.conservativeResize(open.F.rows() - 2, 3);
  EXPECT_EQ(surface_genus(open.F), -1);
}

TEST(SurfaceCheck, GeneratedCaseShapesAreClosedOutwardAndHaveTheirVolume) {
  const double pi = std::acos(-1.0);
  struct Shape {
    const char* name;
    TriMesh s;
    double volume, tol;
  };
  // the quarter hole is a polygon inscribed in the circle: its area is within 1% of pi a^2 / 4
  std::vector<Shape> shapes = {
      {"plate", plate_with_hole_quarter(5, 1, 0.5, 0.1), (25 - pi / 4) * 0.5, 0.01 * pi / 4 * 0.5},
      {"l_bracket", l_bracket(2, 1, 0.5, 0.1), 3 * 0.5, 1e-12},
      {"notched_beam", notched_beam(10, 1, 1, 0.3, 0.1, 0.1), 10 - 0.1 * 0.3, 1e-12}};
  for (auto& sh : shapes) {
    SurfaceReport r;
    const Status st = check_surface(sh.name, sh.s, SurfaceCheckParams{}, &r);
    ASSERT_TRUE(st.ok()) << sh.name << ": " << st.message();
    EXPECT_EQ(r.flipped_faces, 0) << sh.name << ": generated outward";
    EXPECT_EQ(r.self_intersecting_pairs, 0) << sh.name;
    EXPECT_NEAR(r.volume, sh.volume, sh.tol) << sh.name;
  }
}
