// The deformation of a tet mesh into its polycube (polycube.h, issue 8 step 2).
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "hexmag/aabb.h"
#include "hexmag/polycube.h"
#include "hexmag/tetrahedralize.h"

namespace hexmag {

namespace {

// The mean coordinate of each plane's tied vertex coordinates.
std::vector<double> plane_means(const Eigen::MatrixX3i& tie, int planes, const Eigen::MatrixX3d& X) {
  std::vector<double> sum(planes, 0), count(planes, 0);
  for (Eigen::Index v = 0; v < X.rows(); ++v)
    for (int k = 0; k < 3; ++k)
      if (const int g = tie(v, k); g >= 0) {
        sum[g] += X(v, k);
        count[g] += 1;
      }
  for (int g = 0; g < planes; ++g) sum[g] /= std::max(1.0, count[g]);
  return sum;
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// A tet mesh as growable lists, with the tets of each vertex, for splitting its edges and
// triangles at their centroids.
class TetSplitter {
 public:
  explicit TetSplitter(const TetMesh& m) : V(m.V.rows()), T(m.T.rows()), around_(m.V.rows()) {
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) V[v] = m.V.row(v);
    for (Eigen::Index t = 0; t < m.T.rows(); ++t) {
      T[t] = m.T.row(t);
      for (int i = 0; i < 4; ++i) around_[T[t][i]].push_back(static_cast<int>(t));
    }
  }
  // A new vertex at the centroid of the edge or triangle `s`; each tet holding s becomes one
  // tet per vertex of s, with that vertex replaced by the new one.  @return the new vertex
  int split(const std::vector<int>& s) {
    const int mid = static_cast<int>(V.size());
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
    for (const int v : s) c += V[v] / static_cast<double>(s.size());
    V.push_back(c);
    around_.emplace_back();
    std::vector<int> holding;
    for (const int t : around_[s.front()]) {
      bool all = true;
      for (const int v : s) all = all && (T[t].array() == v).any();
      if (all) holding.push_back(t);
    }
    for (const int t : holding)
      for (size_t i = 0; i < s.size(); ++i) substitute(t, s[i], mid, i + 1 < s.size());
    made.push_back(s);
    return mid;
  }
  // The positions `given` (one row per original vertex) extended by the splits, each new vertex
  // at the centroid of what it split.
  Eigen::MatrixX3d extend(const Eigen::MatrixX3d& given) const {
    Eigen::MatrixX3d X(static_cast<Eigen::Index>(V.size()), 3);
    const Eigen::Index n0 = given.rows();
    X.topRows(n0) = given;
    for (size_t i = 0; i < made.size(); ++i) {
      Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
      for (const int v : made[i]) c += X.row(v) / static_cast<double>(made[i].size());
      X.row(n0 + static_cast<Eigen::Index>(i)) = c;
    }
    return X;
  }
  TetMesh mesh() const {
    TetMesh m;
    m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
    for (size_t v = 0; v < V.size(); ++v) m.V.row(static_cast<Eigen::Index>(v)) = V[v];
    m.T.resize(static_cast<Eigen::Index>(T.size()), 4);
    for (size_t t = 0; t < T.size(); ++t) m.T.row(static_cast<Eigen::Index>(t)) = T[t];
    return m;
  }
  std::vector<Eigen::RowVector3d> V;
  std::vector<Eigen::RowVector4i> T;
  std::vector<std::vector<int>> made;  ///< what each new vertex split, in order

 private:
  // replace corner `from` of tet t by vertex `to`, in place or in a new copy of t
  void substitute(int t, int from, int to, bool copy) {
    Eigen::RowVector4i e = T[t];
    for (int i = 0; i < 4; ++i)
      if (e[i] == from) e[i] = to;
    if (copy) {
      T.push_back(e);
      for (int i = 0; i < 4; ++i) around_[e[i]].push_back(static_cast<int>(T.size()) - 1);
    } else {
      auto& l = around_[from];
      l.erase(std::find(l.begin(), l.end(), t));
      around_[to].push_back(t);
      T[t] = e;
    }
  }
  std::vector<std::vector<int>> around_;
};

int tie_count(const Eigen::MatrixX3i& tie, int v) { return static_cast<int>((tie.row(v).array() >= 0).count()); }

// Split every chord: a surface edge inside a chart whose two ends lie on the chart's boundary
// (on two planes or three).  At a concave corner of the chart a chord would have to leave it:
// bear's -Z chart has one triangle at a corner of 270 degrees.  Each new vertex lies on its
// chart's plane; its two triangles become four.  `tie` gains a row per new vertex.
// @return the chords split
long long split_chords(const std::vector<int>& chart_label, const std::vector<int>& chart_plane, Eigen::MatrixX3i& F,
                       Eigen::VectorXi& face_chart, Eigen::MatrixX3i& tie, TetSplitter& sp) {
  std::vector<std::pair<int, int>> chords;
  for (const auto& [e, fs] : edge_faces_of(F))
    if (fs.size() == 2 && face_chart[fs[0]] == face_chart[fs[1]] && tie_count(tie, e.first) >= 2 && tie_count(tie, e.second) >= 2)
      chords.push_back(e);
  if (chords.empty()) return 0;
  std::vector<Eigen::RowVector3i> faces(F.rows());
  std::vector<int> chart(F.rows());
  std::vector<std::vector<int>> vertex_faces(sp.V.size());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    faces[f] = F.row(f);
    chart[f] = face_chart[f];
    for (int k = 0; k < 3; ++k) vertex_faces[F(f, k)].push_back(static_cast<int>(f));
  }
  std::vector<Eigen::RowVector3i> ties(tie.rows());
  for (Eigen::Index v = 0; v < tie.rows(); ++v) ties[v] = tie.row(v);
  for (const auto& [a, b] : chords) {
    std::vector<int> on_edge;
    for (const int f : vertex_faces[a])
      if ((faces[f].array() == b).any()) on_edge.push_back(f);
    const int mid = sp.split({a, b});
    vertex_faces.resize(sp.V.size());
    Eigen::RowVector3i t = Eigen::RowVector3i::Constant(-1);
    const int c = chart[on_edge.front()];
    t[chart_label[c] / 2] = chart_plane[c];
    ties.push_back(t);
    for (const int f : on_edge) {
      Eigen::RowVector3i copy = faces[f];
      for (int k = 0; k < 3; ++k) {
        if (faces[f][k] == b) faces[f][k] = mid;
        if (copy[k] == a) copy[k] = mid;
      }
      auto& l = vertex_faces[b];
      l.erase(std::find(l.begin(), l.end(), f));
      vertex_faces[mid].push_back(f);
      faces.push_back(copy);
      chart.push_back(chart[f]);
      for (int k = 0; k < 3; ++k) vertex_faces[copy[k]].push_back(static_cast<int>(faces.size()) - 1);
    }
  }
  F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  face_chart.resize(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    F.row(f) = faces[f];
    face_chart[f] = chart[f];
  }
  tie.resize(static_cast<Eigen::Index>(ties.size()), 3);
  for (Eigen::Index v = 0; v < tie.rows(); ++v) tie.row(v) = ties[v];
  return static_cast<long long>(chords.size());
}

// Split, one after another, every interior edge and then every interior triangle whose corners
// all lie on the surface F: the polycube's surface is laid out first and then held, so such an
// edge or triangle would be fixed with it, and the tets round it could not be untangled (the
// sphere with a magnified cylinder had a tet of four surface vertices across its cap's edge
// left inverted).  @return the splits made
long long split_surface_spans(const Eigen::MatrixX3i& F, TetSplitter& sp) {
  std::vector<char> on_surface(sp.V.size(), 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) on_surface[F(f, k)] = 1;
  auto on_the_surface = [&](const std::vector<int>& vs) {
    for (const int v : vs)
      if (v >= static_cast<int>(on_surface.size()) || !on_surface[v]) return false;
    return true;
  };
  std::set<std::vector<int>> surface;  // sorted edges and triangles of F
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    std::vector<int> t{F(f, 0), F(f, 1), F(f, 2)};
    std::sort(t.begin(), t.end());
    surface.insert(t);
    surface.insert({t[0], t[1]});
    surface.insert({t[0], t[2]});
    surface.insert({t[1], t[2]});
  }
  long long splits = 0;
  for (const size_t size : {2, 3}) {
    std::set<std::vector<int>> todo;
    for (const auto& e : sp.T)
      for (int mask = 0; mask < 16; ++mask) {
        std::vector<int> s;
        for (int i = 0; i < 4; ++i)
          if (mask >> i & 1) s.push_back(e[i]);
        if (s.size() != size) continue;
        std::sort(s.begin(), s.end());
        if (!surface.count(s) && on_the_surface(s)) todo.insert(s);
      }
    for (const auto& s : todo) sp.split(s);
    splits += static_cast<long long>(todo.size());
  }
  return splits;
}

