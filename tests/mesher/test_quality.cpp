#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "hexmag/hex_topology.h"
#include "hexmag/quality.h"
#include "test_util.h"

using namespace hexmag;

namespace {

Eigen::Matrix<double, 8, 3> unit_cube() {
  Eigen::Matrix<double, 8, 3> X;
  X << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  return X;
}

// A regular k-gon split into k quads around its centre, each quad subdivided n x n, extruded
// into `layers` layers of unit height.  The vertical edges at the centre are interior edges of
// valence k; every other interior edge is regular.
HexMesh fan_prism(int k, int n, int layers) {
  std::vector<Eigen::Vector2d> pts;
  std::map<std::pair<long, long>, int> index;
  auto vid = [&](const Eigen::Vector2d& p) {
    const std::pair<long, long> key(std::lround(p.x() * 1e6), std::lround(p.y() * 1e6));
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    pts.push_back(p);
    return index[key] = static_cast<int>(pts.size()) - 1;
  };
  std::vector<std::array<int, 4>> quads;
  const double pi = std::acos(-1.0);
  auto corner = [&](int i) {
    return Eigen::Vector2d(std::cos(2 * pi * i / k), std::sin(2 * pi * i / k));
  };
  for (int s = 0; s < k; ++s) {
    // quad: centre, mid(s-1,s)... use centre, midpoint to previous corner, corner, midpoint to next
    const Eigen::Vector2d c(0, 0), a = 0.5 * (corner(s) + corner(s + 1)), b = corner(s + 1),
                          d = 0.5 * (corner(s + 1) + corner(s + 2));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        auto P = [&](double u, double v) {
          return Eigen::Vector2d((1 - u) * (1 - v) * c + u * (1 - v) * a + u * v * b + (1 - u) * v * d);
        };
        const double u0 = double(i) / n, u1 = double(i + 1) / n, v0 = double(j) / n, v1 = double(j + 1) / n;
        quads.push_back({vid(P(u0, v0)), vid(P(u1, v0)), vid(P(u1, v1)), vid(P(u0, v1))});
      }
  }
  const int np = static_cast<int>(pts.size());
  HexMesh m;
  m.V.resize(np * (layers + 1), 3);
  for (int l = 0; l <= layers; ++l)
    for (int i = 0; i < np; ++i) m.V.row(l * np + i) << pts[i].x(), pts[i].y(), l;
  m.H.resize(static_cast<Eigen::Index>(quads.size()) * layers, 8);
  int h = 0;
  for (int l = 0; l < layers; ++l)
    for (const auto& q : quads)
      m.H.row(h++) << q[0] + l * np, q[1] + l * np, q[2] + l * np, q[3] + l * np,
          q[0] + (l + 1) * np, q[1] + (l + 1) * np, q[2] + (l + 1) * np, q[3] + (l + 1) * np;
  return m;
}

HexMesh join(const HexMesh& a, const HexMesh& b) {
  HexMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.H.resize(a.H.rows() + b.H.rows(), 8);
  m.H << a.H, (b.H.array() + static_cast<int>(a.V.rows())).matrix();
  return m;
}

QualityReport report(const HexMesh& m, const TriMesh* ref = nullptr) {
  QualityReport r;
  EXPECT_TRUE(quality_report(m, ref, QualityParams{}, r).ok());
  return r;
}

}  // namespace

TEST(ScaledJacobian, UnitCubeIsOne) { EXPECT_NEAR(hex_scaled_jacobian(unit_cube()), 1.0, 1e-15); }

TEST(ScaledJacobian, ShearedHexIsCosineOfShear) {
  // x += s z: every corner triple and the centre axes give 1 / sqrt(1 + s^2).
  for (double s : {0.25, 1.0, 3.0}) {
    Eigen::Matrix<double, 8, 3> X = unit_cube();
    X.col(0) += s * X.col(2);
    EXPECT_NEAR(hex_scaled_jacobian(X), 1.0 / std::sqrt(1 + s * s), 1e-14) << "shear " << s;
  }
}

