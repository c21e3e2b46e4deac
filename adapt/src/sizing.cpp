#include "hexmag/adapt/sizing.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "hexmag/map_back.h"
#include "hexmag/quality.h"
#include "hexmag/tetrahedralize.h"

namespace hexmag::adapt {

Eigen::VectorXd hex_scale_field(const HexMesh& mesh, const Eigen::VectorXd& eta, const SizingParams& p) {
  const Eigen::Index n = mesh.H.rows();
  Eigen::VectorXd g(n), vol(n), a_vol(n);  // a_vol: a_e V_e = eta_e^2 / h_e^2
  for (Eigen::Index e = 0; e < n; ++e) {
    vol[e] = std::max(std::abs(hex_volume(hex_points(mesh, e))), 1e-300);
    const double h = std::cbrt(vol[e]);
    a_vol[e] = eta[e] * eta[e] / (h * h);
    g[e] = std::pow(eta[e] * eta[e] / (vol[e] * h * h) + 1e-300, 0.2);
  }
  // The constant: s_e = clamp(g_e / ref, 1, max_scale) for the ref that minimizes the predicted
  // error of the next mesh at the same hex count.  With error density a_e = eta_e^2 / (V_e h_e^2)
  // (energy error ~ h^2 per unit volume), the next sizes are h_e' = H / s_e, where the uniform
  // size of the magnified volume is H ~ (sum V_e s_e^3)^(1/3) for a fixed count; so the error is
  //   E(ref) ~ (sum V_e s_e^3)^(2/3) * sum a_e V_e / s_e^2,
  // which charges every magnification its cost in hexes.  Candidates: g at every 2% of volume.
  std::vector<Eigen::Index> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return g[a] < g[b] || (g[a] == g[b] && a < b); });
  const double total = vol.sum();
  std::vector<double> candidates;
  double acc = 0, next = 0;
  for (Eigen::Index i : order) {
    acc += vol[i];
    if (acc >= next * total) {
      candidates.push_back(g[i]);
      next += 0.02;
    }
  }
  auto field = [&](double ref) {
    Eigen::VectorXd s(n);
    for (Eigen::Index e = 0; e < n; ++e) s[e] = std::clamp(ref > 0 ? g[e] / ref : 1.0, 1.0, p.max_scale);
    return s;
  };
  double best_ref = candidates.empty() ? 1 : candidates.back(), best_e = 1e300;
  for (double ref : candidates) {
    const Eigen::VectorXd s = field(ref);
    double cost = 0, err = 0;
    for (Eigen::Index e = 0; e < n; ++e) {
      cost += vol[e] * s[e] * s[e] * s[e];
      err += a_vol[e] / (s[e] * s[e]);
    }
    const double predicted = std::cbrt(cost * cost) * err;
    if (predicted < best_e) {
      best_e = predicted;
      best_ref = ref;
    }
  }
  return field(best_ref);
}

void grade_tet_field(const TetMesh& tets, double gradation, Eigen::VectorXd& s,
                     const std::vector<std::vector<int>>* neighbors) {
  std::vector<std::vector<int>> own;
  if (!neighbors) own = tet_neighbors(tets);
  const std::vector<std::vector<int>>& nbr = neighbors ? *neighbors : own;
  // raise every factor to at least its neighbours' / gradation, to a fixed point
  for (bool changed = true; changed;) {
    changed = false;
    for (Eigen::Index t = 0; t < s.size(); ++t)
      for (const int u : nbr[t])
        if (s[u] / gradation > s[t] * (1 + 1e-12)) {
          s[t] = s[u] / gradation;
          changed = true;
        }
  }
}

TetMesh hex_to_tets(const HexMesh& mesh) {
  // the 6 tets around the diagonal 0-6 of the VTK hex
  static constexpr int kSplit[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6}, {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
  TetMesh t;
  t.V = mesh.V;
  t.T.resize(6 * mesh.H.rows(), 4);
  for (Eigen::Index e = 0; e < mesh.H.rows(); ++e)
    for (int k = 0; k < 6; ++k)
      for (int j = 0; j < 4; ++j) t.T(6 * e + k, j) = mesh.H(e, kSplit[k][j]);
  return t;
}

Eigen::VectorXd tet_scale_field(const TetMesh& tets, const HexMesh& mesh, const Eigen::VectorXd& hex_scale,
                                const SizingParams& p) {
  const TetMesh split = hex_to_tets(mesh);
  const TetLocator locator(split);
  const Eigen::Index nt = tets.T.rows();
  Eigen::VectorXd s(nt);
  for (Eigen::Index t = 0; t < nt; ++t) {
    int k = -1;
    Eigen::Vector4d bary;
    locator.locate(tet_centroid(tets, t), k, bary);
    s[t] = hex_scale[k / 6];
  }
  const std::vector<std::vector<int>> nbr = tet_neighbors(tets);
  for (int sweep = 0; sweep < p.smoothing; ++sweep) {
    Eigen::VectorXd next = s;
    for (Eigen::Index t = 0; t < nt; ++t) {
      double sum = s[t];
      for (int u : nbr[t]) sum += s[u];
      next[t] = sum / static_cast<double>(1 + nbr[t].size());
    }
    s = next;
  }
  grade_tet_field(tets, p.gradation, s, &nbr);
  return s.cwiseMax(1.0).cwiseMin(p.max_scale);
}

Status rois_from_scale(const Segmentation& base, const TetMesh& tets, const Eigen::VectorXd& tet_scale,
                       const RoiClusterParams& p, Segmentation& out, int* rois) {
  out = base;
  for (auto& g : out.segments) {
    g.roi = false;
    g.scale = {1, 1, 1};
  }
  if (rois) *rois = 0;
  const TriMesh& s = base.surface;
  const Eigen::Index nf = s.F.rows();
  if (tet_scale.size() != tets.T.rows()) return Status::error("ROI clusters: one factor per tet expected");
  // each surface face's factor: that of the tet it bounds
  const std::vector<int> tet_of = face_tets(tets, s.F);
  Eigen::VectorXd factor(nf);
  for (Eigen::Index f = 0; f < nf; ++f) {
    if (tet_of[f] < 0) return Status::error("ROI clusters: surface face " + std::to_string(f) + " bounds no tet");
    factor[f] = tet_scale[tet_of[f]];
  }
  const FaceClusters fc =
      refinement_clusters(s, factor, [](int) { return true; }, p.min_factor, p.min_area_fraction, p.max_rois);
  const std::vector<int>& order = fc.kept;
  const std::vector<int>& cluster = fc.cluster;
  // a cluster covering the whole surface leaves no base for its box: magnify_volume needs one
  double kept = 0;
  for (const int c : order) kept += fc.area[c];
  if (order.empty() || kept >= 0.999 * fc.surface_area) return {};
  std::vector<int> segment_of(fc.area.size(), 0);
  for (size_t k = 0; k < order.size(); ++k) segment_of[order[k]] = static_cast<int>(k) + 1;
  for (Eigen::Index f = 0; f < nf; ++f) out.face_segment[f] = cluster[f] >= 0 ? segment_of[cluster[f]] : 0;
  Status st = segments_from_labels(out);
  if (!st) return st;
  for (size_t k = 0; k < order.size(); ++k) {
    Segment& g = out.segments[k + 1];
    const double f = fc.mean_factor[order[k]];
    g.roi = true;
    g.scale = {f, f, f};
  }
  if (rois) *rois = static_cast<int>(order.size());
  return {};
}

}  // namespace hexmag::adapt
