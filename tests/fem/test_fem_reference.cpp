// The FEM module against the independent reference (../shared/reference/fem_reference.md) and
// analytic solutions; invariance under renumbering, listing and scaling; the patch test; rates.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "hexmag/fem/assemble.h"
#include "hexmag/fem/boundary.h"
#include "hexmag/fem/solve.h"
#include "hexmag/io.h"
#include "test_util.h"

using namespace hexmag;
using namespace hexmag::fem;

namespace {

void expect_rel(const Eigen::VectorXd& got, const std::vector<double>& ref, double tol, const char* what) {
  ASSERT_GE(got.size(), static_cast<Eigen::Index>(ref.size())) << what;
  for (size_t i = 0; i < ref.size(); ++i)
    EXPECT_NEAR(got[i], ref[i], tol * std::abs(ref[i])) << what << " #" << i;
}

struct Problem {
  SparseMatrix K, M;
};

Problem assembled(const HexMesh& mesh, const Material& mat, int quad = 10) {
  Problem p;
  AssemblyParams ap;
  ap.quadrature = quad;
  const Status s = assemble(mesh, mat, ap, p.K, &p.M);
  EXPECT_TRUE(s.ok()) << s.message();
  return p;
}

Eigen::VectorXd k_eigs(const SparseMatrix& K, int n = 6) {
  ModalParams mp;
  mp.modes = n;
  ModalResult r;
  const Status s = stiffness_eigenvalues(K, Dirichlet{}, mp, r);
  EXPECT_TRUE(s.ok()) << s.message();
  return r.eigenvalues;
}

Eigen::VectorXd km_eigs(const Problem& p, const Dirichlet& bc = {}, int n = 6) {
  ModalParams mp;
  mp.modes = n;
  ModalResult r;
  const Status s = generalized_eigenvalues(p.K, p.M, bc, mp, r);
  EXPECT_TRUE(s.ok()) << s.message();
  return r.eigenvalues;
}

HexMesh perturbed_box() {
  HexMesh m;
  const Status s = read_hex_mesh(test::shared_dir() + "/reference/perturbed_box_6x4x3.vtk", m);
  EXPECT_TRUE(s.ok()) << s.message();
  EXPECT_TRUE(orient_cells(m).ok());
  return m;
}

// Clamp x = x0, total force F in -z spread uniformly over the face x = x1.
StaticResult cantilever(const HexMesh& m, const Material& mat, double x0, double x1, double force, int quad = 10) {
  SparseMatrix K;
  AssemblyParams ap;
  ap.quadrature = quad;
  EXPECT_TRUE(assemble(m, mat, ap, K).ok());
  const double tol = 1e-9 * (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
  Dirichlet bc;
  bc.fix(nodes_on_plane(m, 0, x0, tol));
  const auto faces = boundary_faces_on_plane(m, 0, x1, tol);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * m.V.rows());
  add_traction(m, faces, Eigen::Vector3d(0, 0, -force / faces_area(m, faces)), 2, f);
  StaticResult r;
  const Status s = solve_static(m, K, f, bc, StaticParams{}, r);
  EXPECT_TRUE(s.ok()) << s.message();
  return r;
}

Material steelish() {
  Material m;
  m.E = 1000;
  m.nu = 0.3;
  m.rho = 1;
  return m;
}

}  // namespace

TEST(FemReference, Cube4x4x4FreeBody) {
  const Problem p = assembled(test::grid(4, 4, 4), Material{});
  expect_rel(k_eigs(p.K), {0.01246362820469, 0.01246362820469, 0.02138350046001, 0.02138350046001,
                           0.02138350046001, 0.02163975896421}, 1e-8, "K");
  expect_rel(km_eigs(p), {3.515603781564, 3.515603781564, 6.474331629996, 6.474331629996,
                          6.474331629996, 6.694720288160}, 1e-8, "(K, M)");
}