TEST(ScaledJacobian, TaperedHexAnalytic) {
  // Bottom square of side 2, top square of side 1, height 1: every corner's triple gives
  // 1 / |(0.5, 0.5, 1)| = sqrt(2/3); the centre axes are orthogonal (value 1).
  Eigen::Matrix<double, 8, 3> X;
  X << -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0, -0.5, -0.5, 1, 0.5, -0.5, 1, 0.5, 0.5, 1, -0.5, 0.5, 1;
  EXPECT_NEAR(hex_scaled_jacobian(X), std::sqrt(2.0 / 3.0), 1e-14);
}

TEST(ScaledJacobian, DegenerateEdgeCountsZero) {
  Eigen::Matrix<double, 8, 3> X = unit_cube();
  X.row(5) = X.row(4);  // collapsed edge 4-5: Verdict gives that corner 0
  EXPECT_EQ(hex_scaled_jacobian(X), 0.0);
}

TEST(ScaledJacobian, InvertedHexIsNegative) {
  Eigen::Matrix<double, 8, 3> X = unit_cube();
  X.col(0) *= -1.0;  // mirror image: every corner triple left-handed
  EXPECT_NEAR(hex_scaled_jacobian(X), -1.0, 1e-15);
  Eigen::Matrix<double, 8, 3> Y = unit_cube();
  Y.row(6) << -0.5, -0.5, -0.5;  // one corner pushed through the opposite one
  EXPECT_LT(hex_scaled_jacobian(Y), 0.0);
}

TEST(ScaledJacobian, InvariantUnderScaleAndRotation) {
  Eigen::Matrix<double, 8, 3> X = unit_cube();
  X.row(6) << 1.3, 0.9, 1.2;
  X.row(1) << 1.1, -0.2, 0.1;
  const double ref = hex_scaled_jacobian(X);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (double s : {1e-3, 1e3}) {
    Eigen::Matrix<double, 8, 3> Y = (s * X * R.transpose()).rowwise() + Eigen::RowVector3d(5, -2, 7);
    EXPECT_NEAR(hex_scaled_jacobian(Y), ref, 1e-12);
  }
}

TEST(ScaledJacobian, TheDeterminantsAVertexDoesNotMoveStayAsTheyAre) {
  // The split raise_worst_hexes relies on: the determinants outside
  // hex_determinants_moved_by(k) do not depend on vertex k, and both parts together give the
  // scaled Jacobian exactly.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix<double, 8, 3> X = unit_cube();
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < 3; ++j) X(i, j) += u(rng);
    const double sj = hex_scaled_jacobian(X);
    for (int k = 0; k < 8; ++k) {
      const unsigned moved = hex_determinants_moved_by(k);
      EXPECT_EQ(__builtin_popcount(moved), 5) << "its corner, three neighbours and the centre";
      const double kept = hex_scaled_jacobian_of(X, 0x1ffu & ~moved);
      EXPECT_EQ(std::min(kept, hex_scaled_jacobian_of(X, moved)), sj);
      Eigen::Matrix<double, 8, 3> Y = X;
      Y.row(k) += Eigen::RowVector3d(u(rng), u(rng), u(rng));
      EXPECT_EQ(hex_scaled_jacobian_of(Y, 0x1ffu & ~moved), kept) << "vertex " << k;
      EXPECT_NE(hex_scaled_jacobian_of(Y, moved), hex_scaled_jacobian_of(X, moved)) << "vertex " << k;
    }
  }
  EXPECT_EQ(hex_scaled_jacobian_of(unit_cube(), 0), std::numeric_limits<double>::max());
}

