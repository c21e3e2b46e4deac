#include "hexmag/untangle.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <deque>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "hexmag/hex_topology.h"

namespace hexmag {

CornerMesh tet_corners(const TetMesh& ref) {
  CornerMesh cm;
  const Eigen::Index nt = ref.T.rows();
  cm.corners = ref.T;
  cm.inverse_reference.resize(nt);
  cm.weight.resize(nt);
  cm.element.resize(nt);
  for (Eigen::Index t = 0; t < nt; ++t) {
    Eigen::Matrix3d W;
    for (int k = 0; k < 3; ++k) W.col(k) = (ref.V.row(ref.T(t, k + 1)) - ref.V.row(ref.T(t, 0))).transpose();
    cm.inverse_reference[t] = W.inverse();
    cm.weight[t] = std::abs(W.determinant()) / 6;
    cm.element[t] = static_cast<int>(t);
  }
  return cm;
}

CornerMesh hex_corners(const HexMesh& m, const Eigen::VectorXd& h) {
  CornerMesh cm;
  const Eigen::Index nh = m.H.rows();
  cm.corners.resize(8 * nh, 4);
  cm.inverse_reference.resize(8 * nh);
  cm.weight.resize(8 * nh);
  cm.element.resize(8 * nh);
  cm.scale.resize(8 * nh);
  for (Eigen::Index e = 0; e < nh; ++e)
    for (int c = 0; c < 8; ++c) {
      const Eigen::Index i = 8 * e + c;
      cm.corners(i, 0) = m.H(e, c);
      for (int k = 0; k < 3; ++k) cm.corners(i, k + 1) = m.H(e, kHexCornerNeighbors[c][k]);
      cm.scale[i] = 1.0 / h[e];
      cm.inverse_reference[i] = Eigen::Matrix3d::Identity() * cm.scale[i];
      cm.weight[i] = h[e] * h[e] * h[e] / 8;
      cm.element[i] = static_cast<int>(e);
    }
  return cm;
}

void add_prism_corners(const Eigen::MatrixX3d& reference, const Eigen::MatrixX3i& F, const Eigen::MatrixX3d& direction,
                       double depth, double weight, CornerMesh& cm) {
  const Eigen::Index n0 = cm.corners.rows();
  std::vector<Eigen::Index> faces;  // those with an area (a flat reference has no inverse)
  std::vector<Eigen::Matrix3d> W;
  std::vector<double> area;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    Eigen::Matrix3d w;
    w.col(0) = (reference.row(F(f, 1)) - reference.row(F(f, 0))).transpose();
    w.col(1) = (reference.row(F(f, 2)) - reference.row(F(f, 0))).transpose();
    const Eigen::Vector3d n = w.col(0).cross(w.col(1));
    if (!(n.norm() > 0)) continue;
    w.col(2) = depth * n.normalized();
    faces.push_back(f);
    W.push_back(w);
    area.push_back(0.5 * n.norm());
  }
  const Eigen::Index n = static_cast<Eigen::Index>(faces.size());
  if (cm.fixed_edge.rows() != n0) cm.fixed_edge = Eigen::MatrixX3d::Zero(n0, 3);
  cm.corners.conservativeResize(n0 + n, 4);
  cm.fixed_edge.conservativeResize(n0 + n, 3);
  cm.weight.conservativeResize(n0 + n);
  cm.element.conservativeResize(n0 + n);
  cm.inverse_reference.resize(static_cast<size_t>(n0 + n));
  cm.scale.resize(0);  // a prism's reference is no cube
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index c = n0 + i, f = faces[static_cast<size_t>(i)];
    const Eigen::Matrix3d& w = W[static_cast<size_t>(i)];
    cm.corners.row(c) << F(f, 0), F(f, 1), F(f, 2), -1;
    cm.fixed_edge.row(c) = depth * direction.row(f);
    cm.inverse_reference[static_cast<size_t>(c)] = w.inverse();
    cm.weight[c] = weight * area[static_cast<size_t>(i)] * depth;
    cm.element[c] = -1;
  }
}