// The polycube's edges laid out: every chain of surface edges between two charts runs from
// corner to corner along the line of its two planes, and its vertices get their third
// coordinate spaced by their arc lengths in `reference` between the two corners'.
// @return the chains laid out
long long layout_edges(const Eigen::MatrixX3i& F, const Eigen::VectorXi& face_chart, const Eigen::MatrixX3i& tie,
                       const Eigen::MatrixX3d& reference, Eigen::MatrixX3d& X) {
  std::map<int, std::vector<int>> next;  // per vertex, its neighbours along chart boundaries
  for (const auto& [e, fs] : edge_faces_of(F))
    if (fs.size() == 2 && face_chart[fs[0]] != face_chart[fs[1]]) {
      next[e.first].push_back(e.second);
      next[e.second].push_back(e.first);
    }
  std::set<std::pair<int, int>> walked;
  long long chains = 0;
  for (const auto& [a, around] : next) {
    if (tie_count(tie, a) != 3) continue;
    for (const int first : around) {
      if (walked.count({a, first})) continue;
      std::vector<int> path{a, first};
      bool chain = true;  // a path of two-plane vertices to another corner
      while (chain && tie_count(tie, path.back()) != 3) {
        const auto& nb = next[path.back()];
        chain = tie_count(tie, path.back()) == 2 && nb.size() == 2 && static_cast<Eigen::Index>(path.size()) <= F.rows();
        if (chain) path.push_back(nb[0] == path[path.size() - 2] ? nb[1] : nb[0]);
      }
      for (size_t i = 0; i + 1 < path.size(); ++i) walked.insert({path[i + 1], path[i]});
      if (!chain || path.size() < 3) continue;
      int axis = 0;
      while (axis < 2 && tie(path[1], axis) >= 0) ++axis;
      std::vector<double> s(path.size(), 0);
      for (size_t i = 1; i < path.size(); ++i) s[i] = s[i - 1] + (reference.row(path[i]) - reference.row(path[i - 1])).norm();
      const double x0 = X(path.front(), axis), x1 = X(path.back(), axis);
      for (size_t i = 1; i + 1 < path.size(); ++i) X(path[i], axis) = x0 + (x1 - x0) * s[i] / s.back();
      ++chains;
    }
  }
  return chains;
}

