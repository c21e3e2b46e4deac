#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hexmag/adapt/estimator.h"
#include "hexmag/adapt/sizing.h"
#include "hexmag/tetrahedralize.h"
#include "hexmag/shapes.h"
#include "test_util.h"

using namespace hexmag;
using namespace hexmag::adapt;

namespace {

// a unit-cube grid with its interior nodes moved at random (seeded) by up to 20% of a cell
HexMesh distorted_grid(int n, unsigned seed) {
  HexMesh m = test::grid(n, n, n);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-0.2 / n, 0.2 / n);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    bool interior = true;
    for (int k = 0; k < 3; ++k) interior = interior && m.V(v, k) > 1e-12 && m.V(v, k) < 1 - 1e-12;
    if (interior)
      for (int k = 0; k < 3; ++k) m.V(v, k) += d(rng);
  }
  return m;
}

Eigen::VectorXd field(const HexMesh& m, const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& f) {
  Eigen::VectorXd u(3 * m.V.rows());
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) u.segment<3>(3 * v) = f(m.V.row(v).transpose());
  return u;
}

}  // namespace

TEST(Estimator, LinearDisplacementHasNoError) {
  const HexMesh m = distorted_grid(5, 7);
  Eigen::Matrix3d A;
  A << 1e-3, 2e-4, -3e-4, 5e-4, -2e-3, 1e-4, 0, 7e-4, 1.5e-3;
  const Eigen::VectorXd u = field(m, [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(A * x + Eigen::Vector3d(0.1, -0.2, 0.3)); });
  fem::Material mat;
  mat.E = 200e3;
  mat.nu = 0.3;
  const ErrorEstimate r = zz_estimate(m, mat, u);
  EXPECT_GT(r.energy_norm, 0);
  EXPECT_LT(r.relative, 1e-10);
  EXPECT_LT(r.eta.maxCoeff(), 1e-10 * r.energy_norm);
}

TEST(Estimator, PositiveForACurvedFieldAndConvergesAtRateOne) {
  // the nodal interpolant of a smooth field: its stress error is O(h) in the energy norm, and
  // the recovered stress is closer, so the estimate falls like h
  auto f = [](const Eigen::Vector3d& x) {
    return Eigen::Vector3d(0.01 * std::sin(2 * x.x()) * std::cos(x.y()), 0.01 * x.z() * x.x() * x.x(), 0.01 * std::cos(x.y() + x.z()));
  };
  fem::Material mat;
  std::vector<double> eta;
  for (int n : {4, 8, 16}) {
    const HexMesh m = test::grid(n, n, n);
    const ErrorEstimate r = zz_estimate(m, mat, field(m, f));
    EXPECT_GT(r.eta.minCoeff(), 0) << n;
    EXPECT_GT(r.relative, 0) << n;
    eta.push_back(r.eta_total);
  }
  for (size_t k = 1; k < eta.size(); ++k) {
    const double rate = std::log2(eta[k - 1] / eta[k]);
    EXPECT_GT(rate, 0.85) << "level " << k;
    EXPECT_LT(rate, 1.15) << "level " << k;
  }
}

