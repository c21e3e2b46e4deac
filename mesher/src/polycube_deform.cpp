// The deformation of a tet mesh into its polycube (polycube.h, issue 8 step 2).
#include <algorithm>
#include <array>
#include <set>
#include <chrono>
#include <cmath>
#include <numeric>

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

// Split, one after another, every interior edge and then every interior triangle of `m` whose
// corners all share a plane (on_plane(v, k): the plane vertex v's coordinate k lies on, -1 none;
// vertices added get none).  Surface edges and triangles are those of F.
// @return the splits made
long long split_in_plane(const Eigen::MatrixX3i& F, const Eigen::MatrixX3i& on_plane, TetMesh& m) {
  const Eigen::Index nv0 = m.V.rows();
  auto plane = [&](int v, int k) { return v < nv0 ? on_plane(v, k) : -1; };
  auto share = [&](std::initializer_list<int> vs) {
    for (int k = 0; k < 3; ++k) {
      const int g = plane(*vs.begin(), k);
      bool all = g >= 0;
      for (const int v : vs) all = all && plane(v, k) == g;
      if (all) return true;
    }
    return false;
  };
  std::set<std::pair<int, int>> surface_edges;
  std::set<std::array<int, 3>> surface_faces;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    std::array<int, 3> t{F(f, 0), F(f, 1), F(f, 2)};
    std::sort(t.begin(), t.end());
    surface_faces.insert(t);
    for (int k = 0; k < 3; ++k) surface_edges.insert({std::min(F(f, k), F(f, (k + 1) % 3)), std::max(F(f, k), F(f, (k + 1) % 3))});
  }
  std::vector<Eigen::RowVector3d> V(m.V.rows());
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) V[v] = m.V.row(v);
  std::vector<Eigen::RowVector4i> T(m.T.rows());
  for (Eigen::Index t = 0; t < m.T.rows(); ++t) T[t] = m.T.row(t);
  std::vector<std::vector<int>> around(V.size());  // tets of each vertex
  for (size_t t = 0; t < T.size(); ++t)
    for (int i = 0; i < 4; ++i) around[T[t][i]].push_back(static_cast<int>(t));
  auto tets_with = [&](std::initializer_list<int> vs) {
    std::vector<int> out;
    for (const int t : around[*vs.begin()]) {
      bool all = true;
      for (const int v : vs) all = all && (T[t].array() == v).any();
      if (all) out.push_back(t);
    }
    return out;
  };
  // replace corner `from` of tet t by vertex `to` (in place) or in a new copy of t
  auto substitute = [&](int t, int from, int to, bool copy) {
    Eigen::RowVector4i e = T[t];
    for (int i = 0; i < 4; ++i)
      if (e[i] == from) e[i] = to;
    if (copy) {
      T.push_back(e);
      for (int i = 0; i < 4; ++i) around[e[i]].push_back(static_cast<int>(T.size()) - 1);
    } else {
      auto& l = around[from];
      l.erase(std::find(l.begin(), l.end(), t));
      around[to].push_back(t);
      T[t] = e;
    }
  };
  long long splits = 0;
  std::vector<std::pair<int, int>> edges;
  for (const auto& e : T)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const std::pair<int, int> ab{std::min(e[i], e[j]), std::max(e[i], e[j])};
        if (!surface_edges.count(ab) && share({ab.first, ab.second})) edges.push_back(ab);
      }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  for (const auto& [a, b] : edges) {
    const int mid = static_cast<int>(V.size());
    V.push_back(0.5 * (V[a] + V[b]));
    around.emplace_back();
    for (const int t : tets_with({a, b})) {
      substitute(t, a, mid, true);  // the copy keeps b
      substitute(t, b, mid, false);  // t keeps a
    }
    ++splits;
  }
  std::vector<std::array<int, 3>> faces;
  for (const auto& e : T)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> f{};
      for (int i = 0, n = 0; i < 4; ++i)
        if (i != skip) f[n++] = e[i];
      std::sort(f.begin(), f.end());
      if (!surface_faces.count(f) && share({f[0], f[1], f[2]})) faces.push_back(f);
    }
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  for (const auto& f : faces) {
    const int mid = static_cast<int>(V.size());
    V.push_back((V[f[0]] + V[f[1]] + V[f[2]]) / 3);
    around.emplace_back();
    for (const int t : tets_with({f[0], f[1], f[2]})) {
      substitute(t, f[0], mid, true);
      substitute(t, f[1], mid, true);
      substitute(t, f[2], mid, false);
    }
    ++splits;
  }
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (size_t v = 0; v < V.size(); ++v) m.V.row(static_cast<Eigen::Index>(v)) = V[v];
  m.T.resize(static_cast<Eigen::Index>(T.size()), 4);
  for (size_t t = 0; t < T.size(); ++t) m.T.row(static_cast<Eigen::Index>(t)) = T[t];
  return splits;
}

// Largest angle (degrees) of a surface triangle's normal to its label's direction, and the
// triangles where it exceeds 90 degrees.
double misfit_degrees(const Eigen::MatrixX3d& X, const Eigen::MatrixX3i& F, const PolycubeLabeling& lab, long long& turned) {
  double worst = 0;
  turned = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const double c = triangle_normal(X, F, f).dot(label_direction(Eigen::Matrix3d::Identity(), lab.label[f]));
    worst = std::max(worst, std::acos(std::clamp(c, -1.0, 1.0)) * 180 / std::acos(-1.0));
    turned += c < 0;
  }
  return worst;
}

}  // namespace

