#include <gtest/gtest.h>

#include <cmath>

#include "hexmag/aabb.h"
#include "hexmag/extract_grid.h"
#include "hexmag/features.h"
#include "hexmag/optimize.h"
#include "hexmag/quality.h"
#include "hexmag/shapes.h"
#include "hexmag/tetrahedralize.h"
#include "test_util.h"

using namespace hexmag;

namespace {

// Two closed surfaces as one: a, and b moved by shift.
TriMesh join(const TriMesh& a, const TriMesh& b, const Eigen::RowVector3d& shift) {
  TriMesh s;
  s.V.resize(a.V.rows() + b.V.rows(), 3);
  s.V << a.V, (b.V.rowwise() + shift);
  s.F.resize(a.F.rows() + b.F.rows(), 3);
  s.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  return s;
}

// The grid's mesh optimized: valid, with a least scaled Jacobian over 0.3.
OptimizeReport optimized(const GridHexMesh& g, const TriMesh& s) {
  HexMesh m = g.mesh;
  OptimizeReport r;
  const Status o = optimize_hex(s, g.on_surface, g.feature, g.labels, OptimizeParams{}, m, &r);
  EXPECT_TRUE(o.ok()) << o.message();
  EXPECT_EQ(r.inverted_after, 0);
  EXPECT_GT(r.min_sj_after, 0.3);
  return r;
}

}  // namespace

TEST(TriangleTree, RayHitsTheNearestTriangle) {
  const TriMesh s = uv_sphere(1.0, 32);
  const TriangleTree tree(s.V, s.F);
  const double t = tree.ray_hit(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 1, 1).normalized(), 10);
  EXPECT_NEAR(t, 1.0, 0.01);  // the tessellated unit sphere, from its centre
  EXPECT_LT(tree.ray_hit(Eigen::Vector3d(3, 0, 0), Eigen::Vector3d(1, 0, 0), 10), 0);  // pointing away
  EXPECT_LT(tree.ray_hit(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), 0.5), 0);  // too short
  const double from_outside = tree.ray_hit(Eigen::Vector3d(3, 0, 0), Eigen::Vector3d(-1, 0, 0), 10);
  EXPECT_NEAR(from_outside, 2.0, 0.01);  // the near side first
}

TEST(ExtractGrid, SphereGivesAManifoldMeshWithItsSurfaceOnTheSphere) {
  const TriMesh s = uv_sphere(1.0, 48);
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, t).ok());
  GridParams p;
  p.target_hexes = 2000;
  GridHexMesh g;
  StageStats st;
  const Status status = extract_grid(t, s, p, g, &st);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_GT(g.core_hexes, 300);
  EXPECT_GT(g.padding_hexes, 300);
  EXPECT_NEAR(static_cast<double>(g.mesh.H.rows()), 2000.0, 0.35 * 2000);
  QualityReport q;
  ASSERT_TRUE(quality_report(g.mesh, &s, QualityParams{}, q).ok());
  EXPECT_EQ(q.nonmanifold_faces, 0);
  EXPECT_EQ(q.singular_edges_boundary, 0);  // one padding layer: a closed quad surface
  EXPECT_NEAR(q.volume, 4.0 / 3.0 * M_PI, 0.08 * 4.0 / 3.0 * M_PI);
  // the outer vertices lie on the tessellated sphere
  for (Eigen::Index v = 0; v < g.mesh.V.rows(); ++v) {
    if (g.on_surface[v]) {
      EXPECT_NEAR(g.mesh.V.row(v).norm(), 1.0, 0.01);
    }
  }
  // then the optimizer leaves no inverted element, and a usable minimum
  const OptimizeReport r = optimized(g, s);
  EXPECT_GT(r.avg_sj_after, 0.85);
  RecordProperty("min_sj", std::to_string(r.min_sj_after));
  RecordProperty("avg_sj", std::to_string(r.avg_sj_after));
}

