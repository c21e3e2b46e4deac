#include "hexmag/polycube.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "adapters/cgal_adapters.h"
#include "hexmag/aabb.h"

namespace hexmag {

namespace {

// The interior edges of a closed surface as face pairs, with their lengths, and the faces
// round every edge.
struct FaceGraph {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  std::vector<double> length;
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
};

FaceGraph face_graph(const TriMesh& s) {
  FaceGraph g;
  g.edge_faces = edge_faces_of(s.F);
  for (const auto& [e, fs] : g.edge_faces) {
    if (fs.size() != 2) continue;
    g.pairs.emplace_back(static_cast<std::size_t>(fs[0]), static_cast<std::size_t>(fs[1]));
    g.length.push_back((s.V.row(e.first) - s.V.row(e.second)).norm());
  }
  return g;
}

}  // namespace

double problem_score(const PolycubeLabeling& lab) {
  return 3.0 * static_cast<double>(lab.opposite_adjacent) + 2.0 * static_cast<double>(lab.bad_corners) +
         static_cast<double>(lab.few_corner_charts + lab.small_charts);
}

Eigen::Vector3d label_direction(const Eigen::Matrix3d& frame, int l) {
  return (l % 2 == 0 ? 1.0 : -1.0) * frame.col(l / 2);
}

int nearest_label(const Eigen::Matrix3d& frame, const Eigen::Vector3d& n) {
  int best = 0;
  for (int l = 1; l < 6; ++l)
    if (n.dot(label_direction(frame, l)) > n.dot(label_direction(frame, best))) best = l;
  return best;
}

Eigen::MatrixX3i polycube_label_colours(const Eigen::VectorXi& label) {
  static const int kColour[6][3] = {{220, 50, 50}, {120, 20, 20}, {50, 200, 50}, {20, 100, 20}, {60, 90, 230}, {20, 30, 120}};
  Eigen::MatrixX3i colours(label.size(), 3);
  for (Eigen::Index f = 0; f < colours.rows(); ++f)
    for (int k = 0; k < 3; ++k) colours(f, k) = kColour[label[f]][k];
  return colours;
}

Eigen::Matrix3d volume_principal_axes(const TriMesh& s) {
  // signed tets from a point near the surface's centre to each triangle: their volumes, first
  // and second moments sum to those of the enclosed volume
  const Eigen::Vector3d o = s.V.colwise().mean().transpose();
  double vol = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d a = s.V.row(s.F(f, 0)).transpose() - o, b = s.V.row(s.F(f, 1)).transpose() - o,
                          c = s.V.row(s.F(f, 2)).transpose() - o;
    const double v = a.dot(b.cross(c)) / 6;
    const Eigen::Vector3d sum = a + b + c;  // the apex is the origin
    vol += v;
    first += v * sum / 4;
    second += v / 20 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + sum * sum.transpose());
  }
  if (!(std::abs(vol) > 0)) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d centre = first / vol;
  const Eigen::Matrix3d cov = second / vol - centre * centre.transpose();
  Eigen::Matrix3d R = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().rowwise().reverse();
  if (R.determinant() < 0) R.col(2) *= -1;
  return R;
}

std::string PolycubeLabeling::problems() const {
  std::string s;
  auto add = [&](long long n, const char* what) {
    if (n == 0) return;
    if (!s.empty()) s += ", ";
    s += std::to_string(n) + " " + what;
  };
  add(opposite_adjacent, "chart pairs of opposite labels side by side");
  add(bad_corners, "corners not of three charts on three axes");
  add(few_corner_charts, "charts with fewer than four corners");
  add(small_charts, "charts too small");
  return s;
}

