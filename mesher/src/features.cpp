#include "hexmag/features.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>

namespace hexmag {

std::vector<int> surface_patches(const TriMesh& s, double crease_deg, int& count) {
  const double cos_max = std::cos(crease_deg * std::acos(-1.0) / 180.0);
  std::vector<Eigen::Vector3d> n(s.F.rows());
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) n[f] = triangle_normal(s.V, s.F, f);
  return face_components(
      s.F, [](int) { return true; }, [&](int f, int g) { return n[g].dot(n[f]) >= cos_max; }, &count);
}

namespace {

// The labels of each vertex's triangles, in the order met, each once; label(f) < 0: none.
std::vector<std::vector<int>> vertex_face_labels(const TriMesh& s, const std::function<int(Eigen::Index)>& label) {
  std::vector<std::vector<int>> vl(s.V.rows());
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const int p = label(f);
    if (p < 0) continue;
    for (int k = 0; k < 3; ++k) {
      auto& l = vl[s.F(f, k)];
      if (std::find(l.begin(), l.end(), p) == l.end()) l.push_back(p);
    }
  }
  return vl;
}

}  // namespace

PatchSurface::PatchSurface(const TriMesh& surface, const std::vector<int>& face_patch, int count)
    : surface_(surface),
      faces_(std::max(count, 0)),
      vertex_patches_(vertex_face_labels(surface, [&](Eigen::Index f) {
        return face_patch[f] < count ? face_patch[f] : -1;
      })) {
  for (Eigen::Index f = 0; f < surface.F.rows(); ++f)
    if (face_patch[f] >= 0 && face_patch[f] < count) faces_[face_patch[f]].push_back(static_cast<int>(f));
  for (int P = 0; P < count; ++P) {
    if (faces_[P].empty()) {
      trees_.push_back(nullptr);
      continue;
    }
    Eigen::MatrixX3i F(static_cast<Eigen::Index>(faces_[P].size()), 3);
    for (size_t i = 0; i < faces_[P].size(); ++i) F.row(static_cast<Eigen::Index>(i)) = surface.F.row(faces_[P][i]);
    trees_.push_back(std::make_unique<TriangleTree>(surface.V, F));
  }
  for (const auto& [e, fs] : edge_faces_of(surface.F))
    if (fs.size() == 2 && face_patch[fs[0]] != face_patch[fs[1]]) {
      const int P = face_patch[fs[0]], Q = face_patch[fs[1]];
      creases_[{std::min(P, Q), std::max(P, Q)}].push_back({e.first, e.second});
    }
  for (Eigen::Index u = 0; u < surface.V.rows(); ++u)
    if (vertex_patches_[u].size() >= 3) corners_.push_back(static_cast<int>(u));
}

double PatchSurface::closest_on_patch(int P, const Eigen::Vector3d& x, Eigen::Vector3d* cp, Eigen::Vector3d* normal) const {
  if (P < 0 || P >= count() || !trees_[P]) return std::numeric_limits<double>::infinity();
  Eigen::Vector3d y;
  int f = -1;
  const double d2 = trees_[P]->squared_distance(x, &y, &f);
  if (cp) *cp = y;
  if (normal) *normal = triangle_normal(surface_.V, surface_.F, faces_[P][f]);
  return std::sqrt(d2);
}

double PatchSurface::closest_on_crease(int P, int Q, const Eigen::Vector3d& x, Eigen::Vector3d* cp,
                                       Eigen::Vector3d* dir) const {
  const auto it = creases_.find({std::min(P, Q), std::max(P, Q)});
  if (it == creases_.end()) return std::numeric_limits<double>::infinity();
  double best = std::numeric_limits<double>::infinity();
  for (const auto& e : it->second) {
    const Eigen::Vector3d a = surface_.V.row(e[0]).transpose(), b = surface_.V.row(e[1]).transpose();
    const Eigen::Vector3d y = closest_point_on_segment(x, a, b);
    const double d = (x - y).norm();
    if (d < best) {
      best = d;
      if (cp) *cp = y;
      if (dir) *dir = (b - a).normalized();
    }
  }
  return best;
}