// h = (volume / N)^(1/3) alone gives more than N hexes, the padding being a layer over the
// core; the element size is corrected until the count is within tol_hexes of N.
TEST(ExtractGrid, TheCountAskedIsMetWithinItsTolerance) {
  const TriMesh s = uv_sphere(1.0, 48);
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, t).ok());
  GridParams p;
  p.target_hexes = 2000;
  p.tol_hexes = 1;
  GridHexMesh first, corrected;
  ASSERT_TRUE(extract_grid(t, s, p, first).ok());
  EXPECT_GT(first.mesh.H.rows(), 1.1 * 2000) << "the uncorrected count (measured: 2,360; corrected 2,011)";
  p.tol_hexes = 0.05;
  StageStats st;
  ASSERT_TRUE(extract_grid(t, s, p, corrected, &st).ok());
  EXPECT_NEAR(static_cast<double>(corrected.mesh.H.rows()), 2000.0, 0.05 * 2000);
  EXPECT_GT(corrected.h, first.h);
  double corrections = 0;
  for (const auto& [k, v] : st.figures)
    if (k == "h_corrections") corrections = v;
  EXPECT_GE(corrections, 1);
  RecordProperty("counts", std::to_string(first.mesh.H.rows()) + " -> " + std::to_string(corrected.mesh.H.rows()));
}

// A shifted lattice has the same element size, its vertices half an element off the centred
// one's along each axis.
TEST(ExtractGrid, AShiftedLatticeMovesTheCellsNotTheirSize) {
  const TriMesh s = uv_sphere(1.0, 48);
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, t).ok());
  GridParams p;
  p.h = 0.2;
  GridHexMesh a, b;
  ASSERT_TRUE(extract_grid(t, s, p, a).ok());
  p.shift = 0.5;
  ASSERT_TRUE(extract_grid(t, s, p, b).ok());
  EXPECT_EQ(b.h, a.h);
  auto core_vertices = [](const GridHexMesh& g) {
    std::vector<Eigen::Vector3d> v;
    for (Eigen::Index e = 0; e < g.core_hexes; ++e)
      for (int k = 0; k < 8; ++k) v.push_back(g.mesh.V.row(g.mesh.H(e, k)).transpose());
    return v;
  };
  const auto va = core_vertices(a), vb = core_vertices(b);
  ASSERT_FALSE(vb.empty());
  double nearest = 1e30;
  for (const auto& x : vb)
    for (const auto& y : va) nearest = std::min(nearest, (x - y).norm());
  EXPECT_NEAR(nearest, 0.5 * std::sqrt(3.0) * p.h, 1e-9);
}