Status deform_to_polycube(const TetMesh& tets, const Eigen::MatrixX3i& F, const PolycubeLabeling& lab,
                          const PolycubeDeformParams& p, PolycubeMap& out, StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  if (lab.label.size() != F.rows()) return Status::error("polycube deformation: one label per surface triangle expected");
  if (!lab.valid()) return Status::error("polycube deformation: the labelling is no polycube (" + lab.problems() + ")");
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= tets.V.rows()) return Status::error("polycube deformation: a surface triangle is not on the tets");
  const Eigen::Index nv0 = tets.V.rows(), nf = F.rows();
  out = PolycubeMap{};
  // The planes: coordinate axis(c) of every vertex of chart c joins c's group; charts that
  // share a vertex on the same axis share their plane.
  const int nc = static_cast<int>(lab.chart_label.size());
  std::vector<int> parent(nc);
  std::iota(parent.begin(), parent.end(), 0);
  Eigen::MatrixX3i owner = Eigen::MatrixX3i::Constant(nv0, 3, -1);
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
  // An interior edge or triangle whose corners all lie on one plane would lie in that plane in
  // the polycube, with tets on both sides of it: some would have to invert.  Each is split at
  // its midpoint (centroid), a new free vertex (TetGen leaves such slivers under curved
  // surfaces: bunny00 had 374 tets with four corners on one plane).
  Eigen::MatrixX3i plane_of = Eigen::MatrixX3i::Constant(nv0, 3, -1);
  for (Eigen::Index v = 0; v < nv0; ++v)
    for (int k = 0; k < 3; ++k)
      if (owner(v, k) >= 0) plane_of(v, k) = group_of[find_root(parent, owner(v, k))];
  TetMesh volume{tets.V, tets.T};
  const long long splits = split_in_plane(F, plane_of, volume);
  const Eigen::Index nv = volume.V.rows();
  Slide slide;  // the new vertices lie on no plane
  slide.tie = Eigen::MatrixX3i::Constant(nv, 3, -1);
  slide.tie.topRows(nv0) = plane_of;
  // work in the frame's coordinates, where label l is the axis l / 2
  Eigen::MatrixX3d X = volume.V * lab.frame;
  const TetMesh reference{X, volume.T};
  CornerMesh cm = tet_corners(reference);
  const Eigen::Index tet_count = cm.corners.rows();
  misfit_degrees(X, F, lab, out.turned_labels);
  if (p.orient_weight > 0) {
    // Each surface triangle also as a prism towards its label's direction (untangle.h), as deep
    // as the mean surface edge: its barrier keeps the triangle from turning away from its label
    // during the rounds, and turns round those labelled so (a repair's merge labels some of a
    // chart's triangles more than 90 degrees from their normals: bunny00 340 of 9,500).  The
    // exact step would have to turn them over in their plane; without the prisms bunny00 kept
    // 272 turned and 231 tets inverted, with them none turned and 5 tets.
    Eigen::MatrixX3d dir(nf, 3);
    double depth = 0;
    for (Eigen::Index f = 0; f < nf; ++f) {
      dir.row(f) = label_direction(Eigen::Matrix3d::Identity(), lab.label[f]).transpose();
      for (int k = 0; k < 3; ++k) depth += (X.row(F(f, k)) - X.row(F(f, (k + 1) % 3))).norm() / static_cast<double>(3 * nf);
    }
    add_prism_corners(X, F, dir, depth, p.orient_weight, cm);
  }
  // 1. flattening rounds: each surface vertex pulled towards its planes through their present
  // mean coordinates, the pull (relative to the volume's shape energy, about 3 per unit volume
  // at rest) growing round by round; the energy's barrier keeps every tet positive
  const double vol = tet_volumes(reference).cwiseAbs().sum();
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
  out.misfit_deg = misfit_degrees(X, F, lab, out.turned_triangles);
  // 2. the exact step: every plane's coordinates to their mean, then untangled with the planes tied
  const std::vector<double> mean = plane_means(slide.tie, groups, X);
  for (Eigen::Index v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k)
      if (slide.tie(v, k) >= 0) X(v, k) = mean[slide.tie(v, k)];
  const UntangleReport u = untangle(cm, {}, p.untangle, X, &slide);
  inner += u.inner;
  out.inverted_tets = (corner_determinants(cm, X).head(tet_count).array() <= 0).count();  // tets, not prisms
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
  out.chart_plane.resize(nc);
  out.plane_axis.assign(groups, -1);
  for (int c = 0; c < nc; ++c) {
    out.chart_plane[c] = group_of[find_root(parent, c)];
    out.chart_offset[c] = plane[out.chart_plane[c]];
    out.plane_axis[out.chart_plane[c]] = lab.chart_label[c] / 2;
  }
  out.plane_offset = plane;
  out.plane_of = slide.tie;
  out.split_tets = splits;
  out.volume = std::move(volume);
  out.polycube = TetMesh{X, out.volume.T};
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->add("rounds", p.rounds);
    stats->add("split_tets", static_cast<double>(out.split_tets));
    stats->add("misfit_deg", out.misfit_deg);
    stats->add("turned_labels", static_cast<double>(out.turned_labels));
    stats->add("turned_triangles", static_cast<double>(out.turned_triangles));
    stats->add("planes", groups);
    stats->add("inverted_tets", static_cast<double>(out.inverted_tets));
    stats->add("untangle_iterations", static_cast<double>(inner));
  }
  if (out.inverted_tets > 0)
    return Status::error("polycube deformation: " + std::to_string(out.inverted_tets) + " tets stay inverted in the polycube");
  return {};
}

}  // namespace hexmag