TEST(FemReference, CubeFirstModeConvergesFromAbove) {
  const double ref[] = {4.6154, 3.5156, 3.2356};
  const int ns[] = {2, 4, 8};
  double prev = 1e9;
  for (int i = 0; i < 3; ++i) {
    const double l1 = km_eigs(assembled(test::grid(ns[i], ns[i], ns[i]), Material{}, 2), {}, 1)[0];
    EXPECT_NEAR(l1, ref[i], 1e-4) << "n = " << ns[i];
    EXPECT_LT(l1, prev);
    prev = l1;
  }
}

TEST(FemReference, PerturbedBoxTenPoints) {
  const HexMesh m = perturbed_box();
  ASSERT_EQ(m.H.rows(), 72);
  ASSERT_EQ(m.V.rows(), 140);
  const Problem p = assembled(m, steelish(), 10);
  expect_rel(k_eigs(p.K), {11.64492333724, 18.99489864477, 23.53489828939, 34.06695718734,
                           37.14286633666, 40.22646863009}, 1e-8, "K");
  expect_rel(km_eigs(p), {353.7615006856, 528.4018276903, 649.8030481758, 1060.286805954,
                          1125.521157740, 1377.284762995}, 1e-8, "(K, M)");
  EXPECT_NEAR(p.M.sum() / 3, 9.0, 1e-10);  // total mass
}

TEST(FemReference, PerturbedBoxTwoPointsDiffers) {
  const Problem p = assembled(perturbed_box(), steelish(), 2);
  expect_rel(k_eigs(p.K, 2), {11.62760774121, 18.98681110686}, 1e-8, "K, 2 points");
  expect_rel(km_eigs(p, {}, 2), {353.2241844018, 528.1917898799}, 1e-8, "(K, M), 2 points");
}

TEST(FemReference, PerturbedBoxStatic) {
  const StaticResult r = cantilever(perturbed_box(), steelish(), 0.0, 3.0, 1.0);
  EXPECT_NEAR(r.max_abs_displacement[2], 0.01686418781744, 1e-8 * 0.0169);
  EXPECT_NEAR(r.strain_energy, 0.008393078145537, 1e-8 * 0.0084);
}

TEST(FemReference, CantileverSequence) {
  const double uz[] = {2.591189865016, 3.503252790248, 3.859605523184};
  const double se[] = {1.295594932506, 1.751578866271, 1.929718439727};
  for (int i = 0; i < 3; ++i) {
    const int k = 1 << i;
    const StaticResult r = cantilever(test::grid(10 * k, k, k, 10, 1, 1), steelish(), 0, 10, 1.0);
    EXPECT_NEAR(r.max_abs_displacement[2], uz[i], 1e-6 * uz[i]) << 10 * k << "x" << k << "x" << k;
    EXPECT_NEAR(r.strain_energy, se[i], 1e-6 * se[i]);
  }
}

TEST(FemReference, Cantilever80x8x8) {
  const StaticResult r = cantilever(test::grid(80, 8, 8, 10, 1, 1), steelish(), 0, 10, 1.0);
  EXPECT_NEAR(r.max_abs_displacement[2], 3.964831394955, 1e-6 * 3.96);
  EXPECT_NEAR(r.strain_energy, 1.982293562788, 1e-6 * 1.98);
}

TEST(FemReferenceSlow, Cantilever160x16x16) {
  const StaticResult r = cantilever(test::grid(160, 16, 16, 10, 1, 1), steelish(), 0, 10, 1.0);
  EXPECT_NEAR(r.max_abs_displacement[2], 3.9936, 5e-5);
}

TEST(FemReference, OneElementThroughThicknessLocks) {
  // Q1 shear locking: 160 x 1 x 1 stalls near 3.466 instead of about 4.
  const StaticResult r = cantilever(test::grid(160, 1, 1, 10, 1, 1), steelish(), 0, 10, 1.0);
  EXPECT_NEAR(r.max_abs_displacement[2], 3.466, 2e-3);
}

