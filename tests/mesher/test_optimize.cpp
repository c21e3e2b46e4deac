#include <gtest/gtest.h>

#include <random>

#include "hexmag/aabb.h"
#include "hexmag/extract_grid.h"
#include "hexmag/optimize.h"
#include "hexmag/quality.h"
#include "hexmag/shapes.h"
#include "hexmag/tetrahedralize.h"
#include "test_util.h"

using namespace hexmag;

namespace {

std::vector<char> boundary_of_unit_grid(const HexMesh& m, bool with_bottom = true) {
  std::vector<char> b(m.V.rows(), 0);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      b[i] = b[i] || (m.V(i, k) < 1e-12 && (with_bottom || k != 2)) || m.V(i, k) > m.V.col(k).maxCoeff() - 1e-12;
  return b;
}

Eigen::Vector3d same_place(Eigen::Index, const Eigen::Vector3d& x) { return x; }

// A 5 x 5 x 5 unit grid whose interior vertices are moved at random by up to 0.2 of an element.
HexMesh shaken_grid(std::vector<char>& held) {
  HexMesh m = test::grid(5, 5, 5);
  held = boundary_of_unit_grid(m);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if (!held[v]) m.V.row(v) += Eigen::RowVector3d(u(rng), u(rng), u(rng));
  return m;
}

// The padded grid mesh of about 2,000 hexes in the sphere s.
void sphere_grid(const TriMesh& s, GridHexMesh& g) {
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, t).ok());
  GridParams gp;
  gp.target_hexes = 2000;
  gp.tol_hexes = 1;  // the first lattice, whose figures the tests below quote
  ASSERT_TRUE(extract_grid(t, s, gp, g).ok());
}

// The index of the vertex at x (-1 if none).
Eigen::Index vertex_at(const HexMesh& m, const Eigen::RowVector3d& x) {
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if ((m.V.row(v) - x).norm() < 1e-12) return v;
  return -1;
}

// Feature flags of a grid of the unit cube: 1 on its edges, 2 at its corners.
std::vector<char> unit_cube_features(const HexMesh& m) {
  std::vector<char> feature(m.V.rows(), 0);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    int sides = 0;
    for (int k = 0; k < 3; ++k) sides += m.V(v, k) < 1e-12 || m.V(v, k) > 1 - 1e-12;
    if (sides >= 2) feature[v] = static_cast<char>(sides - 1);
  }
  return feature;
}

}  // namespace