// GridParams::split: the lattice twice as coarse, each hex split into 8.  The mesh is the coarse
// one's split: its count times 8, its base complex, its new boundary vertices on the surface
// flags, and the optimizer makes it valid; with a count asked, the count is near it.
TEST(ExtractGrid, ASplitGridIsTheCoarseGridsMeshSplit) {
  const TriMesh s = uv_sphere(1.0, 48);
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, t).ok());
  GridParams p;
  p.h = 0.4;
  GridHexMesh coarse, split;
  ASSERT_TRUE(extract_grid(t, s, p, coarse).ok());
  p.h = 0.2;
  p.split = 2;
  StageStats st;
  ASSERT_TRUE(extract_grid(t, s, p, split, &st).ok());
  EXPECT_EQ(split.h, 0.2);
  EXPECT_EQ(split.mesh.H.rows(), 8 * coarse.mesh.H.rows());
  EXPECT_EQ(split.core_hexes, 8 * coarse.core_hexes);
  EXPECT_EQ(split.padding_hexes, 8 * coarse.padding_hexes);
  const HexTopology topo = hex_topology(split.mesh);
  ASSERT_EQ(split.on_surface.size(), static_cast<size_t>(split.mesh.V.rows()));
  for (Eigen::Index v = 0; v < split.mesh.V.rows(); ++v) EXPECT_EQ(split.on_surface[v], topo.vertex_on_boundary[v]) << v;
  QualityReport qc, qs;
  ASSERT_TRUE(quality_report(coarse.mesh, &s, QualityParams{}, qc).ok());
  ASSERT_TRUE(quality_report(split.mesh, &s, QualityParams{}, qs).ok());
  EXPECT_EQ(qs.base_complex_components, qc.base_complex_components);
  EXPECT_GT(qc.base_complex_components, 10) << "the padding's singular edges cut the coarse mesh";
  // the split spreads each padding hex's distortion over its children: measured 0.836 against
  // the coarse mesh's 0.760
  const OptimizeReport r = optimized(split, s), rc = optimized(coarse, s);
  EXPECT_GT(r.avg_sj_after, rc.avg_sj_after + 0.05);
  // With a count asked, the coarse lattice is asked for the count over 8.  On a sphere its count
  // moves by whole shells of cells (472 or 568 of the 500 asked, from h = 0.2103 to 0.2144), so
  // the 5% tolerance cannot be met here.
  p.h = 0;
  p.target_hexes = 4000;
  GridHexMesh counted;
  ASSERT_TRUE(extract_grid(t, s, p, counted).ok());
  EXPECT_NEAR(static_cast<double>(counted.mesh.H.rows()), 4000.0, 0.15 * 4000);
  EXPECT_EQ(counted.mesh.H.rows() % 8, 0);
  p.split = 9;
  EXPECT_FALSE(extract_grid(t, s, p, split).ok());
  RecordProperty("components", std::to_string(qs.base_complex_components));
}

TEST(ExtractGrid, TooLargeAnElementIsAnError) {
  const TriMesh s = uv_sphere(1.0, 16);
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, t).ok());
  GridParams p;
  p.h = 3.0;
  GridHexMesh g;
  const Status status = extract_grid(t, s, p, g);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("element size"), std::string::npos) << status.message();
}