double PatchSurface::closest_corner(const std::vector<int>& labels, const Eigen::Vector3d& x, Eigen::Vector3d* cp) const {
  double best = std::numeric_limits<double>::infinity();
  for (const int u : corners_) {
    int shared = 0;
    for (const int P : labels)
      shared += std::find(vertex_patches_[u].begin(), vertex_patches_[u].end(), P) != vertex_patches_[u].end();
    if (shared < 3) continue;
    const double d = (surface_.V.row(u).transpose() - x).norm();
    if (d < best) {
      best = d;
      if (cp) *cp = surface_.V.row(u).transpose();
    }
  }
  return best;
}

FeatureEdges::FeatureEdges(const TriMesh& s, double angle_deg) {
  const double cos_max = std::cos(angle_deg * std::acos(-1.0) / 180.0);
  const auto edge_faces = edge_faces_of(s.F);
  auto normal = [&](int f) { return triangle_normal(s.V, s.F, f); };
  std::map<int, int> valence;
  std::vector<Eigen::Vector3d> lo, hi;
  for (const auto& [e, fs] : edge_faces) {
    if (fs.size() != 2 || normal(fs[0]).dot(normal(fs[1])) >= cos_max) continue;
    a_.push_back(s.V.row(e.first).transpose());
    b_.push_back(s.V.row(e.second).transpose());
    lo.push_back(a_.back().cwiseMin(b_.back()));
    hi.push_back(a_.back().cwiseMax(b_.back()));
    ++valence[e.first];
    ++valence[e.second];
  }
  for (const auto& [v, n] : valence)
    if (n >= 3) corners_.push_back(s.V.row(v).transpose());
  tree_ = BoxTree(lo, hi);
}

double FeatureEdges::closest(const Eigen::Vector3d& p, Eigen::Vector3d* cp, Eigen::Vector3d* dir) const {
  double best = std::numeric_limits<double>::infinity();
  int bi = -1;
  Eigen::Vector3d bp = p;
  tree_.visit(
      [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
        return (p - p.cwiseMax(lo).cwiseMin(hi)).squaredNorm() < best;
      },
      [&](int i) {
        const Eigen::Vector3d q = closest_point_on_segment(p, a_[i], b_[i]);
        const double d2 = (p - q).squaredNorm();
        if (d2 < best) {
          best = d2;
          bi = i;
          bp = q;
        }
        return true;
      });
  if (bi < 0) return std::numeric_limits<double>::infinity();
  if (cp) *cp = bp;
  if (dir) *dir = (b_[bi] - a_[bi]).normalized();
  return std::sqrt(best);
}

double FeatureEdges::closest_corner(const Eigen::Vector3d& p, Eigen::Vector3d* corner) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : corners_) {
    const double d = (p - c).norm();
    if (d < best) {
      best = d;
      if (corner) *corner = c;
    }
  }
  return best;
}

PlanarPatches planar_patches(const TriMesh& s, double angle_deg, double dist_rel, double min_area_rel) {
  const Eigen::Index nf = s.F.rows();
  PlanarPatches out;
  out.face_patch = Eigen::VectorXi::Constant(nf, -1);
  if (nf == 0) return out;
  const double cos_max = std::cos(angle_deg * std::acos(-1.0) / 180.0);
  const double tol = dist_rel * (s.V.colwise().maxCoeff() - s.V.colwise().minCoeff()).norm();
  const auto edge_faces = edge_faces_of(s.F);
  std::vector<Eigen::Vector3d> n(nf);
  std::vector<double> a(nf);
  double total = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d e1 = s.V.row(s.F(f, 1)) - s.V.row(s.F(f, 0)), e2 = s.V.row(s.F(f, 2)) - s.V.row(s.F(f, 0));
    n[f] = triangle_normal(s.V, s.F, f);
    a[f] = 0.5 * e1.cross(e2).norm();
    total += a[f];
  }
  // Seeds in decreasing area, so a patch grows from its best-conditioned triangle.
  std::vector<int> order(nf);
  for (Eigen::Index f = 0; f < nf; ++f) order[f] = static_cast<int>(f);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return a[x] > a[y]; });
  Eigen::VectorXi label = Eigen::VectorXi::Constant(nf, -1);
  int next = 0;
  std::vector<int> stack, members;
  for (const int seed : order) {
    if (label[seed] >= 0) continue;
    const Eigen::Vector3d n0 = n[seed];
    const double d0 = n0.dot(s.V.row(s.F(seed, 0)).transpose());
    auto fits = [&](int f) {
      if (n[f].dot(n0) < cos_max) return false;
      for (int k = 0; k < 3; ++k)
        if (std::abs(n0.dot(s.V.row(s.F(f, k)).transpose()) - d0) > tol) return false;
      return true;
    };
    members.clear();
    stack.assign(1, seed);
    label[seed] = next;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      members.push_back(f);
      for (int k = 0; k < 3; ++k) {
        const int u = s.F(f, k), v = s.F(f, (k + 1) % 3);
        for (const int g : edge_faces.at({std::min(u, v), std::max(u, v)}))
          if (label[g] < 0 && fits(g)) {
            label[g] = next;
            stack.push_back(g);
          }
      }
    }
    double area = 0;
    Eigen::Vector3d nsum = Eigen::Vector3d::Zero();
    for (const int f : members) {
      area += a[f];
      nsum += a[f] * n[f];
    }
    if (area < min_area_rel * total) {
      for (const int f : members) label[f] = -2;  // visited, in no patch
      continue;
    }
    for (const int f : members) out.face_patch[f] = static_cast<int>(out.normal.size());
    out.normal.push_back(nsum.normalized());
    out.area.push_back(area);
    ++next;
  }
  return out;
}

