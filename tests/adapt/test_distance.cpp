// The distance-driven magnification field (adapt/distance.h).
#include <gtest/gtest.h>

#include <cmath>

#include "hexmag/adapt/distance.h"
#include "hexmag/quality.h"
#include "hexmag/tetrahedralize.h"
#include "test_util.h"

using namespace hexmag;
using namespace hexmag::adapt;

namespace {

VolumeMagnification identity_map(const TetMesh& t) {
  VolumeMagnification vm;
  vm.original = vm.deformed = t;
  vm.surface_vertices = 8;
  return vm;
}

// tets of the unit cube about a tenth of it across, Steiner points on its faces too
TetMesh fine_cube_tets() {
  TetParams tp;
  tp.keep_surface = false;
  TetMesh t;
  EXPECT_TRUE(tetrahedralize(test::box_surface(), tp, t).ok());
  return t;
}

// the largest ratio between the factors of face-adjacent tets
double worst_gradation(const TetMesh& t, const Eigen::VectorXd& s) {
  double worst = 1;
  const std::vector<std::vector<int>> nbr = tet_neighbors(t);
  for (Eigen::Index k = 0; k < t.T.rows(); ++k)
    for (const int u : nbr[k]) worst = std::max(worst, s[u] / s[k]);
  return worst;
}

}  // namespace

// A hex mesh of the whole unit cube, one of whose corner hexes is said to be 12 per mille off:
// it asks for sqrt(12 / 3) = 2, capped at 1.8, the tets there get it, the far ones none, and
// the factors are graded.  Said to be on the surface everywhere, the field is 1.
TEST(DistanceField, FarBoundaryHexesAskForTheCappedRootOfTheirDistance) {
  const TetMesh t = fine_cube_tets();
  const VolumeMagnification vm = identity_map(t);
  const HexMesh m = test::grid(4, 4, 4);
  const TriMesh input = test::box_surface();
  QualityReport q;
  ASSERT_TRUE(quality_report(m, &input, QualityParams{}, q).ok());
  ASSERT_LT(q.hausdorff_permille, 1e-6) << "the grid is the cube";
  DistanceRefineParams p;
  long long hexes = -1, faces = -1;
  const Eigen::VectorXd none = distance_tet_scale(vm, m, q, input, p, &hexes, &faces);
  EXPECT_EQ(hexes, 0);
  EXPECT_EQ(faces, 0);
  EXPECT_DOUBLE_EQ(none.minCoeff(), 1.0);
  EXPECT_DOUBLE_EQ(none.maxCoeff(), 1.0);
  // hex 0 is the corner cell at the origin
  q.surface_distance.setZero(m.H.rows());
  q.surface_distance[0] = 12;
  const Eigen::VectorXd s = distance_tet_scale(vm, m, q, input, p, &hexes, &faces);
  EXPECT_EQ(hexes, 1);
  EXPECT_DOUBLE_EQ(s.maxCoeff(), 1.8);
  EXPECT_DOUBLE_EQ(s.minCoeff(), 1.0);
  const auto [near, far] = test::nearest_and_farthest_tet(t, Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(s[near], 1.8);
  EXPECT_DOUBLE_EQ(s[far], 1.0);
  EXPECT_LE(worst_gradation(t, s), p.sizing.gradation * (1 + 1e-9));
  // 4 per mille asks for sqrt(4 / 3)
  q.surface_distance[0] = 4;
  const Eigen::VectorXd mild = distance_tet_scale(vm, m, q, input, p);
  EXPECT_NEAR(mild[near], std::sqrt(4.0 / 3.0), 1e-12);
}

// The other direction: a hex mesh of the lower half of the cube misses its top, 500 per mille
// of the diagonal away at most; the tets at the input's top face get the cap, those at the
// bottom nothing.
TEST(DistanceField, InputFacesTheHexBoundaryMissesAskToo) {
  const TetMesh t = fine_cube_tets();
  const VolumeMagnification vm = identity_map(t);
  const HexMesh half = test::grid(4, 4, 2, 1, 1, 0.5);
  const TriMesh input = test::box_surface();
  QualityReport q;
  ASSERT_TRUE(quality_report(half, &input, QualityParams{}, q).ok());
  ASSERT_GT(q.hausdorff_ref_to_mesh, 250);
  DistanceRefineParams p;
  long long hexes = -1, faces = -1;
  const Eigen::VectorXd s = distance_tet_scale(vm, half, q, input, p, &hexes, &faces);
  EXPECT_GE(faces, 2) << "the top's two triangles at least";
  double top = 0, bottom = 1e9;
  for (Eigen::Index k = 0; k < t.T.rows(); ++k) {
    const Eigen::Vector3d c = tet_centroid(t, k);
    const double z = c.z();
    const bool middle = std::abs(c.x() - 0.5) < 0.2 && std::abs(c.y() - 0.5) < 0.2;
    if (z > 0.8) top = std::max(top, s[k]);
    if (middle && z < 0.1) bottom = std::min(bottom, s[k]);
  }
  EXPECT_DOUBLE_EQ(top, p.sizing.max_scale);
  EXPECT_DOUBLE_EQ(bottom, 1.0);
  EXPECT_LE(worst_gradation(t, s), p.sizing.gradation * (1 + 1e-9));
}