// Plane offsets near `offset` that keep the order the flattened surface X has between the
// planes around each chart: the planes' mean coordinates can cross where X has them the other
// way round locally (the sphere with a magnified cylinder wider than the sphere: the step
// between them is a ring of a chart, whose inner boundary lies on the sphere's sides' planes
// in X, but the cylinder's sides' means lie inside the sphere's, and the snap turns the ring
// over).  Per chart and axis, every two planes its boundary meets are ordered by the mean
// coordinates of the chart's vertices on them; summed over the charts, a pair's order is kept
// at least `gap` apart, by projections onto the pairs' constraints in turn until none is
// violated.
// @return the pairs closer than `gap` or the wrong way round in `offset`
long long keep_local_order(const Eigen::MatrixX3i& F, const Eigen::VectorXi& face_chart, const Eigen::VectorXi& face_label,
                           const Eigen::MatrixX3i& tie, const std::vector<int>& plane_axis, const Eigen::MatrixX3d& X,
                           double gap, std::vector<double>& offset) {
  std::set<std::pair<int, int>> chart_vertex;
  std::map<std::pair<int, int>, std::pair<double, double>> at;  // (chart, plane): sum, count
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int v = F(f, i), c = face_chart[f];
      if (!chart_vertex.insert({c, v}).second) continue;
      for (int k = 0; k < 3; ++k)
        if (const int g = tie(v, k); g >= 0 && k != face_label[f] / 2) {
          auto& [sum, count] = at[{c, g}];
          sum += X(v, k);
          count += 1;
        }
    }
  std::map<std::pair<int, int>, double> vote;  // (g, h), g < h: sum of x_h - x_g over the charts
  for (auto a = at.begin(); a != at.end(); ++a)
    for (auto b = std::next(a); b != at.end() && b->first.first == a->first.first; ++b) {
      const int g = a->first.second, h = b->first.second;  // g < h: the map's order
      if (plane_axis[g] != plane_axis[h]) continue;
      vote[{g, h}] += b->second.first / b->second.second - a->second.first / a->second.second;
    }
  std::vector<std::pair<int, int>> below;  // (lower, upper)
  long long reordered = 0;
  for (const auto& [gh, v] : vote) {
    below.push_back(v > 0 ? gh : std::make_pair(gh.second, gh.first));
    reordered += offset[below.back().second] - offset[below.back().first] < gap;
  }
  for (int sweep = 0; sweep < 1000; ++sweep) {
    double worst = 0;
    for (const auto& [lo, hi] : below)
      if (const double d = gap - (offset[hi] - offset[lo]); d > 0) {
        offset[lo] -= d / 2;
        offset[hi] += d / 2;
        worst = std::max(worst, d);
      }
    if (worst <= 1e-9 * gap) break;
  }
  return reordered;
}