namespace {

Eigen::Matrix3d edge_matrix(const CornerMesh& cm, const Eigen::MatrixX3d& V, Eigen::Index c) {
  Eigen::Matrix3d E;
  for (int k = 0; k < 3; ++k)
    if (cm.corners(c, k + 1) < 0) E.col(k) = cm.fixed_edge.row(c).transpose();
    else E.col(k) = (V.row(cm.corners(c, k + 1)) - V.row(cm.corners(c, 0))).transpose();
  return E;
}

double chi(double d, double eps) {
  const double s = std::sqrt(eps * eps + d * d);
  return d > 0 ? 0.5 * (d + s) : 0.5 * eps * eps / (s - d);
}
double chi_derivative(double d, double eps) { return 0.5 + 0.5 * d / std::sqrt(eps * eps + d * d); }

// Energy at V; gradient (#V x 3) if asked.  Corners whose four vertices are locked are skipped.
// The corners are evaluated in parallel (TBB), each into its own slot, and summed and scattered
// in corner order afterwards, so the result does not depend on the thread schedule.  Within a
// thread the corners go in batches: first their Jacobians, then the batch's cube roots (libm's
// cbrt, a fifth of `hexmag mesh`'s time on anchor by perf record, overlaps better in a row of
// independent calls), then the energies.  Each corner's Jacobian, det, chi and chi^(2/3) stay in
// its slot, so that the gradient at the point the line search accepts (`gradient`, right after
// `value` there) does not compute them again.
struct Energy {
  const CornerMesh& cm;
  const std::vector<char>& active;  // per corner
  double theta, eps;
  const Anchors* anchors;
  Energy(const CornerMesh& cm, const std::vector<char>& active, double theta, double eps, const Anchors* anchors)
      : cm(cm), active(active), theta(theta), eps(eps), anchors(anchors) {}
  // per-corner slots of the last `value`, kept from one call to the next (L-BFGS calls an
  // energy many times)
  mutable std::vector<double> ec, det, ch, ch23;  // ch23 = chi^(2/3)
  mutable std::vector<Eigen::Matrix3d> J, dEc;
  double operator()(const Eigen::MatrixX3d& V, Eigen::MatrixX3d* grad) const {
    const double e = value(V);
    if (grad) gradient(V, *grad);
    return e;
  }
  double value(const Eigen::MatrixX3d& V) const {
    const Eigen::Index nc = cm.corners.rows();
    const bool cube = cm.scale.size() == nc;
    ec.resize(static_cast<size_t>(nc));
    det.resize(static_cast<size_t>(nc));
    ch.resize(static_cast<size_t>(nc));
    ch23.resize(static_cast<size_t>(nc));
    J.resize(static_cast<size_t>(nc));
    constexpr Eigen::Index batch = 32;
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, nc, 2048), [&](const tbb::blocked_range<Eigen::Index>& range) {
      for (Eigen::Index c0 = range.begin(); c0 < range.end(); c0 += batch) {
        const Eigen::Index c1 = std::min(c0 + batch, range.end());
        for (Eigen::Index c = c0; c < c1; ++c) {
          if (!active[c]) continue;
          if (cube) J[c] = edge_matrix(cm, V, c) * cm.scale[c];
          else J[c] = edge_matrix(cm, V, c) * cm.inverse_reference[c];
          det[c] = J[c].determinant();
          ch[c] = chi(det[c], eps);
        }
        for (Eigen::Index c = c0; c < c1; ++c) ch23[c] = active[c] ? std::cbrt(ch[c] * ch[c]) : 1.0;
        for (Eigen::Index c = c0; c < c1; ++c) {
          ec[c] = 0;
          if (!active[c]) continue;
          const double f = J[c].squaredNorm() / ch23[c], g = (det[c] * det[c] + 1) / ch[c];
          ec[c] = cm.weight[c] * ((1 - theta) * f + theta * g);
        }
      }
    });
    double e = 0;
    for (Eigen::Index c = 0; c < nc; ++c) e += ec[c];
    if (anchors) {
      const Eigen::MatrixX3d diff = V - anchors->target;
      e += (anchors->weight.array() * diff.rowwise().squaredNorm().array()).sum();
    }
    return e;
  }
  // the gradient at V, which the last call of `value` was at
  void gradient(const Eigen::MatrixX3d& V, Eigen::MatrixX3d& grad) const {
    const Eigen::Index nc = cm.corners.rows();
    const bool cube = cm.scale.size() == nc;
    dEc.resize(static_cast<size_t>(nc));
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, nc, 2048), [&](const tbb::blocked_range<Eigen::Index>& range) {
      for (Eigen::Index c = range.begin(); c < range.end(); ++c) {
        if (!active[c]) continue;
        const Eigen::Matrix3d& Jc = J[c];
        const double fro = Jc.squaredNorm(), w = cm.weight[c];
        Eigen::Matrix3d cof;  // d det / dJ
        cof.col(0) = Jc.col(1).cross(Jc.col(2));
        cof.col(1) = Jc.col(2).cross(Jc.col(0));
        cof.col(2) = Jc.col(0).cross(Jc.col(1));
        const double dch = chi_derivative(det[c], eps);
        const double ddet = (1 - theta) * (-2.0 / 3.0) * fro / (ch23[c] * ch[c]) * dch +
                            theta * (2 * det[c] / ch[c] - (det[c] * det[c] + 1) / (ch[c] * ch[c]) * dch);
        const Eigen::Matrix3d dJ = w * ((1 - theta) * 2 / ch23[c] * Jc + ddet * cof);
        if (cube) dEc[c] = dJ * cm.scale[c];
        else dEc[c] = dJ * cm.inverse_reference[c].transpose();  // J = E Wi
      }
    });
    grad.setZero(V.rows(), 3);
    for (Eigen::Index c = 0; c < nc; ++c) {
      if (!active[c]) continue;
      for (int k = 0; k < 3; ++k) {
        if (cm.corners(c, k + 1) < 0) continue;  // a fixed edge
        grad.row(cm.corners(c, k + 1)) += dEc[c].col(k).transpose();
        grad.row(cm.corners(c, 0)) -= dEc[c].col(k).transpose();
      }
    }
    if (anchors) grad += 2 * ((V - anchors->target).array().colwise() * anchors->weight.array()).matrix();
  }
};

