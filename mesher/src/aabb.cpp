#include "hexmag/aabb.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>
#include <vector>

namespace hexmag {

Eigen::Vector3d triangle_normal(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, Eigen::Index f) {
  const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return (b - a).cross(c - a).normalized();
}

double triangle_area(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, Eigen::Index f) {
  const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return 0.5 * (b - a).cross(c - a).norm();
}

double enclosed_volume(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  double volume = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    volume += a.dot(b.cross(c)) / 6;
  }
  return volume;
}

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = va + vb + vc;
  if (!(denom > 0)) return a;  // degenerate triangle
  return a + ab * (vb / denom) + ac * (vc / denom);
}

BoxTree::BoxTree(const std::vector<Eigen::Vector3d>& lo, const std::vector<Eigen::Vector3d>& hi) {
  const int n = static_cast<int>(lo.size());
  order.resize(n);
  std::vector<Eigen::Vector3d> centre(n);
  for (int i = 0; i < n; ++i) {
    order[i] = i;
    centre[i] = 0.5 * (lo[i] + hi[i]);
  }
  nodes.reserve(static_cast<size_t>(n) / 2 + 1);
  if (n > 0) build(0, n, lo, hi, centre);
}

int BoxTree::build(int begin, int end, const std::vector<Eigen::Vector3d>& lo, const std::vector<Eigen::Vector3d>& hi,
                   const std::vector<Eigen::Vector3d>& centre) {
  const int id = static_cast<int>(nodes.size());
  nodes.emplace_back();
  Eigen::Vector3d blo = lo[order[begin]], bhi = hi[order[begin]], clo = centre[order[begin]], chi = clo;
  for (int i = begin; i < end; ++i) {
    const int t = order[i];
    blo = blo.cwiseMin(lo[t]);
    bhi = bhi.cwiseMax(hi[t]);
    clo = clo.cwiseMin(centre[t]);
    chi = chi.cwiseMax(centre[t]);
  }
  nodes[id].lo = blo;
  nodes[id].hi = bhi;
  if (end - begin <= 4) {
    nodes[id].begin = begin;
    nodes[id].end = end;
    return id;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                   [&](int a, int b) { return centre[a][axis] < centre[b][axis]; });
  const int l = build(begin, mid, lo, hi, centre);
  const int r = build(mid, end, lo, hi, centre);
  nodes[id].left = l;
  nodes[id].right = r;
  return id;
}

namespace {
BoxTree triangle_boxes(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  std::vector<Eigen::Vector3d> lo(F.rows()), hi(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    lo[f] = hi[f] = V.row(F(f, 0)).transpose();
    for (int k = 1; k < 3; ++k) {
      lo[f] = lo[f].cwiseMin(V.row(F(f, k)).transpose());
      hi[f] = hi[f].cwiseMax(V.row(F(f, k)).transpose());
    }
  }
  return BoxTree(lo, hi);
}
}  // namespace

TriangleTree::TriangleTree(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F)
    : V_(V), F_(F), tree_(triangle_boxes(V, F)) {}

double TriangleTree::squared_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest,
                                      int* face) const {
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_point = p;
  int best_face = -1;
  if (tree_.nodes.empty()) return best;
  auto box_d2 = [&](const BoxTree::Node& n) {
    const Eigen::Vector3d d = (n.lo - p).cwiseMax(p - n.hi).cwiseMax(0.0);
    return d.squaredNorm();
  };
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const BoxTree::Node& n = tree_.nodes[stack[--top]];
    if (box_d2(n) >= best) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const int f = tree_.order[i];
        const Eigen::Vector3d q = closest_point_on_triangle(
            p, V_.row(F_(f, 0)).transpose(), V_.row(F_(f, 1)).transpose(),
            V_.row(F_(f, 2)).transpose());
        const double d2 = (q - p).squaredNorm();
        if (d2 < best) {
          best = d2;
          best_point = q;
          best_face = f;
        }
      }
      continue;
    }
    // Visit the nearer child first (pushed last).
    const double dl = box_d2(tree_.nodes[n.left]), dr = box_d2(tree_.nodes[n.right]);
    if (dl < dr) {
      stack[top++] = n.right;
      stack[top++] = n.left;
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  if (closest) *closest = best_point;
  if (face) *face = best_face;
  return best;
}