// Largest angle (degrees) of a surface triangle's normal to its label's direction, and the
// triangles where it exceeds 90 degrees.
double misfit_degrees(const Eigen::MatrixX3d& X, const Eigen::MatrixX3i& F, const Eigen::VectorXi& label, long long& turned) {
  double worst = 0;
  turned = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const double c = triangle_normal(X, F, f).dot(label_direction(Eigen::Matrix3d::Identity(), label[f]));
    worst = std::max(worst, std::acos(std::clamp(c, -1.0, 1.0)) * 180 / std::acos(-1.0));
    turned += c < 0;
  }
  return worst;
}

double mean_edge(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  double sum = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) sum += (V.row(F(f, k)) - V.row(F(f, (k + 1) % 3))).norm();
  return sum / static_cast<double>(std::max<Eigen::Index>(1, 3 * F.rows()));
}

// Each surface triangle as a prism towards its label's direction (untangle.h), as deep as the
// mean surface edge in `reference`.
void add_label_prisms(const Eigen::MatrixX3d& reference, const Eigen::MatrixX3i& F, const Eigen::VectorXi& label,
                      double weight, CornerMesh& cm) {
  Eigen::MatrixX3d dir(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) dir.row(f) = label_direction(Eigen::Matrix3d::Identity(), label[f]).transpose();
  add_prism_corners(reference, F, dir, mean_edge(reference, F), weight, cm);
}

// Area-weighted mean angle (degrees) of the triangles' normals to their nearest axes.
double mean_axis_angle(const Eigen::MatrixX3d& X, const Eigen::MatrixX3i& F) {
  double sum = 0, area = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d n = triangle_normal(X, F, f);
    const double a = triangle_area(X, F, f);
    sum += a * std::acos(std::clamp(n.cwiseAbs().maxCoeff(), 0.0, 1.0));
    area += a;
  }
  return area > 0 ? sum / area * 180 / std::acos(-1.0) : 0;
}

}  // namespace

TriMesh polycube_surface(const PolycubeMap& pm) {
  std::vector<int> index(pm.polycube.V.rows(), -1);
  for (Eigen::Index f = 0; f < pm.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) index[pm.faces(f, k)] = 0;
  TriMesh s;
  int n = 0;
  for (int& i : index)
    if (i == 0) i = n++;
  s.V.resize(n, 3);
  for (size_t v = 0; v < index.size(); ++v)
    if (index[v] >= 0) s.V.row(index[v]) = pm.polycube.V.row(static_cast<Eigen::Index>(v));
  s.F.resize(pm.faces.rows(), 3);
  for (Eigen::Index f = 0; f < pm.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) s.F(f, k) = index[pm.faces(f, k)];
  return s;
}