TEST(FemInvariance, RenumberingListingAndScale) {
  HexMesh m = perturbed_box();
  const Eigen::VectorXd base = km_eigs(assembled(m, steelish(), 4));
  // Renumber nodes and cells at random, rotate each cell's listing, mirror some listings.
  std::mt19937 rng(11);
  std::vector<int> perm(m.V.rows());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  HexMesh r;
  r.V.resize(m.V.rows(), 3);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) r.V.row(perm[v]) = m.V.row(v);
  std::vector<int> cells(m.H.rows());
  std::iota(cells.begin(), cells.end(), 0);
  std::shuffle(cells.begin(), cells.end(), rng);
  r.H.resize(m.H.rows(), 8);
  for (Eigen::Index h = 0; h < m.H.rows(); ++h) {
    int c[8];
    for (int k = 0; k < 8; ++k) c[k] = perm[m.H(cells[h], k)];
    const int s = static_cast<int>(rng() % 4);  // rotate the bottom and top rings together
    int q[8];
    for (int k = 0; k < 4; ++k) {
      q[k] = c[(k + s) % 4];
      q[k + 4] = c[4 + (k + s) % 4];
    }
    if (h % 3 == 0)  // mirrored listing: top ring first
      for (int k = 0; k < 4; ++k) std::swap(q[k], q[k + 4]);
    for (int k = 0; k < 8; ++k) r.H(h, k) = q[k];
  }
  long long flipped = 0;
  ASSERT_TRUE(orient_cells(r, &flipped).ok());
  EXPECT_EQ(flipped, 24);
  expect_rel(km_eigs(assembled(r, steelish(), 4)), std::vector<double>(base.data(), base.data() + 6), 1e-9, "renumbered");
  // Scaling lengths by s scales (K, M) eigenvalues by 1 / s^2 (K ~ s, M ~ s^3).
  for (double s : {1e-3, 1e3}) {
    HexMesh sc = m;
    sc.V *= s;
    const Eigen::VectorXd ev = km_eigs(assembled(sc, steelish(), 4));
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(ev[i] * s * s, base[i], 1e-8 * base[i]) << "scale " << s;
  }
}

TEST(FemInvariance, TangledCellIsAnError) {
  HexMesh m = test::grid(2, 1, 1);
  m.V.row(m.H(0, 6)) << -0.5, -0.5, -0.5;  // corner pushed through: mixed corner signs
  EXPECT_FALSE(orient_cells(m).ok());
}

TEST(FemPatch, LinearFieldReproducedOnDistortedHexes) {
  HexMesh m = perturbed_box();
  const Material mat = steelish();
  SparseMatrix K;
  ASSERT_TRUE(assemble(m, mat, AssemblyParams{}, K).ok());
  // u = A x + c on the boundary; interior nodes free; no load: the solution is the linear field.
  Eigen::Matrix3d A;
  A << 1e-3, 2e-3, -1e-3, 0.5e-3, -2e-3, 1e-3, 3e-3, 1e-3, 2e-3;
  const Eigen::Vector3d c(0.1, -0.2, 0.3);
  Dirichlet bc;
  std::vector<char> on_boundary(m.V.rows(), 0);
  for (const auto& f : boundary_faces(m))
    for (int v : f) on_boundary[v] = 1;
  int interior = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    if (!on_boundary[v]) {
      ++interior;
      continue;
    }
    const Eigen::Vector3d u = A * m.V.row(v).transpose() + c;
    for (int i = 0; i < 3; ++i) {
      bc.dofs.push_back(3 * static_cast<int>(v) + i);
      bc.values.push_back(u[i]);
    }
  }
  ASSERT_GT(interior, 0);
  StaticResult r;
  ASSERT_TRUE(solve_static(m, K, Eigen::VectorXd::Zero(3 * m.V.rows()), bc, StaticParams{}, r).ok());
  double err = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    err = std::max(err, (r.u.segment<3>(3 * v) - (A * m.V.row(v).transpose() + c)).norm());
  EXPECT_LT(err, 1e-10);
}