TEST(QualityReport, StructuredGrid) {
  const QualityReport r = report(test::grid(3, 3, 3, 3, 3, 3));
  EXPECT_EQ(r.hex_count, 27);
  EXPECT_EQ(r.inverted_count, 0);
  EXPECT_NEAR(r.min_scaled_jacobian, 1.0, 1e-14);
  EXPECT_NEAR(r.avg_scaled_jacobian, 1.0, 1e-14);
  EXPECT_EQ(r.singular_edges_interior, 0);
  // The 12 box edges, 3 mesh edges each, have valence 1: boundary-singular by the literature's
  // definition (valence != 2), as HexaLab counts them.
  EXPECT_EQ(r.singular_edges_boundary, 36);
  EXPECT_EQ(r.boundary_valence.at(1), 36);
  EXPECT_EQ(r.singular_curves, 12);  // one per box edge; three meet at each box corner
  EXPECT_EQ(r.base_complex_components, 1);
  EXPECT_NEAR(r.volume, 27.0, 1e-12);
  EXPECT_NEAR(r.edge_min, 1.0, 1e-14);
  EXPECT_NEAR(r.edge_max, 1.0, 1e-14);
  EXPECT_EQ(r.sj_histogram.back(), 27);
}

TEST(QualityReport, SaysWhichHexIsWorstAndWhere) {
  HexMesh m = test::grid(3, 3, 3, 3, 3, 3);
  Eigen::Index corner = 0;  // the box corner at the origin: a vertex of one hex only
  (m.V.rowwise().squaredNorm()).minCoeff(&corner);
  ASSERT_EQ(m.V.row(corner).squaredNorm(), 0.0);
  m.V.row(corner) << 0.3, 0.2, 0.1;
  const QualityReport r = report(m);
  ASSERT_LT(r.min_scaled_jacobian, 0.99);
  const Eigen::VectorXd sj = scaled_jacobian(m);
  EXPECT_EQ(sj[r.worst_hex], r.min_scaled_jacobian);
  EXPECT_TRUE((m.H.row(r.worst_hex).array() == static_cast<int>(corner)).any()) << "the hex at the moved corner";
  EXPECT_NEAR((r.worst_hex_at - Eigen::Vector3d(0.5 + 0.3 / 8, 0.5 + 0.2 / 8, 0.5 + 0.1 / 8)).norm(), 0.0, 1e-14);
}

TEST(QualityReport, Valence3And5InteriorEdges) {
  const HexMesh m = join(fan_prism(3, 1, 1), fan_prism(5, 1, 1));
  const QualityReport r = report(m);
  EXPECT_EQ(r.singular_edges_interior, 2);
  EXPECT_EQ(r.interior_valence.at(3), 1);
  EXPECT_EQ(r.interior_valence.at(5), 1);
  // Boundary: vertical edges at polygon corners (valence 1) and the polygon's outline edges on the
  // top and bottom (valence 1): 3 + 12 for the triangle, 5 + 20 for the pentagon.
  EXPECT_EQ(r.singular_edges_boundary, 40);
  EXPECT_EQ(r.base_complex_components, 3 + 5);
  EXPECT_EQ(r.inverted_count, 0);
}

TEST(QualityReport, BaseComplexOfSubdividedFans) {
  // Each fan prism, subdivided 2 x 2 and two layers high, still falls into one block per sector:
  // the sheets from the singular axis run straight along the spokes to the boundary.
  EXPECT_EQ(report(fan_prism(3, 2, 2)).base_complex_components, 3);
  EXPECT_EQ(report(fan_prism(5, 3, 2)).base_complex_components, 5);
  EXPECT_EQ(report(fan_prism(4, 2, 2)).base_complex_components, 1);  // a plain grid: no singularity
  EXPECT_EQ(report(fan_prism(3, 2, 2)).singular_curves, 1 + 3 + 2 * 3);
}

// Splitting hexes makes no singular edge: the base complex of a split mesh is its coarse mesh's
// (GridParams::split rests on this), while the singular edges are split with their hexes.
TEST(QualityReport, SplittingKeepsTheBaseComplex) {
  const HexMesh coarse = join(fan_prism(3, 1, 1), fan_prism(5, 1, 1));
  const QualityReport c = report(coarse);
  for (const int k : {2, 3}) {
    const QualityReport f = report(split_hexes(coarse, k).mesh);
    EXPECT_EQ(f.base_complex_components, c.base_complex_components) << "k = " << k;
    EXPECT_EQ(f.singular_edges_interior, k * c.singular_edges_interior) << "k = " << k;
    EXPECT_EQ(f.interior_valence.at(3), k);
    EXPECT_EQ(f.interior_valence.at(5), k);
    EXPECT_EQ(f.hex_count, k * k * k * c.hex_count);
    EXPECT_EQ(f.inverted_count, 0);
  }
}