Status align_to_axes(const TetMesh& tets, const Eigen::MatrixX3i& F, const Eigen::Matrix3d& frame,
                     const PolycubeAlignParams& p, Eigen::MatrixX3d& V, StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  V = tets.V;
  if (p.rounds < 0 || !(p.weight > 0) || !(p.growth >= 1) || p.smoothing < 0)
    return Status::error("polycube alignment: rounds and smoothing >= 0, weight > 0 and growth >= 1 expected");
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= tets.V.rows()))
    return Status::error("polycube alignment: a surface triangle is not on the tets");
  const Eigen::MatrixX3d reference = tets.V * frame;  // in the frame's coordinates, whose axes are:
  const Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  if ((tet_volumes(TetMesh{reference, tets.T}).array() <= 0).any()) return Status::error("polycube alignment: a tet is inverted");
  const auto edge_faces = edge_faces_of(F);
  std::vector<std::vector<int>> beside(F.rows());  // edge neighbours of each triangle
  for (const auto& [e, fs] : edge_faces)
    for (const int a : fs)
      for (const int b : fs)
        if (a != b) beside[a].push_back(b);
  const double depth = mean_edge(reference, F);
  const CornerMesh tet = tet_corners(TetMesh{reference, tets.T});
  Eigen::MatrixX3d X = reference;
  const double before = mean_axis_angle(X, F);
  // surface edges whose two triangles' normals lie more than 90 degrees apart (a valley closed
  // into a fold, whose sides the labelling cannot tell apart)
  auto folds = [&](const Eigen::MatrixX3d& Y) {
    long long n = 0;
    for (const auto& [e, fs] : edge_faces)
      n += fs.size() == 2 && triangle_normal(Y, F, fs[0]).dot(triangle_normal(Y, F, fs[1])) < 0;
    return n;
  };
  const long long folds_before = folds(X);
  long long inner = 0, skipped = 0;
  double w = p.weight;
  for (int round = 0; round < p.rounds; ++round, w *= p.growth) {
    // the normals, area-weighted, averaged with their neighbours' `smoothing` times
    Eigen::MatrixX3d N(F.rows(), 3);
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      N.row(f) = Eigen::RowVector3d(X.row(F(f, 1)) - X.row(F(f, 0))).cross(Eigen::RowVector3d(X.row(F(f, 2)) - X.row(F(f, 0))));
    Eigen::MatrixX3d unit(F.rows(), 3);
    for (Eigen::Index f = 0; f < F.rows(); ++f) unit.row(f) = triangle_normal(X, F, f).transpose();
    for (int pass = 0; pass < p.smoothing; ++pass) {
      Eigen::MatrixX3d M = N;
      for (Eigen::Index f = 0; f < F.rows(); ++f)
        for (const int g : beside[f])
          if (unit.row(f).dot(unit.row(g)) > 0.5) M.row(f) += N.row(g);  // not across a crease
      N = M;
    }
    // a prism towards the nearest axis of each, unless the triangle itself faces away from it
    // (its prism would start inverted)
    std::vector<std::pair<int, Eigen::Vector3d>> kept;  // triangle, direction
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      const Eigen::Vector3d d = label_direction(axes, nearest_label(axes, N.row(f).transpose()));
      if (unit.row(f).dot(d.transpose()) > 0.2) kept.emplace_back(static_cast<int>(f), d);
    }
    Eigen::MatrixX3i Fk(static_cast<Eigen::Index>(kept.size()), 3);
    Eigen::MatrixX3d Dk(Fk.rows(), 3);
    for (Eigen::Index i = 0; i < Fk.rows(); ++i) {
      Fk.row(i) = F.row(kept[static_cast<size_t>(i)].first);
      Dk.row(i) = kept[static_cast<size_t>(i)].second.transpose();
    }
    skipped += F.rows() - Fk.rows();
    CornerMesh cm = tet;
    add_prism_corners(reference, Fk, Dk, depth, w, cm);
    inner += untangle(cm, {}, p.options, X).inner;
  }
  const long long inverted = (tet_volumes(TetMesh{X, tets.T}).array() <= 0).count();
  if (inverted == 0) V = X * frame.transpose();
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->add("rounds", p.rounds);
    stats->add("axis_angle_before", before);
    stats->add("axis_angle_after", mean_axis_angle(X, F));
    stats->add("folds_before", static_cast<double>(folds_before));
    stats->add("folds_after", static_cast<double>(folds(X)));
    stats->add("skipped_prisms", static_cast<double>(skipped));
    stats->add("inverted_tets", static_cast<double>(inverted));
    stats->add("untangle_iterations", static_cast<double>(inner));
  }
  if (inverted > 0) return Status::error("polycube alignment: " + std::to_string(inverted) + " tets inverted");
  return {};
}

