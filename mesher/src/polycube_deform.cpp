// The deformation of a tet mesh into its polycube (polycube.h, issue 8 step 2).
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "hexmag/aabb.h"
#include "hexmag/polycube.h"
#include "hexmag/tetrahedralize.h"

namespace hexmag {

namespace {

// Gradients of the four barycentric functions of tet t at positions X (rows), and its volume.
double tet_gradients(const Eigen::MatrixX3d& X, const Eigen::MatrixX4i& T, Eigen::Index t, Eigen::Matrix<double, 3, 4>& g) {
  Eigen::Matrix3d E;
  for (int k = 0; k < 3; ++k) E.col(k) = (X.row(T(t, k + 1)) - X.row(T(t, 0))).transpose();
  const double det = E.determinant();
  const Eigen::Matrix3d inv = E.inverse();  // rows: gradients of barycentric 1..3
  for (int k = 0; k < 3; ++k) g.col(k + 1) = inv.row(k).transpose();
  g.col(0) = -(g.col(1) + g.col(2) + g.col(3));
  return det / 6;
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

Status deform_to_polycube(const TetMesh& tets, const Eigen::MatrixX3i& F, const PolycubeLabeling& lab,
                          const PolycubeDeformParams& p, PolycubeMap& out, StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  if (lab.label.size() != F.rows()) return Status::error("polycube deformation: one label per surface triangle expected");
  if (!lab.valid()) return Status::error("polycube deformation: the labelling is no polycube (" + lab.problems() + ")");
  const Eigen::Index nv = tets.V.rows(), nt = tets.T.rows(), nf = F.rows();
  out = PolycubeMap{};
  // work in the frame's coordinates, where label l is the axis l / 2
  Eigen::MatrixX3d X = tets.V * lab.frame;
  const TetMesh reference{X, tets.T};
  const std::vector<int> tet_of = face_tets(tets, F);
  for (const int t : tet_of)
    if (t < 0) return Status::error("polycube deformation: a surface triangle bounds no tet");
  const std::vector<std::vector<int>> nb = tet_neighbors(tets);  // for spreading rotations inwards
  std::vector<char> boundary(nt, 0);
  for (const int t : tet_of) boundary[t] = 1;
  auto direction = [](int l) { return label_direction(Eigen::Matrix3d::Identity(), l); };
  // 1. rotation rounds: every boundary tet turns by the mean of its triangles' (normal ->
  // label) rotations, taken a fraction `step` at a time, the turns spread inwards (and smoothed
  // along the surface), and the positions follow by a Poisson solve on the present shape (each
  // tet's new edges as near its turned present edges as the mesh allows).  A tet the rounds
  // have flattened (under a thousandth of its volume) keeps its original shape's gradients.
  std::vector<double> vol0(nt);
  for (Eigen::Index t = 0; t < nt; ++t) {
    Eigen::Matrix<double, 3, 4> g;
    vol0[t] = std::abs(tet_gradients(reference.V, tets.T, t, g));
  }
  std::vector<Eigen::Quaterniond> q(nt), qf(nt);
  for (int round = 0; round < p.rounds; ++round) {
    std::fill(qf.begin(), qf.end(), Eigen::Quaterniond(0, 0, 0, 0));
    for (Eigen::Index f = 0; f < nf; ++f) {
      Eigen::Quaterniond r = Eigen::Quaterniond::FromTwoVectors(triangle_normal(X, F, f), direction(lab.label[f]));
      Eigen::Quaterniond& acc = qf[tet_of[f]];
      if (acc.coeffs().dot(r.coeffs()) < 0) r.coeffs() *= -1;
      acc.coeffs() += r.coeffs();
    }
    for (Eigen::Index t = 0; t < nt; ++t) q[t] = boundary[t] ? qf[t].normalized() : Eigen::Quaterniond::Identity();
    for (int sweep = 0; sweep < p.smoothing; ++sweep)
      for (Eigen::Index t = 0; t < nt; ++t) {
        if (boundary[t]) continue;
        Eigen::Vector4d sum = Eigen::Vector4d::Zero();
        for (const int u : nb[t]) sum += (q[u].coeffs().dot(q[t].coeffs()) < 0 ? -1.0 : 1.0) * q[u].coeffs();
        if (sum.norm() > 1e-12) q[t].coeffs() = sum.normalized();
      }
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(16 * nt + 1);
    Eigen::MatrixX3d B = Eigen::MatrixX3d::Zero(nv, 3);
    double diag = 0;
    for (Eigen::Index t = 0; t < nt; ++t) {
      Eigen::Matrix<double, 3, 4> g;
      double vol = std::abs(tet_gradients(X, tets.T, t, g));
      if (!(vol > 1e-3 * vol0[t]) || !g.allFinite()) vol = std::abs(tet_gradients(reference.V, tets.T, t, g));
      const Eigen::Matrix3d R = Eigen::Quaterniond::Identity().slerp(p.step, q[t]).toRotationMatrix();
      Eigen::Matrix3d Fd = Eigen::Matrix3d::Zero();  // present edges through these gradients
      for (int i = 0; i < 4; ++i) Fd += X.row(tets.T(t, i)).transpose() * g.col(i).transpose();
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) trip.emplace_back(tets.T(t, i), tets.T(t, j), vol * g.col(i).dot(g.col(j)));
        B.row(tets.T(t, i)) += vol * (R * Fd * g.col(i)).transpose();
        diag = std::max(diag, vol * g.col(i).squaredNorm());
      }
    }
    trip.emplace_back(0, 0, 1e6 * diag);  // the first vertex stays: no translation
    B.row(0) += 1e6 * diag * X.row(0);
    Eigen::SparseMatrix<double> L(nv, nv);
    L.setFromTriplets(trip.begin(), trip.end());
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
    if (solver.info() != Eigen::Success) return Status::error("polycube deformation: the Poisson system is singular");
    X = solver.solve(B);
    if (!X.allFinite()) return Status::error("polycube deformation: the Poisson solve diverged");
  }
  for (Eigen::Index f = 0; f < nf; ++f) {
    const double c = std::clamp(triangle_normal(X, F, f).dot(direction(lab.label[f])), -1.0, 1.0);
    out.misfit_deg = std::max(out.misfit_deg, std::acos(c) * 180 / std::acos(-1.0));
  }
  // 2. the exact step: chart planes.  Coordinate axis(c) of every vertex of chart c joins c's
  // group; charts that share a vertex on the same axis share their plane.
  const int nc = static_cast<int>(lab.chart_label.size());
  std::vector<int> parent(nc);
  std::iota(parent.begin(), parent.end(), 0);
  Eigen::MatrixX3i owner = Eigen::MatrixX3i::Constant(nv, 3, -1);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const int c = lab.chart[f], axis = lab.chart_label[c] / 2;
    for (int k = 0; k < 3; ++k) {
      int& o = owner(F(f, k), axis);
      if (o < 0) o = c;
      else parent[find_root(parent, o)] = find_root(parent, c);
    }
  }
  std::vector<int> group_of(nc, -1);
  int groups = 0;
  for (int c = 0; c < nc; ++c)
    if (group_of[find_root(parent, c)] < 0) group_of[find_root(parent, c)] = groups++;
  Slide slide;
  slide.tie = Eigen::MatrixX3i::Constant(nv, 3, -1);
  std::vector<double> sum(groups, 0), count(groups, 0);
  for (Eigen::Index v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k)
      if (owner(v, k) >= 0) {
        const int g = group_of[find_root(parent, owner(v, k))];
        slide.tie(v, k) = g;
        sum[g] += X(v, k);
        count[g] += 1;
      }
  for (Eigen::Index v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k)
      if (slide.tie(v, k) >= 0) X(v, k) = sum[slide.tie(v, k)] / count[slide.tie(v, k)];
  const CornerMesh cm = tet_corners(reference);
  const UntangleReport u = untangle(cm, {}, p.untangle, X, &slide);
  out.inverted_tets = u.inverted_after;
  std::vector<double> plane(groups, 0);
  std::vector<char> seen(groups, 0);
  for (Eigen::Index v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k)
      if (const int g = slide.tie(v, k); g >= 0) {
        if (!seen[g]) {
          plane[g] = X(v, k);
          seen[g] = 1;
        }
        out.plane_error = std::max(out.plane_error, std::abs(X(v, k) - plane[g]));
      }
  out.chart_offset.resize(nc);
  for (int c = 0; c < nc; ++c) out.chart_offset[c] = plane[group_of[find_root(parent, c)]];
  out.polycube = TetMesh{X, tets.T};
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->add("rounds", p.rounds);
    stats->add("misfit_deg", out.misfit_deg);
    stats->add("planes", groups);
    stats->add("inverted_tets", static_cast<double>(out.inverted_tets));
    stats->add("untangle_iterations", static_cast<double>(u.inner));
  }
  if (out.inverted_tets > 0)
    return Status::error("polycube deformation: " + std::to_string(out.inverted_tets) + " tets stay inverted in the polycube");
  return {};
}

}  // namespace hexmag