namespace {

// The planar patches at each surface vertex.
std::vector<std::vector<int>> vertex_planar_patches(const TriMesh& s, const PlanarPatches& patches) {
  return vertex_face_labels(s, [&](Eigen::Index f) { return patches.face_patch[f]; });
}

}  // namespace

long long axis_plane_ties(const TriMesh& s, const PlanarPatches& patches, Eigen::MatrixX3i& tie) {
  const int np = static_cast<int>(patches.normal.size());
  std::vector<int> axis(np, -1);
  for (int p = 0; p < np; ++p)
    for (int k = 0; k < 3; ++k)
      if (std::abs(patches.normal[p][k]) > 1 - 1e-6) axis[p] = k;
  const std::vector<std::vector<int>> vp = vertex_planar_patches(s, patches);
  // patches of one plane (they meet at a vertex with the same axis) share a group
  std::vector<int> parent(np);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto all_axis = [&](const std::vector<int>& l) {
    return !l.empty() && std::all_of(l.begin(), l.end(), [&](int p) { return axis[p] >= 0; });
  };
  for (Eigen::Index v = 0; v < s.V.rows(); ++v)
    if (all_axis(vp[v]))
      for (const int a : vp[v])
        for (const int b : vp[v])
          if (axis[a] == axis[b]) parent[root(a)] = root(b);
  long long n = 0;
  for (Eigen::Index v = 0; v < s.V.rows(); ++v) {
    if (!all_axis(vp[v])) continue;
    for (const int p : vp[v]) tie(v, axis[p]) = root(p);
    ++n;
  }
  return n;
}

long long planar_patch_constraints(const TriMesh& s, const PlanarPatches& patches, Slide& slide,
                                   std::vector<char>& locked) {
  const double sin_min = std::sin(20 * std::acos(-1.0) / 180.0);
  std::vector<std::vector<int>> vp = vertex_planar_patches(s, patches);
  long long constrained = 0;
  for (Eigen::Index v = 0; v < s.V.rows(); ++v) {
    if (vp[v].empty() || locked[v]) continue;
    // Largest patches first: their planes matter most where the span must drop one.
    std::sort(vp[v].begin(), vp[v].end(), [&](int x, int y) { return patches.area[x] > patches.area[y]; });
    std::vector<Eigen::Vector3d> basis;
    for (const int p : vp[v]) {
      Eigen::Vector3d r = patches.normal[p];
      for (const auto& b : basis) r -= r.dot(b) * b;
      if (r.norm() >= sin_min) basis.push_back(r.normalized());
      if (basis.size() == 3) break;
    }
    ++constrained;
    if (basis.size() == 3) {
      locked[v] = 1;
      continue;
    }
    slide.n1.row(v) = basis[0].transpose();
    if (basis.size() == 2) slide.n2.row(v) = basis[1].transpose();
  }
  return constrained;
}

}  // namespace hexmag