long long snap_to_polycube(const PolycubeMap& pm, const Eigen::MatrixX3d& reference, const std::vector<double>& plane_offset,
                           const UntangleOptions& options, bool hold_planes, Eigen::MatrixX3d& X, long long* iterations) {
  const Eigen::Index nv = X.rows();
  for (Eigen::Index v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k)
      if (const int g = pm.plane_of(v, k); g >= 0) X(v, k) = plane_offset[g];
  const Eigen::MatrixX3d snapped = X;
  auto inverted = [&](const Eigen::MatrixX3d& Y) { return (tet_volumes(TetMesh{Y, pm.volume.T}).array() <= 0).count(); };
  Slide slide;
  slide.tie = pm.plane_of;
  const CornerMesh tet = tet_corners(TetMesh{reference, pm.volume.T});
  CornerMesh prisms;
  add_label_prisms(reference, pm.faces, pm.face_label, 1.0, prisms);
  // the surface first: the polycube's edges, then each chart's inside in its plane with its
  // boundary held, then the volume inside the surface
  layout_edges(pm.faces, pm.face_chart, pm.plane_of, reference, X);
  std::vector<char> on_surface(nv, 0), held(nv, 1);
  for (Eigen::Index f = 0; f < pm.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) on_surface[pm.faces(f, k)] = 1;
  for (Eigen::Index v = 0; v < nv; ++v) held[v] = !on_surface[v] || tie_count(pm.plane_of, v) >= 2;
  const UntangleReport charts = untangle(prisms, held, options, X, &slide);
  long long inner = charts.inner, left = -1;
  std::vector<char> corner(nv, 0);
  if (hold_planes)
    for (Eigen::Index v = 0; v < nv; ++v) corner[v] = tie_count(pm.plane_of, v) == 3;
  CornerMesh both = tet;
  add_label_prisms(reference, pm.faces, pm.face_label, 1.0, both);
  if (charts.inverted_after == 0) {
    inner += untangle(tet, on_surface, options, X).inner;
    left = inverted(X);
    if (left == 0) {
      // and once more with the surface sliding in the planes, from the untangled polycube:
      // the held layout's chart insides and edge spacing are not the least distorted (pipe's
      // hexes average scaled Jacobian 0.919 from it, 0.939 after this)
      Eigen::MatrixX3d Y = X;
      inner += untangle(both, corner, options, Y, &slide).inner;
      if (inverted(Y) == 0) X = Y;
    }
  }
  if (left != 0) {
    // Where the planes' order leaves a chart no room the layout fails (elephant: 622 of 17,000
    // triangles inverted); then the whole volume, its surface sliding in the planes (and the
    // planes moving, unless held), from the snap.
    Eigen::MatrixX3d Y = snapped;
    inner += untangle(both, corner, options, Y, &slide).inner;
    if (const long long l = inverted(Y); left < 0 || l < left) {
      X = Y;
      left = l;
    }
  }
  // A few tets left inverted by a run that stalled are often freed by a fresh one from where it
  // ended (its eps and L-BFGS history start again): the magnified bear's last sliver, two of
  // whose corners are free, went in 4 eps updates.
  for (int restart = 0; restart < 2 && left > 0; ++restart) {
    Eigen::MatrixX3d Y = X;
    inner += untangle(both, corner, options, Y, &slide).inner;
    const long long l = inverted(Y);
    if (l >= left) break;
    X = Y;
    left = l;
  }
  if (iterations) *iterations = inner;
  return left;
}