// L-BFGS over the free vertices (two-loop recursion, backtracking Armijo line search).
long long lbfgs(const Energy& energy, const std::vector<char>& locked, const Slide* slide, int max_iter,
                int memory, Eigen::MatrixX3d& V) {
  // the gradient restricted to the free directions: locked rows vanish, sliding rows lose their
  // normal component, so every L-BFGS direction (a combination of such gradients) keeps to them
  // Tied coordinates get their group's mean (the projection onto "all equal"); a group with a
  // locked member none.
  const bool tied = slide && slide->tie.rows() == V.rows();
  int groups = 0;
  std::vector<char> group_locked;
  if (tied) {
    groups = slide->tie.size() ? slide->tie.maxCoeff() + 1 : 0;
    group_locked.assign(groups, 0);
    if (!locked.empty())
      for (Eigen::Index i = 0; i < V.rows(); ++i)
        for (int k = 0; k < 3; ++k)
          if (locked[i] && slide->tie(i, k) >= 0) group_locked[slide->tie(i, k)] = 1;
  }
  std::vector<double> gsum(groups), gcount(groups);
  auto mask = [&](Eigen::MatrixX3d& g) {
    if (slide && slide->n1.rows() == g.rows())
      for (Eigen::Index i = 0; i < g.rows(); ++i) {
        g.row(i) -= g.row(i).dot(slide->n1.row(i)) * slide->n1.row(i);
        g.row(i) -= g.row(i).dot(slide->n2.row(i)) * slide->n2.row(i);
      }
    if (tied) {
      std::fill(gsum.begin(), gsum.end(), 0.0);
      std::fill(gcount.begin(), gcount.end(), 0.0);
      for (Eigen::Index i = 0; i < g.rows(); ++i)
        for (int k = 0; k < 3; ++k)
          if (const int t = slide->tie(i, k); t >= 0) {
            gsum[t] += g(i, k);
            gcount[t] += 1;
          }
      for (Eigen::Index i = 0; i < g.rows(); ++i)
        for (int k = 0; k < 3; ++k)
          if (const int t = slide->tie(i, k); t >= 0) g(i, k) = group_locked[t] ? 0.0 : gsum[t] / gcount[t];
    }
    if (locked.empty()) return;
    for (Eigen::Index i = 0; i < g.rows(); ++i)
      if (locked[i]) g.row(i).setZero();
  };
  auto dot = [](const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) { return (a.array() * b.array()).sum(); };
  Eigen::MatrixX3d g;
  double e = energy(V, &g);
  mask(g);
  std::deque<std::pair<Eigen::MatrixX3d, Eigen::MatrixX3d>> hist;  // (s, y)
  long long it = 0;
  for (; it < max_iter; ++it) {
    const double gnorm = std::sqrt(dot(g, g));
    if (!(gnorm > 1e-14 * (1 + std::abs(e)))) break;
    Eigen::MatrixX3d q = g;
    std::vector<double> alpha(hist.size());
    for (int k = static_cast<int>(hist.size()) - 1; k >= 0; --k) {
      alpha[k] = dot(hist[k].first, q) / dot(hist[k].second, hist[k].first);
      q -= alpha[k] * hist[k].second;
    }
    if (!hist.empty()) q *= dot(hist.back().first, hist.back().second) / dot(hist.back().second, hist.back().second);
    else q /= gnorm;  // first step: unit length
    for (size_t k = 0; k < hist.size(); ++k) {
      const double beta = dot(hist[k].second, q) / dot(hist[k].second, hist[k].first);
      q += (alpha[k] - beta) * hist[k].first;
    }
    Eigen::MatrixX3d d = -q;
    double slope = dot(g, d);
    if (!(slope < 0)) {  // not a descent direction: restart from the gradient
      hist.clear();
      d = -g / gnorm;
      slope = dot(g, d);
    }
    double step = 1, e_new = 0;
    Eigen::MatrixX3d Vn, gn;
    bool ok = false;
    for (int b = 0; b < 40; ++b, step *= 0.5) {
      Vn = V + step * d;
      e_new = energy(Vn, nullptr);
      if (std::isfinite(e_new) && e_new <= e + 1e-4 * step * slope) {
        ok = true;
        break;
      }
    }
    if (!ok) break;
    energy.gradient(Vn, gn);  // e_new and the corners' slots are Vn's
    mask(gn);
    Eigen::MatrixX3d s = Vn - V, y = gn - g;
    V = std::move(Vn);
    const bool converged = std::abs(e - e_new) <= 1e-9 * std::abs(e);
    e = e_new;
    g = std::move(gn);
    if (dot(s, y) > 1e-300) {
      hist.emplace_back(std::move(s), std::move(y));
      if (static_cast<int>(hist.size()) > memory) hist.pop_front();
    }
    if (converged) break;
  }
  return it;
}

}  // namespace