TEST(FeatureEdges, BoxHasTwelveCreasesAndEightCorners) {
  const TriMesh b = test::box_surface(2, 1, 1);
  const FeatureEdges fe(b, 45);
  EXPECT_GE(fe.creases(), 12);  // each box edge, in one or more segments
  EXPECT_EQ(fe.corners(), 8);
  Eigen::Vector3d cp, dir;
  EXPECT_NEAR(fe.closest(Eigen::Vector3d(1, -0.5, -0.5), &cp, &dir), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR((cp - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(std::abs(dir.x()), 1, 1e-12);
  EXPECT_NEAR(fe.closest_corner(Eigen::Vector3d(2.1, 1.1, 1.1), &cp), std::sqrt(0.03), 1e-12);
  EXPECT_EQ(FeatureEdges(uv_sphere(1, 32), 45).creases(), 0) << "a smooth surface has none";
}

TEST(PatchSurface, ClosestPointsStayOnTheGivenPatches) {
  const TriMesh b = test::box_surface(2, 1, 1);
  int count = 0;
  const std::vector<int> patch = surface_patches(b, 45, count);
  ASSERT_EQ(count, 6) << "a box has six faces";
  const PatchSurface parts(b, patch, count);
  // the patch of each face, by a point on it
  auto patch_at = [&](const Eigen::Vector3d& x) {
    int f = -1;
    TriangleTree(b.V, b.F).squared_distance(x, nullptr, &f);
    return patch[f];
  };
  const int bottom = patch_at({1, 0.5, 0}), front = patch_at({1, 0, 0.5}), top = patch_at({1, 0.5, 1}),
            left = patch_at({0, 0.5, 0.5});
  // a point just above the bottom face near its front edge: restricted to the front face it goes
  // to that face (the whole-surface projection would take the bottom)
  const Eigen::Vector3d x(1, 0.05, 0.01);
  Eigen::Vector3d cp, n;
  EXPECT_NEAR(parts.closest_on_patch(front, x, &cp, &n), 0.05, 1e-12);
  EXPECT_NEAR(cp.y(), 0, 1e-12);
  EXPECT_NEAR(n.y(), -1, 1e-12) << "the front face's outward normal";
  EXPECT_NEAR(parts.closest_on_patch(bottom, x), 0.01, 1e-12);
  // the crease of a pair that meets, none for a pair that does not
  Eigen::Vector3d dir;
  EXPECT_NEAR(parts.closest_on_crease(front, bottom, x, &cp, &dir), std::hypot(0.05, 0.01), 1e-12);
  EXPECT_NEAR(cp.y(), 0, 1e-12);
  EXPECT_NEAR(cp.z(), 0, 1e-12);
  EXPECT_NEAR(std::abs(dir.x()), 1, 1e-12);
  EXPECT_TRUE(std::isinf(parts.closest_on_crease(top, bottom, x)));
  // the corner of three patches; none for three faces without a common corner
  EXPECT_NEAR(parts.closest_corner({bottom, front, left}, x, &cp), (x - Eigen::Vector3d::Zero()).norm(), 1e-12);
  EXPECT_NEAR(cp.norm(), 0, 1e-12);
  EXPECT_TRUE(std::isinf(parts.closest_corner({bottom, top, left}, x)));
  EXPECT_TRUE(std::isinf(parts.closest_on_patch(count, x))) << "an unknown patch";
}

TEST(ExtractGrid, AxisAlignedBoxKeepsItsEdgesAndCorners) {
  // the grid along x, y, z: the padding puts vertices on the box's creases and corners, and the
  // optimizer keeps them there, so the hex boundary is the box itself
  const TriMesh b = test::box_surface(2, 1, 1);
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(b, TetParams{}, t).ok());
  GridParams p;
  p.target_hexes = 1500;
  p.principal_axes = false;
  GridHexMesh g;
  ASSERT_TRUE(extract_grid(t, b, p, g).ok());
  EXPECT_GT(g.feature_vertices, 40);
  HexMesh m = g.mesh;
  OptimizeReport r;
  ASSERT_TRUE(optimize_hex(b, g.on_surface, g.feature, g.labels, OptimizeParams{}, m, &r).ok());
  EXPECT_GT(r.min_sj_after, 0.5);
  QualityReport q;
  ASSERT_TRUE(quality_report(m, &b, QualityParams{}, q).ok());
  EXPECT_NEAR(q.volume, 2.0, 1e-6) << "no edge or corner is cut";
  EXPECT_LT(q.hausdorff_permille, 1e-3);
  for (const auto& c : {Eigen::RowVector3d(0, 0, 0), Eigen::RowVector3d(2, 1, 1), Eigen::RowVector3d(2, 0, 1)})
    EXPECT_LT((m.V.rowwise() - c).rowwise().norm().minCoeff(), 1e-9) << "corner " << c;
}

TEST(ExtractGrid, KeepsOnlyTheLargestPartOfTheCore) {
  // a unit sphere and, apart from it, a small one that holds only a few grid cells: those would
  // be a floating block of hexes (six more rigid modes), so they are dropped
  auto two_spheres = [](double r2, double gap) {
    return join(uv_sphere(1.0, 32), uv_sphere(r2, 16), Eigen::RowVector3d(1 + gap + r2, 0, 0));
  };
  const TriMesh s = two_spheres(0.25, 0.2);
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, t).ok());
  GridParams p;
  p.target_hexes = 1500;
  p.tol_hexes = 1;  // the first element size's lattice, whose core has the small sphere's part
  GridHexMesh g;
  ASSERT_TRUE(extract_grid(t, s, p, g).ok());
  EXPECT_GT(g.detached_cells, 0);
  for (Eigen::Index v = 0; v < g.mesh.V.rows(); ++v) EXPECT_LT(g.mesh.V(v, 0), 1.1) << "nothing of the small sphere";
  // two equal spheres: dropping either would lose half the volume, which is an error
  const TriMesh s2 = two_spheres(1.0, 0.2);
  TetMesh t2;
  ASSERT_TRUE(tetrahedralize(s2, TetParams{}, t2).ok());
  const Status st = extract_grid(t2, s2, p, g);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("falls into 2 parts, the largest holding 5"), std::string::npos) << st.message();
}