Status deform_to_polycube(const TetMesh& tets, const Eigen::MatrixX3i& F, const PolycubeLabeling& lab,
                          const PolycubeDeformParams& p, PolycubeMap& out, StageStats* stats, const Eigen::MatrixX3d* start) {
  const auto t0 = std::chrono::steady_clock::now();
  if (lab.label.size() != F.rows()) return Status::error("polycube deformation: one label per surface triangle expected");
  if (!lab.valid()) return Status::error("polycube deformation: the labelling is no polycube (" + lab.problems() + ")");
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= tets.V.rows()) return Status::error("polycube deformation: a surface triangle is not on the tets");
  const Eigen::Index nv0 = tets.V.rows();
  out = PolycubeMap{};
  // The planes: coordinate axis(c) of every vertex of chart c joins c's group; charts that
  // share a vertex on the same axis share their plane.
  const int nc = static_cast<int>(lab.chart_label.size());
  std::vector<int> parent(nc);
  std::iota(parent.begin(), parent.end(), 0);
  Eigen::MatrixX3i owner = Eigen::MatrixX3i::Constant(nv0, 3, -1);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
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
  out.chart_plane.resize(nc);
  out.plane_axis.assign(groups, -1);
  for (int c = 0; c < nc; ++c) {
    out.chart_plane[c] = group_of[find_root(parent, c)];
    out.plane_axis[out.chart_plane[c]] = lab.chart_label[c] / 2;
  }
  Eigen::MatrixX3i plane_of = Eigen::MatrixX3i::Constant(nv0, 3, -1);
  for (Eigen::Index v = 0; v < nv0; ++v)
    for (int k = 0; k < 3; ++k)
      if (owner(v, k) >= 0) plane_of(v, k) = group_of[find_root(parent, owner(v, k))];
  // The chords are split first, then every interior edge or triangle whose corners all lie on
  // the surface, each at its midpoint (centroid), a new free vertex.  One whose corners lie on
  // one plane would lie in it in the polycube, with tets on both sides: some would have to
  // invert (TetGen leaves such slivers under curved surfaces: bunny00 had 374 tets with four
  // corners on one plane).
  TetSplitter splitter(tets);
  out.faces = F;
  out.face_chart = lab.chart;
  out.chords = split_chords(lab.chart_label, out.chart_plane, out.faces, out.face_chart, plane_of, splitter);
  out.split_tets = split_surface_spans(out.faces, splitter);
  out.volume = splitter.mesh();
  out.face_label.resize(out.faces.rows());
  for (Eigen::Index f = 0; f < out.faces.rows(); ++f) out.face_label[f] = lab.chart_label[out.face_chart[f]];
  const Eigen::MatrixX3i& Fs = out.faces;
  const Eigen::Index nv = out.volume.V.rows();
  out.plane_of = Eigen::MatrixX3i::Constant(nv, 3, -1);  // the vertices of the interior splits lie on no plane
  out.plane_of.topRows(plane_of.rows()) = plane_of;
  Slide slide;
  slide.tie = out.plane_of;
  // work in the frame's coordinates, where label l is the axis l / 2
  const Eigen::MatrixX3d reference = out.volume.V * lab.frame;
  if (start && start->rows() != nv0) return Status::error("polycube deformation: one start position per vertex expected");
  Eigen::MatrixX3d X = start ? Eigen::MatrixX3d(splitter.extend(*start) * lab.frame) : reference;
  if (start && (tet_volumes(TetMesh{X, out.volume.T}).array() <= 0).any())
    return Status::error("polycube deformation: the start positions invert a tet");
  CornerMesh cm = tet_corners(TetMesh{reference, out.volume.T});
  misfit_degrees(X, Fs, out.face_label, out.turned_labels);
  // Each surface triangle also as a prism towards its label's direction: its barrier keeps the
  // triangle from turning away from its label during the rounds, and turns round those
  // labelled so (a repair's merge labels some of a chart's triangles more than 90 degrees from
  // their normals: bunny00 340 of 9,500).  The exact step would have to turn them over in their
  // plane; without the prisms bunny00 kept 272 turned and 231 tets inverted, with them none
  // turned and 5 tets.
  if (p.orient_weight > 0) add_label_prisms(reference, Fs, out.face_label, p.orient_weight, cm);
  // 1. flattening rounds: each surface vertex pulled towards its planes through their present
  // mean coordinates, the pull (relative to the volume's shape energy, about 3 per unit volume
  // at rest) growing round by round; the energy's barrier keeps every tet positive
  const double vol = tet_volumes(TetMesh{reference, out.volume.T}).cwiseAbs().sum();
  long long tied_vertices = 0;
  for (Eigen::Index v = 0; v < nv; ++v) tied_vertices += (slide.tie.row(v).array() >= 0).any();
  Anchors pull;
  pull.weight = Eigen::VectorXd::Zero(nv);
  double w = p.flatten_weight * vol / (static_cast<double>(std::max<long long>(1, tied_vertices)) * std::pow(vol, 2.0 / 3.0));
  long long inner = 0;
  for (int round = 0; round < p.rounds; ++round, w *= p.growth) {
    const std::vector<double> mean = plane_means(slide.tie, groups, X);
    pull.target = X;
    for (Eigen::Index v = 0; v < nv; ++v)
      for (int k = 0; k < 3; ++k)
        if (const int g = slide.tie(v, k); g >= 0) {
          pull.target(v, k) = mean[g];
          pull.weight[v] = w;
        }
    inner += untangle(cm, {}, p.flatten, X, nullptr, &pull).inner;
  }
  out.misfit_deg = misfit_degrees(X, Fs, out.face_label, out.turned_triangles);
  // 2. the exact step: every plane at its vertices' mean coordinate, the polycube's surface laid
  // out on the planes, then the volume inside it.  The planes keep the order X has round each
  // chart, two mean surface edges apart at least (the sphere with a magnified cylinder: one
  // edge left a tet inverted, half an edge one, two none).
  std::vector<double> offset = plane_means(slide.tie, groups, X);
  out.reordered_planes =
      keep_local_order(Fs, out.face_chart, out.face_label, slide.tie, out.plane_axis, X, 2 * mean_edge(reference, Fs), offset);
  long long snap_inner = 0;
  out.inverted_tets = snap_to_polycube(out, reference, offset, p.untangle, false, X, &snap_inner);
  inner += snap_inner;
  out.plane_offset = plane_means(slide.tie, groups, X);  // moved, where the second try kept
  for (Eigen::Index v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k)
      if (const int g = slide.tie(v, k); g >= 0) out.plane_error = std::max(out.plane_error, std::abs(X(v, k) - out.plane_offset[g]));
  out.chart_offset.resize(nc);
  for (int c = 0; c < nc; ++c) out.chart_offset[c] = out.plane_offset[out.chart_plane[c]];
  out.polycube = TetMesh{X, out.volume.T};
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->add("rounds", p.rounds);
    stats->add("chords", static_cast<double>(out.chords));
    stats->add("split_tets", static_cast<double>(out.split_tets));
    stats->add("misfit_deg", out.misfit_deg);
    stats->add("turned_labels", static_cast<double>(out.turned_labels));
    stats->add("turned_triangles", static_cast<double>(out.turned_triangles));
    stats->add("planes", groups);
    stats->add("reordered_planes", static_cast<double>(out.reordered_planes));
    stats->add("inverted_tets", static_cast<double>(out.inverted_tets));
    stats->add("untangle_iterations", static_cast<double>(inner));
  }
  if (out.inverted_tets > 0)
    return Status::error("polycube deformation: " + std::to_string(out.inverted_tets) + " tets stay inverted in the polycube");
  return {};
}

}  // namespace hexmag