namespace {

// polycube_charts on the surface's graph made beforehand (the repair and the search ask many
// times).
void charts_on(const TriMesh& s, const FaceGraph& g, double min_chart_area, PolycubeLabeling& lab) {
  const Eigen::Index nf = s.F.rows();
  // charts: edge-connected triangles of one label, numbered by their first triangle
  int nc = 0;
  const std::vector<int> chart = face_components(
      s.F, g.edge_faces, [](int) { return true; }, [&](int f, int h) { return lab.label[h] == lab.label[f]; }, &nc);
  lab.chart = Eigen::Map<const Eigen::VectorXi>(chart.data(), nf);
  lab.chart_label.assign(nc, -1);
  lab.chart_area.assign(nc, 0);
  double total = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    total += triangle_area(s.V, s.F, f);
    lab.chart_area[chart[f]] += triangle_area(s.V, s.F, f);
    if (lab.chart_label[chart[f]] < 0) lab.chart_label[chart[f]] = lab.label[f];
  }
  // opposite neighbours
  lab.chart_beside_opposite.assign(nc, 0);
  lab.chart_offends.assign(nc, 0);
  std::set<std::pair<int, int>> opposite;
  for (const auto& [a, b] : g.pairs) {
    const int ca = lab.chart[a], cb = lab.chart[b];
    if (ca != cb && lab.chart_label[ca] == opposite_label(lab.chart_label[cb])) {
      opposite.insert({std::min(ca, cb), std::max(ca, cb)});
      lab.chart_beside_opposite[ca] = lab.chart_beside_opposite[cb] = 1;
    }
  }
  lab.opposite_adjacent = static_cast<long long>(opposite.size());
  // corners: the charts around each vertex
  std::vector<std::vector<int>> around(s.V.rows());
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      auto& l = around[s.F(f, k)];
      if (std::find(l.begin(), l.end(), lab.chart[f]) == l.end()) l.push_back(lab.chart[f]);
    }
  lab.corners.clear();
  lab.bad_corners = 0;
  std::vector<int> chart_corners(nc, 0);
  for (Eigen::Index v = 0; v < s.V.rows(); ++v) {
    const auto& cs = around[v];
    if (cs.size() < 3) continue;
    lab.corners.push_back(static_cast<int>(v));
    std::set<int> axes;
    for (const int c : cs) {
      axes.insert(lab.chart_label[c] / 2);
      ++chart_corners[c];
    }
    if (cs.size() != 3 || axes.size() != 3) {
      ++lab.bad_corners;
      for (const int c : cs) lab.chart_offends[c] = 1;
    }
  }
  lab.few_corner_charts = 0;
  lab.small_charts = 0;
  for (int c = 0; c < nc; ++c) {
    const bool few = chart_corners[c] < 4, small = lab.chart_area[c] < min_chart_area * total;
    lab.few_corner_charts += few;
    lab.small_charts += small;
    if (few || small || lab.chart_beside_opposite[c]) lab.chart_offends[c] = 1;
  }
}

}  // namespace

void polycube_charts(const TriMesh& s, double min_chart_area, PolycubeLabeling& lab) {
  charts_on(s, face_graph(s), min_chart_area, lab);
}