Eigen::VectorXd corner_determinants(const CornerMesh& cm, const Eigen::MatrixX3d& V) {
  Eigen::VectorXd d(cm.corners.rows());
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, cm.corners.rows(), 4096), [&](const tbb::blocked_range<Eigen::Index>& r) {
    for (Eigen::Index c = r.begin(); c < r.end(); ++c)
      d[c] = (edge_matrix(cm, V, c) * cm.inverse_reference[c]).determinant();
  });
  return d;
}

UntangleReport untangle(const CornerMesh& cm, const std::vector<char>& locked, const UntangleOptions& o,
                        Eigen::MatrixX3d& V, const Slide* slide, const Anchors* anchors) {
  UntangleReport r;
  const Eigen::Index nc = cm.corners.rows();
  std::vector<char> active(nc, 1);
  if (!locked.empty())
    for (Eigen::Index c = 0; c < nc; ++c) {
      bool all = true;
      for (int k = 0; k < 4; ++k) all = all && (cm.corners(c, k) < 0 || locked[cm.corners(c, k)]);
      active[c] = !all;
    }
  auto min_det = [&](long long* inverted) {
    const Eigen::VectorXd d = corner_determinants(cm, V);
    *inverted = (d.array() <= 0).count();
    return nc > 0 ? d.minCoeff() : 1.0;
  };
  double md = min_det(&r.inverted_before);
  r.min_det_before = md;
  r.inverted_after = r.inverted_before;
  r.min_det_after = md;
  if (nc == 0 || (o.stop_when_untangled && r.inverted_before == 0)) return r;
  // eps: start where the most inverted corner still has a finite, well-scaled energy
  double eps = md > 0 ? 1e-3 : std::min(o.max_eps, std::sqrt(1e-12 + 0.04 * md * md));
  double e_prev = Energy{cm, active, o.theta, eps, anchors}(V, nullptr);
  long long best = r.inverted_before;
  int stalled = 0;
  for (r.outer = 0; r.outer < o.max_outer && stalled < o.max_stalled;) {
    ++r.outer;
    const Energy energy{cm, active, o.theta, eps, anchors};
    r.inner += lbfgs(energy, locked, slide, o.max_inner, o.memory, V);
    const double e = energy(V, nullptr);
    long long inv = 0;
    md = min_det(&inv);
    r.inverted_after = inv;
    r.min_det_after = md;
    if (inv < best) {
      best = inv;
      stalled = 0;
    } else if (inv > 0) {
      ++stalled;
    }
    // Garanzha et al.'s schedule: shrink eps as fast as the energy falls
    const double sigma = std::max(1 - e / e_prev, 0.1);
    const double mu = (1 - sigma) * chi(md, eps);
    if (md < mu) eps = 2 * std::sqrt(mu * (mu - md));
    else eps = 1e-10;
    if (inv == 0 && (o.stop_when_untangled || std::abs(e_prev - e) <= 1e-4 * std::abs(e))) break;
    e_prev = Energy{cm, active, o.theta, eps, anchors}(V, nullptr);
  }
  return r;
}

}  // namespace hexmag