TEST(ExtractGrid, NoCoreCellBridgesAGapNarrowerThanAnElement) {
  // a unit cube and, 0.005 beyond its +x face, a 0.3 x 0.3 x 0.3 block (the element is 0.1):
  // grid cells with every corner inside one or the other straddle the gap; they are cut, so the
  // block's cells lie apart from the cube's and are dropped, and no hex spans the gap
  const double gap = 0.005;
  const TriMesh s = join(test::box_surface(1, 1, 1), test::box_surface(0.3, 0.3, 0.3), Eigen::RowVector3d(1 + gap, 0.35, 0.35));
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, t).ok());
  GridParams p;
  p.h = 0.1;
  p.principal_axes = false;
  GridHexMesh g;
  const Status st = extract_grid(t, s, p, g);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_GT(g.cut_cells, 0);
  EXPECT_GT(g.detached_cells, 0);
  for (Eigen::Index v = 0; v < g.mesh.V.rows(); ++v) EXPECT_LT(g.mesh.V(v, 0), 1 + gap / 2) << "vertex " << v << " beyond the gap";
}

// The closing of the core's concave steps (GridParams::fill_outside), on a torus whose tube is
// about six elements across: the grid's core is a staircase round the tube.  Filled cells reach
// at most fill_outside elements out, and their corners are pulled back in, so every vertex
// off the surface stays inside the torus; the padding over the closed core is more regular, and
// the optimized mesh's average scaled Jacobian is higher than without the closing.
TEST(ExtractGrid, ClosingTheCoresConcaveStepsRaisesTheAverage) {
  const double R = 1.0, r = 0.3;
  const TriMesh s = test::torus(R, r, 96, 32);
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, t).ok());
  double average[2] = {0, 0};
  for (const int fill : {0, 1}) {
    SCOPED_TRACE(fill ? "closed" : "as selected");
    GridParams p;
    p.target_hexes = 1500;
    p.fill_outside = fill ? 0.2 : -1;
    GridHexMesh g;
    const Status st = extract_grid(t, s, p, g);
    ASSERT_TRUE(st.ok()) << st.message();
    if (!fill) {
      EXPECT_EQ(g.filled_cells, 0);
      EXPECT_EQ(g.pulled_in, 0);
    } else {
      EXPECT_GT(g.filled_cells, 0);
      EXPECT_GE(g.pulled_in, g.filled_cells / 4);
    }
    // depth below the torus surface of every vertex off it (the tube's radius minus the
    // distance to its centre circle)
    double least = 1e9;
    for (Eigen::Index v = 0; v < g.mesh.V.rows(); ++v) {
      if (g.on_surface[v]) continue;
      const Eigen::Vector3d x = g.mesh.V.row(v).transpose();
      const double ring = std::hypot(x.x(), x.y()) - R;
      least = std::min(least, r - std::hypot(ring, x.z()));
    }
    EXPECT_GT(least, 0.03 * g.h) << "a core vertex outside or on the surface";
    RecordProperty(fill ? "closed_least_depth_h" : "least_depth_h", std::to_string(least / g.h));
    const OptimizeReport o = optimized(g, s);
    average[fill] = o.avg_sj_after;
    RecordProperty(fill ? "closed_avg_sj" : "avg_sj", std::to_string(o.avg_sj_after));
    RecordProperty(fill ? "closed_filled_cells" : "filled_cells", std::to_string(g.filled_cells));
  }
  EXPECT_GT(average[1], average[0] + 0.005);
}