TEST(WorstHexes, AMisplacedInteriorVertexGoesBackToTheRegularGrid) {
  HexMesh m = test::grid(2, 2, 2);
  const Eigen::Index centre = 1 + 3 * (1 + 3 * 1);
  m.V.row(centre) += Eigen::RowVector3d(0.1, 0.075, -0.05);
  const std::vector<char> held = boundary_of_unit_grid(m);
  ASSERT_LT(scaled_jacobian(m).minCoeff(), 0.9);
  WorstParams p;  // every hex under 0.95 (the default 0.5 would leave this mesh as it is)
  p.below = 0.95;
  Eigen::VectorXd sj;
  const long long moves = raise_worst_hexes(m, held, Eigen::VectorXd::Constant(m.V.rows(), 0.5), same_place, Slide{}, p, sj);
  EXPECT_GT(moves, 0);
  EXPECT_GT(sj.minCoeff(), 0.97);
  EXPECT_LT((m.V.row(centre) - Eigen::RowVector3d(0.5, 0.5, 0.5)).norm(), 0.02);
  EXPECT_LT((sj - scaled_jacobian(m)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(WorstHexes, ASurfaceVertexSlidesInItsPlane) {
  HexMesh m = test::grid(2, 2, 1);
  const Eigen::Index centre = 1 + 3 * 1;  // the middle of the bottom face z = 0
  m.V.row(centre) += Eigen::RowVector3d(0.15, -0.1, 0);
  std::vector<char> held = boundary_of_unit_grid(m, false);
  held[centre] = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) ASSERT_EQ(held[v], v != centre);
  Slide slide{Eigen::MatrixX3d::Zero(m.V.rows(), 3), Eigen::MatrixX3d::Zero(m.V.rows(), 3), {}};
  slide.n1.row(centre) << 0, 0, 1;
  const auto onto_plane = [](Eigen::Index, const Eigen::Vector3d& x) { return Eigen::Vector3d(x.x(), x.y(), 0.0); };
  ASSERT_LT(scaled_jacobian(m).minCoeff(), 0.9);
  WorstParams p;
  p.below = 0.95;
  Eigen::VectorXd sj;
  raise_worst_hexes(m, held, Eigen::VectorXd::Constant(m.V.rows(), 0.5), onto_plane, slide, p, sj);
  EXPECT_EQ(m.V(centre, 2), 0.0);
  EXPECT_GT(sj.minCoeff(), 0.97);
  EXPECT_LT((m.V.row(centre) - Eigen::RowVector3d(0.5, 0.5, 0)).norm(), 0.02);
}

TEST(WorstHexes, NeverLowersTheMinimumAndTheSecondPhaseRaisesTheMean) {
  std::vector<char> held;
  const HexMesh start = shaken_grid(held);
  const Eigen::VectorXd sj0 = scaled_jacobian(start);
  ASSERT_GT(sj0.minCoeff(), 0);
  ASSERT_LT(sj0.minCoeff(), 0.8);
  const Eigen::VectorXd size = Eigen::VectorXd::Constant(start.V.rows(), 0.2);
  WorstParams first;  // the least only
  first.below = 0.9;
  first.mean_sweeps = 0;
  WorstParams both = first;
  both.mean_sweeps = 3;
  both.mean_below = 0.99;
  HexMesh a = start, b = start;
  Eigen::VectorXd sa, sb;
  raise_worst_hexes(a, held, size, same_place, Slide{}, first, sa);
  raise_worst_hexes(b, held, size, same_place, Slide{}, both, sb);
  EXPECT_GT(sa.minCoeff(), sj0.minCoeff() + 0.1);
  EXPECT_GE(sb.minCoeff(), sa.minCoeff());  // the second phase keeps the first one's minimum
  EXPECT_GT(sb.mean(), sa.mean() + 1e-3);
  for (Eigen::Index v = 0; v < start.V.rows(); ++v) {
    if (held[v]) {
      ASSERT_EQ((b.V.row(v) - start.V.row(v)).norm(), 0.0);
    }
  }
  // deterministic
  HexMesh c = start;
  Eigen::VectorXd sc;
  raise_worst_hexes(c, held, size, same_place, Slide{}, both, sc);
  EXPECT_EQ((c.V - b.V).norm(), 0.0);
}

TEST(WorstHexes, NoSweepsMovesNothing) {
  std::vector<char> held;
  HexMesh m = shaken_grid(held);
  const HexMesh start = m;
  WorstParams none;
  none.sweeps = 0;
  Eigen::VectorXd sj;
  EXPECT_EQ(raise_worst_hexes(m, held, Eigen::VectorXd::Constant(m.V.rows(), 0.2), same_place, Slide{}, none, sj), 0);
  EXPECT_EQ((m.V - start.V).norm(), 0.0);
}

// In the optimizer, on a padded grid of a sphere: the search raises the minimum and keeps the
// average, the surface vertices on the surface.
TEST(WorstHexes, RaisesTheMinimumOfASpheresGridMesh) {
  const TriMesh s = uv_sphere(1.0, 48);
  GridHexMesh g;
  ASSERT_NO_FATAL_FAILURE(sphere_grid(s, g));
  OptimizeParams off, on;
  on.worst.sweeps = 10;
  on.worst.below = 0.6;  // the sphere's least hex is over the default 0.5
  HexMesh a = g.mesh, b = g.mesh;
  OptimizeReport ra, rb;
  ASSERT_TRUE(optimize_hex(s, g.on_surface, g.feature, g.labels, off, a, &ra).ok());
  ASSERT_TRUE(optimize_hex(s, g.on_surface, g.feature, g.labels, on, b, &rb).ok());
  EXPECT_EQ(ra.worst_moves, 0);
  EXPECT_GT(rb.worst_moves, 0);
  EXPECT_EQ(rb.inverted_after, 0);
  EXPECT_GT(rb.min_sj_after, ra.min_sj_after + 0.03);  // measured: 0.573 -> 0.632
  EXPECT_GT(rb.avg_sj_after, ra.avg_sj_after - 0.005);  // 0.877 -> 0.886
  const TriangleTree tree(s.V, s.F);
  for (Eigen::Index v = 0; v < b.V.rows(); ++v) {
    if (g.on_surface[v]) {
      ASSERT_LT(tree.squared_distance(b.V.row(v).transpose()), 1e-18) << v;
    }
  }
  RecordProperty("min_sj", std::to_string(ra.min_sj_after) + " -> " + std::to_string(rb.min_sj_after));
  RecordProperty("avg_sj", std::to_string(ra.avg_sj_after) + " -> " + std::to_string(rb.avg_sj_after));
}

// A surface vertex pushed along the sphere past its neighbour folds its boundary quads, which no
// move of the interior undoes.  With the surface held at first (as for the polycube's mesh), the
// untangling whose surface vertices slide without projection undoes it; the rescue search is
// then not tried, and the mesh is the same as without it.  (Where that untangling fails, the
// rescue's result is kept only if better: the magnified bear's polycube mesh, bench/README.md.)
TEST(WorstHexes, TheRescueIsOnlyAFallback) {
  const TriMesh s = uv_sphere(1.0, 48);
  GridHexMesh g;
  ASSERT_NO_FATAL_FAILURE(sphere_grid(s, g));
  OptimizeParams held;
  held.slide_rounds = 0;
  HexMesh start = g.mesh;
  ASSERT_TRUE(optimize_hex(s, g.on_surface, g.feature, g.labels, held, start).ok());
  // the surface vertex nearest (0, 0, 1) goes 0.6 of an edge beyond its nearest surface neighbour
  Eigen::Index v = -1, w = -1;
  for (Eigen::Index i = 0; i < start.V.rows(); ++i)
    if (g.on_surface[i] && (v < 0 || start.V(i, 2) > start.V(v, 2))) v = i;
  for (Eigen::Index i = 0; i < start.V.rows(); ++i)
    if (g.on_surface[i] && i != v &&
        (w < 0 || (start.V.row(i) - start.V.row(v)).norm() < (start.V.row(w) - start.V.row(v)).norm()))
      w = i;
  ASSERT_GE(w, 0);
  start.V.row(v) = (start.V.row(w) + 0.6 * (start.V.row(w) - start.V.row(v))).normalized();
  const long long folded = (scaled_jacobian(start).array() <= 0).count();
  ASSERT_GT(folded, 0);
  OptimizeParams off = held;
  off.rescue.sweeps = 0;
  HexMesh a = start, b = start;
  OptimizeReport ra, rb;
  ASSERT_TRUE(optimize_hex(s, g.on_surface, g.feature, g.labels, held, a, &ra).ok());
  ASSERT_TRUE(optimize_hex(s, g.on_surface, g.feature, g.labels, off, b, &rb).ok());
  EXPECT_EQ(ra.inverted_before, folded);
  EXPECT_EQ(ra.unprojected_rounds, 1);
  EXPECT_EQ(ra.rescue_moves, 0);
  EXPECT_EQ((a.V - b.V).norm(), 0.0);
  EXPECT_GT(ra.min_sj_after, 0.5);  // measured 0.589
}

// A slab one hex thick whose top middle vertex is put onto the bottom face: its four hexes are
// flat or inverted, and since every vertex slides on the face it lies on, no untangling or
// search can lift it.  The rescue is tried where few hexes are left inverted, gives up after a
// round that leaves as many, and is not tried where more are left than rescue_max_inverted.
TEST(WorstHexes, TheRescueIsTriedOnlyOnAFewInvertedHexes) {
  const TriMesh s = test::box_surface(1, 1, 0.25);
  HexMesh start = test::grid(4, 4, 1, 1, 1, 0.25);
  const std::vector<char> on_surface(start.V.rows(), 1);
  const Eigen::Index top_middle = 2 + 5 * 2 + 25;
  ASSERT_NEAR(start.V(top_middle, 2), 0.25, 1e-12);
  start.V.row(top_middle) << 0.45, 0.5, -0.1;
  OptimizeParams p;
  p.slide_rounds = 1;
  HexMesh a = start, b = start;
  OptimizeReport ra, rb;
  EXPECT_FALSE(optimize_hex(s, on_surface, {}, SurfaceLabels{}, p, a, &ra).ok());
  ASSERT_EQ(ra.unprojected_rounds, 1);
  ASSERT_GT(ra.unprojected_inverted, 0);
  ASSERT_LE(ra.unprojected_inverted, p.rescue_max_inverted);
  EXPECT_EQ(ra.rescue_rounds, 1) << ra.unprojected_inverted << " " << ra.inverted_after;  // as many left: no second round
  EXPECT_GT(ra.inverted_after, 0);
  EXPECT_LE(ra.inverted_after, ra.unprojected_inverted);  // kept only if no worse
  p.rescue_max_inverted = ra.unprojected_inverted - 1;
  EXPECT_FALSE(optimize_hex(s, on_surface, {}, SurfaceLabels{}, p, b, &rb).ok());
  EXPECT_EQ(rb.unprojected_inverted, ra.unprojected_inverted);
  EXPECT_EQ(rb.rescue_rounds, 0);
  EXPECT_EQ(rb.inverted_after, ra.inverted_after);
}

TEST(OptimizeGiveUp, AnAttemptThatStallsIsGivenUpAfterTheSecondRound) {
  // Two parts: a plate whose vertices all lie on its box, six top vertices pushed through it
  // (their 24 hexes cannot come back: every vertex is on the surface), and a free 4 x 4 x 4
  // grid beside it, 14 of its interior vertices pushed 0.3 of an element (44 hexes inverted,
  // which untangle).  The first round frees the grid, so more than half of the inverted hexes;
  // the second frees none of the plate's, more than twice rescue_max_inverted are left, and
  // the attempt is given up there.  Without give_up_fraction it goes on to the end, and fails.
  const TriMesh s = test::box_surface(3, 3, 0.25);
  const HexMesh plate = test::grid(12, 12, 1, 3, 3, 0.25), cube = test::grid(4, 4, 4);
  HexMesh m;
  m.V.resize(plate.V.rows() + cube.V.rows(), 3);
  m.V << plate.V, cube.V.rowwise() + Eigen::RowVector3d(10, 0, 0);
  m.H.resize(plate.H.rows() + cube.H.rows(), 8);
  m.H << plate.H, cube.H.array() + static_cast<int>(plate.V.rows());
  std::vector<char> on_surface(m.V.rows(), 0);
  std::fill(on_surface.begin(), on_surface.begin() + plate.V.rows(), 1);
  for (const auto& [i, j] : std::vector<std::pair<int, int>>{{2, 2}, {2, 6}, {2, 10}, {8, 2}, {8, 6}, {8, 10}}) {
    const Eigen::Index v = i + 13 * j + 169;  // top layer
    ASSERT_NEAR(m.V(v, 2), 0.25, 1e-12);
    m.V(v, 2) = -0.1;
  }
  for (int k = 1; k <= 3; ++k)
    for (int j = 1; j <= 3; ++j)
      for (int i = 1; i <= 3; ++i)
        if ((i + j + k) % 2 == 1) m.V(plate.V.rows() + i + 5 * j + 25 * k, 0) += 0.3;
  const long long inverted = (scaled_jacobian(m).array() <= 0).count();
  OptimizeParams p;
  p.give_up_fraction = 0.5;
  HexMesh a = m, b = m;
  OptimizeReport ra, rb;
  const Status sa = optimize_hex(s, on_surface, {}, SurfaceLabels{}, p, a, &ra);
  ASSERT_FALSE(sa.ok());
  EXPECT_EQ(ra.inverted_before, inverted);
  EXPECT_LE(ra.inverted_after_first_round, inverted / 2) << sa.message();
  EXPECT_GT(ra.inverted_after_second_round, 2 * p.rescue_max_inverted) << sa.message();
  EXPECT_EQ(ra.slide_rounds, 2);
  EXPECT_NE(sa.message().find("after the second round: given up"), std::string::npos) << sa.message();
  p.give_up_fraction = 0;
  EXPECT_FALSE(optimize_hex(s, on_surface, {}, SurfaceLabels{}, p, b, &rb).ok());
  EXPECT_EQ(rb.slide_rounds, p.slide_rounds);
  EXPECT_EQ(rb.inverted_after_second_round, -1);
  EXPECT_GT(rb.inverted_after, 0);
}

// Two vertices flagged as corners of one cube corner: the nearer holds it, the other slides on a
// crease and keeps off it (held together they made a hex with two vertices at one point).
TEST(OptimizeFeatures, OneVertexHoldsACornerTheOthersKeepOffIt) {
  HexMesh m = test::grid(4, 4, 4, 1, 1, 1);
  const TriMesh cube = test::box_surface();
  const std::vector<char> on_surface = boundary_of_unit_grid(m);
  std::vector<char> feature = unit_cube_features(m);
  const Eigen::Index corner = vertex_at(m, Eigen::RowVector3d(0, 0, 0)), next = vertex_at(m, Eigen::RowVector3d(0.25, 0, 0));
  ASSERT_GE(corner, 0);
  ASSERT_GE(next, 0);
  // the corner's neighbour on the x edge, moved within half an element of the corner and flagged
  // as a corner too
  m.V.row(next) << 0.1, 0, 0;
  feature[next] = 2;
  OptimizeReport r;
  ASSERT_TRUE(optimize_hex(cube, on_surface, feature, SurfaceLabels{}, OptimizeParams{}, m, &r).ok());
  EXPECT_FALSE(r.kept_input);  // not the fallback to what came in
  EXPECT_EQ(r.inverted_after, 0);
  EXPECT_LT(m.V.row(corner).norm(), 1e-9);  // the nearer holds the corner
  const Eigen::RowVector3d x = m.V.row(next);
  EXPECT_NEAR(x.y(), 0, 1e-9);  // the other on its crease, the x edge
  EXPECT_NEAR(x.z(), 0, 1e-9);
  EXPECT_GT(x.x(), 0.2 * 0.25);  // and off the corner
  EXPECT_GT(r.min_sj_after, 0.5);
}

// A vertex flagged as a crease vertex half a step above the x edge of a cube would be projected
// onto the vertex below it, on the edge: its quad would have three corners in a line (two on one
// point) and its hex none of its volume.  It becomes an ordinary surface vertex instead.
TEST(OptimizeFeatures, NoQuadGetsThreeCornersInALineOnACrease) {
  HexMesh m = test::grid(4, 4, 4, 1, 1, 1);
  const TriMesh cube = test::box_surface();
  const std::vector<char> on_surface = boundary_of_unit_grid(m);
  std::vector<char> feature = unit_cube_features(m);
  const Eigen::Index above = vertex_at(m, Eigen::RowVector3d(0.5, 0, 0.25));
  ASSERT_GE(above, 0);
  m.V.row(above) << 0.5, 0, 0.1;  // within half an element of the x edge (y = z = 0)
  feature[above] = 1;
  OptimizeReport r;
  ASSERT_TRUE(optimize_hex(cube, on_surface, feature, SurfaceLabels{}, OptimizeParams{}, m, &r).ok());
  EXPECT_EQ(r.crease_demoted, 1);
  EXPECT_FALSE(r.kept_input);
  EXPECT_EQ(r.inverted_after, 0);
  EXPECT_NEAR(m.V(above, 1), 0, 1e-9);  // on the face y = 0
  EXPECT_GT(m.V(above, 2), 0.1 * 0.25);  // and off the edge
  EXPECT_GT(r.min_sj_after, 0.5);
}

// A demoted crease vertex keeps to its face.  Put just outside the cube's x edge (y = z = 0), a
// vertex of the face y = 0 (or z = 0) projects onto the edge, onto the crease vertex below it,
// and is demoted; free on the whole surface it would be pulled back onto the edge by every
// projection that follows.  Its neighbours on the boundary lie on its own face, so it stays on
// that face, off the edge.
TEST(OptimizeFeatures, ADemotedCreaseVertexStaysOnItsFace) {
  const TriMesh cube = test::box_surface();
  for (const int face : {1, 2}) {  // the vertex's face: y = 0 or z = 0
    const int other = 3 - face;
    HexMesh m = test::grid(4, 4, 4, 1, 1, 1);
    const std::vector<char> on_surface = boundary_of_unit_grid(m);
    std::vector<char> feature = unit_cube_features(m);
    Eigen::RowVector3d at(0.5, 0, 0);
    at[other] = 0.25;
    const Eigen::Index v = vertex_at(m, at);
    ASSERT_GE(v, 0);
    m.V(v, face) = -0.1;   // outside the face
    m.V(v, other) = -0.01;  // and past the edge
    feature[v] = 1;
    OptimizeReport r;
    const Status st = optimize_hex(cube, on_surface, feature, SurfaceLabels{}, OptimizeParams{}, m, &r);
    ASSERT_TRUE(st.ok()) << "face " << face << ": " << st.message();
    EXPECT_EQ(r.crease_demoted, 1);
    EXPECT_FALSE(r.kept_input);
    EXPECT_NEAR(m.V(v, face), 0, 1e-9) << "face " << face;
    EXPECT_GT(m.V(v, other), 0.1 * 0.25) << "face " << face << ": on the edge";
    EXPECT_GT(r.min_sj_after, 0.5) << "face " << face;
  }
}

// A hex flattened to a scaled Jacobian between 0 and OptimizeParams::flat counts as inverted:
// the optimizer reports it so and opens it.  With flat 0 it would pass as valid.
TEST(OptimizeFeatures, AFlatHexCountsAsInverted) {
  const TriMesh cube = test::box_surface();
  HexMesh m = test::grid(4, 4, 4, 1, 1, 1);
  const std::vector<char> on_surface = boundary_of_unit_grid(m);
  const Eigen::Index v = vertex_at(m, Eigen::RowVector3d(0.25, 0.25, 0.25));
  ASSERT_GE(v, 0);
  // the corner of the hex [0, 0.25]^3 at v: flat when v lies in the plane x + y + z = 0.5 of
  // its three neighbours; just above it, barely positive
  double least = 0;
  for (double eps = 1e-5; eps < 1e-2; eps *= 1.5) {
    m.V.row(v) = Eigen::RowVector3d::Constant(1.0 / 6 + eps);
    least = scaled_jacobian(m).minCoeff();
    if (least > 0) break;
  }
  ASSERT_GT(least, 0);
  ASSERT_LE(least, OptimizeParams{}.flat) << "a flat hex to start from";
  OptimizeParams zero;
  zero.flat = 0;
  HexMesh a = m, b = m;
  OptimizeReport ra, rb;
  ASSERT_TRUE(optimize_hex(cube, on_surface, {}, SurfaceLabels{}, zero, a, &ra).ok());
  EXPECT_EQ(ra.inverted_before, 0);
  ASSERT_TRUE(optimize_hex(cube, on_surface, {}, SurfaceLabels{}, OptimizeParams{}, b, &rb).ok());
  EXPECT_GE(rb.inverted_before, 1);
  EXPECT_EQ(rb.inverted_after, 0);
  EXPECT_GT(rb.min_sj_after, 0.5);
}