double TriangleTree::ray_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, int* face) const {
  double best = -1, limit = t_max;
  // slab test of a box against the ray's segment [0, limit]
  auto enter = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    double t0 = 0, t1 = limit;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-300) {
        if (o[a] < lo[a] || o[a] > hi[a]) return false;
        continue;
      }
      double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return false;
    }
    return true;
  };
  tree_.visit(enter, [&](int f) {
    const Eigen::Vector3d a = V_.row(F_(f, 0)).transpose(), e1 = V_.row(F_(f, 1)).transpose() - a,
                          e2 = V_.row(F_(f, 2)).transpose() - a;
    const Eigen::Vector3d pv = d.cross(e2);
    const double det = e1.dot(pv);
    if (std::abs(det) < 1e-300) return true;
    const Eigen::Vector3d tv = o - a;
    const double u = tv.dot(pv) / det;
    if (u < 0 || u > 1) return true;
    const Eigen::Vector3d qv = tv.cross(e1);
    const double v = d.dot(qv) / det;
    if (v < 0 || u + v > 1) return true;
    const double t = e2.dot(qv) / det;
    if (t > 0 && t <= limit) {
      limit = t;
      best = t;
      if (face) *face = f;
    }
    return true;
  });
  return best;
}

Eigen::Vector3d closest_point_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  return a + std::clamp((p - a).dot(d) / std::max(d.squaredNorm(), 1e-300), 0.0, 1.0) * d;
}

std::map<std::pair<int, int>, std::vector<int>> edge_faces_of(const Eigen::MatrixX3i& F) {
  std::map<std::pair<int, int>, std::vector<int>> out;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int u = F(f, k), v = F(f, (k + 1) % 3);
      out[{std::min(u, v), std::max(u, v)}].push_back(static_cast<int>(f));
    }
  return out;
}

std::vector<int> face_components(const Eigen::MatrixX3i& F, const std::function<bool(int)>& member,
                                 const std::function<bool(int, int)>& joins, int* count) {
  return face_components(F, edge_faces_of(F), member, joins, count);
}

long long surface_genus(const Eigen::MatrixX3i& F) {
  const auto edges = edge_faces_of(F);
  for (const auto& [e, fs] : edges)
    if (fs.size() != 2) return -1;
  int components = 0;
  face_components(F, edges, [](int) { return true; }, [](int, int) { return true; }, &components);
  std::vector<int> used(F.data(), F.data() + F.size());
  std::sort(used.begin(), used.end());
  const long long vertices = std::unique(used.begin(), used.end()) - used.begin();
  const long long euler = vertices - static_cast<long long>(edges.size()) + F.rows();
  return (2LL * components - euler) / 2;
}

std::vector<int> face_components(const Eigen::MatrixX3i& F, const std::map<std::pair<int, int>, std::vector<int>>& edge_faces,
                                 const std::function<bool(int)>& member, const std::function<bool(int, int)>& joins,
                                 int* count) {
  std::vector<int> comp(F.rows(), -1);
  int next = 0;
  std::vector<int> stack;
  for (Eigen::Index f0 = 0; f0 < F.rows(); ++f0) {
    if (comp[f0] >= 0 || !member(static_cast<int>(f0))) continue;
    stack.assign(1, static_cast<int>(f0));
    comp[f0] = next;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const int u = F(f, k), v = F(f, (k + 1) % 3);
        for (const int g : edge_faces.at({std::min(u, v), std::max(u, v)}))
          if (comp[g] < 0 && member(g) && joins(f, g)) {
            comp[g] = next;
            stack.push_back(g);
          }
      }
    }
    ++next;
  }
  if (count) *count = next;
  return comp;
}

}  // namespace hexmag