TEST(FemAnalytic, FreeFreeBarAxialFrequency) {
  // nu = 0: the axial mode of a free-free bar is exactly 1-D, lambda = (pi / L)^2 E / rho.
  Material mat;
  mat.E = 1000;
  mat.nu = 0.0;
  mat.rho = 2;
  const double L = 10;
  const Problem p = assembled(test::grid(40, 2, 2, L, 1, 1), mat, 2);
  ModalParams mp;
  mp.modes = 12;
  ModalResult r;
  ASSERT_TRUE(generalized_eigenvalues(p.K, p.M, {}, mp, r).ok());
  const double exact = std::pow(std::acos(-1.0) / L, 2) * mat.E / mat.rho;
  // Find the mode whose kinetic energy is mostly axial.
  int axial = -1;
  for (Eigen::Index k = 0; k < r.vectors.cols(); ++k) {
    double ex = 0, all = 0;
    for (Eigen::Index v = 0; v < r.vectors.rows() / 3; ++v) {
      ex += std::pow(r.vectors(3 * v, k), 2);
      all += r.vectors.col(k).segment<3>(3 * v).squaredNorm();
    }
    if (ex > 0.99 * all) {
      axial = static_cast<int>(k);
      break;
    }
  }
  ASSERT_GE(axial, 0) << "no axial mode among the first 12";
  EXPECT_NEAR(r.eigenvalues[axial], exact, 2e-3 * exact);  // Q1 with 40 elements: O(h^2) ~ 1e-3
}

TEST(FemSolve, UnsupportedBodyIsAnError) {
  const HexMesh m = test::grid(2, 2, 2);
  const Problem p = assembled(m, Material{}, 2);
  Dirichlet bc;
  bc.fix({0});  // one node pinned: rotations remain
  StaticResult r;
  const Status s = solve_static(m, p.K, Eigen::VectorXd::Ones(p.K.rows()), bc, StaticParams{}, r);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("rigid motion"), std::string::npos) << s.message();
  // Three nodes on a line leave the rotation about that line free.
  Dirichlet line;
  line.fix(nodes_in_box(m, Eigen::Vector3d(-1, -0.1, -0.1), Eigen::Vector3d(2, 0.1, 0.1)));
  EXPECT_FALSE(supports_stop_rigid_motion(m.V, line));
  Dirichlet face;
  face.fix(nodes_on_plane(m, 0, 0, 1e-9));
  EXPECT_TRUE(supports_stop_rigid_motion(m.V, face));
}

TEST(FemSolve, CgAgreesWithCholesky) {
  const HexMesh m = test::grid(20, 2, 2, 10, 1, 1);
  const StaticResult a = cantilever(m, steelish(), 0, 10, 1.0, 2);
  SparseMatrix K;
  AssemblyParams ap;
  ap.quadrature = 2;
  ASSERT_TRUE(assemble(m, steelish(), ap, K).ok());
  Dirichlet bc;
  bc.fix(nodes_on_plane(m, 0, 0, 1e-9));
  const auto faces = boundary_faces_on_plane(m, 0, 10, 1e-9);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(K.rows());
  add_traction(m, faces, Eigen::Vector3d(0, 0, -1), 2, f);
  StaticParams sp;
  sp.solver = "cg";
  sp.cg_tolerance = 1e-12;
  StaticResult b;
  ASSERT_TRUE(solve_static(m, K, f, bc, sp, b).ok());
  EXPECT_EQ(b.solver, "cg-ic");
  EXPECT_NEAR(b.max_abs_displacement[2], a.max_abs_displacement[2], 1e-8 * a.max_abs_displacement[2]);
}

TEST(FemAssembly, DeterministicAcrossThreadCounts) {
  const HexMesh m = perturbed_box();
  SparseMatrix K1, K2;
  AssemblyParams a;
  a.threads = 1;
  a.quadrature = 3;
  ASSERT_TRUE(assemble(m, steelish(), a, K1).ok());
  a.threads = 2;
  ASSERT_TRUE(assemble(m, steelish(), a, K2).ok());
  ASSERT_EQ(K1.nonZeros(), K2.nonZeros());
  for (Eigen::Index i = 0; i < K1.nonZeros(); ++i) ASSERT_EQ(K1.valuePtr()[i], K2.valuePtr()[i]);
}
