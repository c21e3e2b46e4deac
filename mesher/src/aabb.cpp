#include "hexmag/aabb.h"

#include <algorithm>
#include <limits>

namespace hexmag {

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

TriangleTree::TriangleTree(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) : V_(V), F_(F) {
  const int nf = static_cast<int>(F_.rows());
  order_.resize(nf);
  centroid_.resize(nf);
  for (int f = 0; f < nf; ++f) {
    order_[f] = f;
    centroid_[f] = (V_.row(F_(f, 0)) + V_.row(F_(f, 1)) + V_.row(F_(f, 2))).transpose() / 3.0;
  }
  nodes_.reserve(2 * static_cast<size_t>(nf) / 2 + 1);
  if (nf > 0) build(0, nf);
}

int TriangleTree::build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo, clo = lo, chi = hi;
  for (int i = begin; i < end; ++i) {
    const int f = order_[i];
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(V_.row(F_(f, k)).transpose());
      hi = hi.cwiseMax(V_.row(F_(f, k)).transpose());
    }
    clo = clo.cwiseMin(centroid_[f]);
    chi = chi.cwiseMax(centroid_[f]);
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  if (end - begin <= 4) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis;
  (chi - clo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return centroid_[a][axis] < centroid_[b][axis]; });
  const int l = build(begin, mid);
  const int r = build(mid, end);
  nodes_[id].left = l;
  nodes_[id].right = r;
  return id;
}

double TriangleTree::squared_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest,
                                      int* face) const {
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_point = p;
  int best_face = -1;
  if (nodes_.empty()) return best;
  auto box_d2 = [&](const Node& n) {
    const Eigen::Vector3d d = (n.lo - p).cwiseMax(p - n.hi).cwiseMax(0.0);
    return d.squaredNorm();
  };
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (box_d2(n) >= best) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const int f = order_[i];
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
    const double dl = box_d2(nodes_[n.left]), dr = box_d2(nodes_[n.right]);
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

}  // namespace hexmag