TEST(QualityReport, LShapeHasThreeBlocks) {
  // 2 x 2 blocks of 2^3 hexes with one block removed: the concave edge (boundary valence 3) starts
  // two sheets that cut the L into three boxes.
  HexMesh g = test::grid(4, 4, 2, 4, 4, 2);
  std::vector<int> keep;
  for (int h = 0; h < g.H.rows(); ++h) {
    const Eigen::RowVector3d c = (g.V.row(g.H(h, 0)) + g.V.row(g.H(h, 6))) / 2;
    if (!(c.x() > 2 && c.y() > 2)) keep.push_back(h);
  }
  HexMesh l;
  l.V = g.V;
  l.H.resize(static_cast<Eigen::Index>(keep.size()), 8);
  for (size_t i = 0; i < keep.size(); ++i) l.H.row(i) = g.H.row(keep[i]);
  const QualityReport r = report(l);
  EXPECT_EQ(r.boundary_valence.at(3), 2);
  EXPECT_EQ(r.base_complex_components, 3);
  EXPECT_NEAR(r.volume, 24.0, 1e-12);
}

TEST(QualityReport, RejectsEmptyAndOutOfRange) {
  QualityReport r;
  HexMesh empty;
  EXPECT_FALSE(quality_report(empty, nullptr, QualityParams{}, r).ok());
  HexMesh bad = test::grid(1, 1, 1);
  bad.H(0, 3) = 99;
  EXPECT_FALSE(quality_report(bad, nullptr, QualityParams{}, r).ok());
}

TEST(Hausdorff, SurfaceAgainstItselfIsZero) {
  const TriMesh s = test::box_surface(2, 1, 1);
  const auto [ab, ba] = hausdorff_distance(s, s, 0.01);
  EXPECT_EQ(ab, 0.0);
  EXPECT_EQ(ba, 0.0);
}

TEST(Hausdorff, ShiftedCopyGivesTheShift) {
  const TriMesh a = test::box_surface(1, 1, 1);
  for (double d : {0.01, 0.05, 0.2}) {
    TriMesh b = a;
    b.V.col(0).array() += d;
    const auto [ab, ba] = hausdorff_distance(a, b, 0.01);
    EXPECT_NEAR(ab, d, 1e-12);
    EXPECT_NEAR(ba, d, 1e-12);
  }
}

TEST(Hausdorff, SaysWhereEachDirectionIsLargest) {
  const TriMesh a = test::box_surface(1, 1, 1);
  TriMesh b = a;
  const double xmax = a.V.col(0).maxCoeff();
  for (Eigen::Index v = 0; v < b.V.rows(); ++v)
    if (b.V(v, 0) == xmax) b.V(v, 0) += 0.2;  // b stretched along +x by 0.2
  std::array<Eigen::Vector3d, 2> at;
  const auto [ab, ba] = hausdorff_distance(a, b, 0.01, &at);
  EXPECT_NEAR(ab, 0.2, 1e-12);
  EXPECT_NEAR(ba, 0.2, 1e-12);
  EXPECT_NEAR(at[0][0], xmax, 1e-12);        // on a's +x face
  EXPECT_NEAR(at[1][0], xmax + 0.2, 1e-12);  // on b's +x face
}

TEST(Hausdorff, HexGridBoundaryFitsItsBox) {
  const HexMesh g = test::grid(3, 2, 4, 1.5, 1.0, 2.0);
  const TriMesh box = test::box_surface(1.5, 1.0, 2.0);
  const QualityReport r = report(g, &box);
  ASSERT_TRUE(r.has_hausdorff);
  EXPECT_LT(r.hausdorff_permille, 1e-9);
  TriMesh shifted = box;
  shifted.V.col(2).array() += 0.02;
  const QualityReport s = report(g, &shifted);
  EXPECT_NEAR(s.hausdorff_permille, 1000 * 0.02 / std::sqrt(1.5 * 1.5 + 1 + 4), 1e-9);
}