Status label_polycube(const TriMesh& s, const Eigen::Matrix3d& frame, const PolycubeLabelParams& p, PolycubeLabeling& out,
                      StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Index nf = s.F.rows();
  if (nf == 0) return Status::error("polycube labelling: the surface has no triangles");
  out = PolycubeLabeling{};
  out.frame = frame;
  std::vector<Eigen::Vector3d> n(nf);
  std::vector<double> area(nf);
  double mean_area = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    n[f] = triangle_normal(s.V, s.F, f);
    area[f] = triangle_area(s.V, s.F, f);
    mean_area += area[f] / static_cast<double>(nf);
  }
  // 1. graph cut: misfit 1 - n.d per mean triangle area, boundaries per mean edge length
  const FaceGraph g = face_graph(s);
  double mean_len = 0;
  for (const double l : g.length) mean_len += l / static_cast<double>(std::max<size_t>(1, g.length.size()));
  std::vector<std::vector<double>> cost(6, std::vector<double>(nf));
  std::vector<std::size_t> labels(nf);
  for (Eigen::Index f = 0; f < nf; ++f) {
    double best = -2;
    for (int l = 0; l < 6; ++l) {
      const double c = n[f].dot(label_direction(frame, l));
      cost[l][f] = area[f] / mean_area * (1 - c);
      if (c > best) {
        best = c;
        labels[f] = static_cast<std::size_t>(l);
      }
    }
  }
  std::vector<double> ecost(g.length.size());
  for (size_t e = 0; e < g.length.size(); ++e) ecost[e] = p.compactness * g.length[e] / mean_len;
  cgal::alpha_expansion(g.pairs, ecost, cost, labels);
  out.label.resize(nf);
  for (Eigen::Index f = 0; f < nf; ++f) out.label[f] = static_cast<int>(labels[f]);
  // Teeth: a triangle with two of its neighbours in one other label has its three corners on
  // that chart boundary, a straight line in the polycube, where it and the tets on it flatten
  // (bear: 2 of the 7 tets left inverted).  It takes that label unless a neighbour opposes it.
  std::vector<std::vector<int>> nbr(nf);
  for (const auto& [a, b] : g.pairs) {
    nbr[a].push_back(static_cast<int>(b));
    nbr[b].push_back(static_cast<int>(a));
  }
  // @return the triangles relabelled
  auto remove_teeth = [&]() {
    long long total = 0;
    for (int pass = 0; pass < 100; ++pass) {
      long long changed = 0;
      for (Eigen::Index f = 0; f < nf; ++f) {
        for (const int a : nbr[f]) {
          const int l = out.label[a];
          if (l == out.label[f]) continue;
          int same = 0;
          bool opposed = false;
          for (const int b : nbr[f]) {
            same += out.label[b] == l;
            opposed = opposed || out.label[b] == opposite_label(l);
          }
          if (same >= 2 && !opposed) {
            out.label[f] = l;
            ++changed;
            ++total;
            break;
          }
        }
      }
      if (changed == 0) break;
    }
    out.teeth += total;
    return total;
  };
  remove_teeth();
  const Eigen::VectorXi cut = out.label;
  charts_on(s, g, p.min_chart_area, out);
  // 2. repair, one chart a round: the smallest offending chart takes the label of its neighbour
  // across the longest shared boundary (a merge), or, beside its opposite, the label its normals
  // fit best among those no neighbour opposes
  for (int round = 0; round < p.max_repair_rounds && !out.valid(); ++round) {
    const int nc = static_cast<int>(out.chart_label.size());
    std::vector<std::map<int, double>> shared(nc);  // chart -> neighbour -> boundary length
    for (size_t e = 0; e < g.pairs.size(); ++e) {
      const int a = out.chart[g.pairs[e].first], b = out.chart[g.pairs[e].second];
      if (a == b) continue;
      shared[a][b] += g.length[e];
      shared[b][a] += g.length[e];
    }
    int worst = -1;
    for (int c = 0; c < nc; ++c)
      if (out.chart_offends[c] && (worst < 0 || out.chart_area[c] < out.chart_area[worst])) worst = c;
    if (worst < 0 || shared[worst].empty()) break;
    int to = -1;
    if (out.chart_beside_opposite[worst]) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (Eigen::Index f = 0; f < nf; ++f)
        if (out.chart[f] == worst) sum += area[f] * n[f];
      double best = -1e300;
      for (int l = 0; l < 6; ++l) {
        if (l == out.chart_label[worst]) continue;
        bool opposed = false;
        for (const auto& [d, len] : shared[worst]) opposed = opposed || out.chart_label[d] == opposite_label(l);
        const double fit = sum.dot(label_direction(frame, l));
        if (!opposed && fit > best) {
          best = fit;
          to = l;
        }
      }
    }
    if (to < 0) {
      double longest = -1;
      for (const auto& [d, len] : shared[worst])
        if (len > longest && out.chart_label[d] != opposite_label(out.chart_label[worst])) {
          longest = len;
          to = out.chart_label[d];
        }
    }
    if (to < 0) break;
    for (Eigen::Index f = 0; f < nf; ++f)
      if (out.chart[f] == worst) out.label[f] = to;
    ++out.repairs;
    charts_on(s, g, p.min_chart_area, out);
    // merged charts can leave teeth along their new boundaries
    if (out.valid() && remove_teeth() > 0) charts_on(s, g, p.min_chart_area, out);
  }
  // 3. Where that fails (its merges can swallow chart after chart until one or two are left:
  // the aligned bunny's labelling ended at 1 chart), a search from the graph cut's labelling
  // again.  Each round takes, of the relabellings of an offending chart to a neighbour's label
  // or to the label its normals fit best, the one of least problem_score plus the misfit it
  // adds, even when that is worse than now (a state seen before is not taken again); the best
  // state met is kept.
  if (!out.valid() && p.search_rounds > 0) {
    double total_area = 0;
    for (Eigen::Index f = 0; f < nf; ++f) total_area += area[f];
    const PolycubeLabeling greedy = out;
    out.label = cut;
    charts_on(s, g, p.min_chart_area, out);
    auto key = [&](const Eigen::VectorXi& l) { return std::string(reinterpret_cast<const char*>(l.data()), sizeof(int) * l.size()); };
    std::set<std::string> seen{key(out.label)};
    PolycubeLabeling best = out;
    double best_score = problem_score(out), misfit_now = 0;
    int searched = 0;
    for (int round = 0; round < p.search_rounds && !out.valid(); ++round) {
      const int nc = static_cast<int>(out.chart_label.size());
      std::vector<std::set<int>> beside(nc);
      for (const auto& [a, b] : g.pairs)
        if (const int ca = out.chart[a], cb = out.chart[b]; ca != cb) {
          beside[ca].insert(cb);
          beside[cb].insert(ca);
        }
      std::vector<Eigen::Vector3d> normal_sum(nc, Eigen::Vector3d::Zero());
      for (Eigen::Index f = 0; f < nf; ++f) normal_sum[out.chart[f]] += area[f] * n[f];
      std::vector<int> offending;
      for (int c = 0; c < nc; ++c)
        if (out.chart_offends[c]) offending.push_back(c);
      std::sort(offending.begin(), offending.end(), [&](int a, int b) { return out.chart_area[a] < out.chart_area[b]; });
      if (offending.size() > 16) offending.resize(16);
      double pick = std::numeric_limits<double>::infinity(), pick_misfit = 0;
      PolycubeLabeling next;
      for (const int c : offending) {
        std::set<int> labels;
        for (const int d : beside[c]) labels.insert(out.chart_label[d]);
        labels.insert(nearest_label(frame, normal_sum[c]));
        labels.erase(out.chart_label[c]);
        for (const int l : labels) {
          PolycubeLabeling trial = out;
          for (Eigen::Index f = 0; f < nf; ++f)
            if (out.chart[f] == c) trial.label[f] = l;
          if (seen.count(key(trial.label))) continue;
          charts_on(s, g, p.min_chart_area, trial);
          // the misfit of the labels, area-weighted 1 - n.d as a fraction of the surface,
          // counted from the graph cut's
          const double misfit =
              misfit_now + normal_sum[c].dot(label_direction(frame, out.chart_label[c]) - label_direction(frame, l)) / total_area;
          const double score = problem_score(trial) + p.search_misfit_weight * misfit;
          if (score < pick) {
            pick = score;
            pick_misfit = misfit;
            next = std::move(trial);
          }
        }
      }
      if (!(pick < std::numeric_limits<double>::infinity())) break;
      out = std::move(next);
      misfit_now = pick_misfit;
      seen.insert(key(out.label));
      ++searched;
      if (out.valid() || problem_score(out) < best_score) {
        best = out;
        best_score = problem_score(out);
      }
    }
    const int repairs = greedy.repairs + searched;
    out = best.valid() || best_score < problem_score(greedy) ? best : greedy;
    out.repairs = repairs;
    if (stats) stats->add("search_rounds", searched);
  }
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->add("charts", static_cast<double>(out.chart_label.size()));
    stats->add("corners", static_cast<double>(out.corners.size()));
    stats->add("repairs", out.repairs);
    stats->add("teeth", static_cast<double>(out.teeth));
  }
  if (!out.valid()) return Status::error("polycube labelling: " + out.problems() + " after " + std::to_string(out.repairs) + " repairs");
  return {};
}

}  // namespace hexmag