TEST(Sizing, FactorsAreLargestWhereTheErrorIsAndStayInRange) {
  const HexMesh m = test::grid(6, 6, 6);
  // error concentrated at the corner (0, 0, 0), decaying away from it
  Eigen::VectorXd eta(m.H.rows());
  for (Eigen::Index e = 0; e < m.H.rows(); ++e) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 8; ++k) c += m.V.row(m.H(e, k)).transpose() / 8;
    eta[e] = 1.0 / (0.05 + c.squaredNorm());
  }
  SizingParams p;
  const Eigen::VectorXd s = hex_scale_field(m, eta, p);
  Eigen::Index top_eta, top_s;
  eta.maxCoeff(&top_eta);
  s.maxCoeff(&top_s);
  EXPECT_EQ(top_eta, top_s);
  EXPECT_GE(s.minCoeff(), 1.0);
  EXPECT_LE(s.maxCoeff(), p.max_scale);
  EXPECT_GT(s.maxCoeff(), 1.5);
  EXPECT_EQ(s.minCoeff(), 1.0) << "where the error is smallest nothing is magnified";
  // an error that is already equidistributed (eta_e^2 ~ V_e h_e^2 everywhere) asks for nothing
  const Eigen::VectorXd flat = hex_scale_field(m, Eigen::VectorXd::Constant(m.H.rows(), 0.01), p);
  EXPECT_EQ(flat.minCoeff(), 1.0);
  EXPECT_NEAR(flat.maxCoeff(), 1.0, 1e-9);
  // on a tet mesh of the same cube: the factor follows and respects the gradation
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(test::box_surface(), TetParams{}, t).ok());
  const Eigen::VectorXd st = tet_scale_field(t, m, s, p);
  ASSERT_EQ(st.size(), t.T.rows());
  EXPECT_GE(st.minCoeff(), 1.0);
  EXPECT_LE(st.maxCoeff(), p.max_scale);
  const auto [near, far] = test::nearest_and_farthest_tet(t, Eigen::Vector3d::Zero());
  EXPECT_GT(st[near], st[far]);
  EXPECT_LT(st[far], 1.5) << "far from the error the factor stays near 1";
}

// Route (a): on the generated plate with a factor of 2.5 within radius 2 of the hole's axis,
// the faces there form one ROI magnified by 2.5, and every other face the base segment.
TEST(RoiClusters, FacesThatAskForRefinementBecomeOneRoi) {
  Segmentation seg;
  seg.surface = plate_with_hole_quarter(5, 1, 0.5, 0.25);
  const Eigen::Index nf = seg.surface.F.rows();
  seg.face_medial = Eigen::VectorXd::Ones(nf);
  seg.vertex_medial = Eigen::VectorXd::Ones(seg.surface.V.rows());
  seg.face_segment = Eigen::VectorXi::Zero(nf);
  ASSERT_TRUE(segments_from_labels(seg).ok());
  TetMesh tets;
  ASSERT_TRUE(tetrahedralize(seg.surface, TetParams{}, tets).ok());
  ASSERT_TRUE((tets.V.topRows(seg.surface.V.rows()) - seg.surface.V).isZero()) << "surface vertices first";
  auto radius = [](const Eigen::Vector3d& c) { return std::hypot(c.x(), c.y()); };
  Eigen::VectorXd f(tets.T.rows());
  for (Eigen::Index t = 0; t < tets.T.rows(); ++t) f[t] = radius(tet_centroid(tets, t)) < 2 ? 2.5 : 1.0;
  Segmentation out;
  int rois = -1;
  ASSERT_TRUE(rois_from_scale(seg, tets, f, RoiClusterParams{}, out, &rois).ok());
  ASSERT_EQ(rois, 1);
  ASSERT_EQ(out.segments.size(), 2u);
  EXPECT_FALSE(out.segments[0].roi);
  EXPECT_TRUE(out.segments[1].roi);
  EXPECT_NEAR(out.segments[1].scale[0], 2.5, 1e-12);
  for (Eigen::Index k = 0; k < nf; ++k) {
    const Eigen::Vector3d c = (seg.surface.V.row(seg.surface.F(k, 0)) + seg.surface.V.row(seg.surface.F(k, 1)) +
                               seg.surface.V.row(seg.surface.F(k, 2))).transpose() / 3;
    // a face's tet may reach a little past the circle its centroid lies inside
    if (radius(c) < 1.6) {
      EXPECT_EQ(out.face_segment[k], 1) << "face " << k;
    }
    if (radius(c) > 2.4) {
      EXPECT_EQ(out.face_segment[k], 0) << "face " << k;
    }
  }
  // nothing asks for refinement: no ROI, the base unchanged
  ASSERT_TRUE(rois_from_scale(seg, tets, Eigen::VectorXd::Ones(tets.T.rows()), RoiClusterParams{}, out, &rois).ok());
  EXPECT_EQ(rois, 0);
  EXPECT_EQ(out.segments.size(), 1u);
  // a field on the wrong mesh is an error
  EXPECT_FALSE(rois_from_scale(seg, tets, Eigen::VectorXd::Ones(3), RoiClusterParams{}, out, &rois).ok());
}