// The volume the reference encloses, and the mesh's share of it: 1 for a grid filling its box,
// 1.1 for one 10% taller, 0.5 against a box twice as wide, whichever way the box's triangles turn.
TEST(QualityReport, VolumeRatioToTheReference) {
  const HexMesh g = test::grid(3, 2, 4, 1.5, 1.0, 2.0);
  const TriMesh box = test::box_surface(1.5, 1.0, 2.0);
  const QualityReport r = report(g, &box);
  EXPECT_NEAR(r.reference_volume, 3.0, 1e-12);
  EXPECT_NEAR(r.volume_ratio, 1.0, 1e-12);
  const HexMesh tall = test::grid(2, 2, 2, 1.0, 1.0, 1.1);
  const TriMesh unit = test::box_surface(1, 1, 1);
  EXPECT_NEAR(report(tall, &unit).volume_ratio, 1.1, 1e-12);
  TriMesh wide = test::box_surface(3.0, 1.0, 2.0);
  wide.F.col(1).swap(wide.F.col(2));  // inward
  const QualityReport w = report(g, &wide);
  EXPECT_NEAR(w.reference_volume, 6.0, 1e-12);
  EXPECT_NEAR(w.volume_ratio, 0.5, 1e-12);
  EXPECT_EQ(report(g).volume_ratio, 0) << "no reference, no ratio";
}

// A 3 x 3 x 1 grid without its middle hex is a ring: its boundary has one handle.  Against a
// reference of another genus, genus_change says which way it went.
TEST(QualityReport, GenusOfTheBoundary) {
  const HexMesh g = test::grid(3, 3, 1);
  const TriMesh box = test::box_surface();
  const QualityReport full = report(g, &box);
  EXPECT_EQ(full.boundary_genus, 0);
  EXPECT_EQ(full.reference_genus, 0);
  EXPECT_EQ(genus_change(full), "");
  HexMesh ring = g;
  int k = 0;
  for (Eigen::Index e = 0; e < g.H.rows(); ++e)
    if (e != 4) ring.H.row(k++) = g.H.row(e);  // hex (1, 1, 0) of the grid's x-fastest order
  ring.H.conservativeResize(k, 8);
  QualityReport r = report(ring, &box);
  EXPECT_EQ(r.boundary_genus, 1);
  EXPECT_EQ(r.reference_genus, 0);
  EXPECT_NE(genus_change(r).find("genus 1, the input 0: 1 handle more"), std::string::npos) << genus_change(r);
  r.reference_genus = 3;  // as the elephant, its handles lost
  EXPECT_NE(genus_change(r).find("genus 1, the input 3: 2 handles thinner than the elements closed or cut"), std::string::npos)
      << genus_change(r);
  EXPECT_EQ(report(ring).reference_genus, -1) << "no reference, no genus of it";
  EXPECT_EQ(report(ring).boundary_genus, 1);
}

// Hex by hex: a grid 10% taller than its box is off the box by 0.1 on the top hexes' boundary
// faces (their top and the parts of their sides above the box), on none of the bottom ones.
TEST(Hausdorff, SurfaceDistanceSaysWhichHexesMissTheSurface) {
  const HexMesh g = test::grid(2, 2, 2, 1.0, 1.0, 1.1);
  const TriMesh box = test::box_surface(1, 1, 1);
  const QualityReport r = report(g, &box);
  ASSERT_EQ(r.surface_distance.size(), g.H.rows());
  const double top = 1000 * 0.1 / std::sqrt(3.0);
  for (Eigen::Index e = 0; e < g.H.rows(); ++e) {
    double z = 0;
    for (int k = 0; k < 8; ++k) z += g.V(g.H(e, k), 2) / 8;
    if (z > 0.55) {
      EXPECT_NEAR(r.surface_distance[e], top, 1e-9) << e;
    } else {
      EXPECT_LT(r.surface_distance[e], 1e-9) << e;
    }
  }
  EXPECT_EQ(r.hexes_off_surface, 4);
  EXPECT_NEAR(r.hausdorff_mesh_to_ref, top, 1e-9);
  EXPECT_TRUE(report(g).surface_distance.size() == 0) << "no reference, no distances";
}
