#pragma once
/// @file aabb.h
/// Bounding-volume hierarchy over triangles for closest-point queries (Hausdorff distance,
/// projection onto a surface).  Eigen only.
#include <Eigen/Core>
#include <functional>
#include <map>
#include <utility>
#include <vector>

namespace hexmag {

/// Closest point to p on the segment ab.
Eigen::Vector3d closest_point_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

/// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Unit normal of triangle f of (V, F): (b - a) x (c - a), normalized (outward for an outward
/// surface).
Eigen::Vector3d triangle_normal(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, Eigen::Index f);

/// Area of triangle f of (V, F).
double triangle_area(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, Eigen::Index f);

/// Signed volume the closed triangle surface (V, F) encloses (divergence theorem): positive
/// when it is outward.
double enclosed_volume(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

/// The triangles around each edge of a triangle set: (smaller vertex, larger vertex) -> faces.
std::map<std::pair<int, int>, std::vector<int>> edge_faces_of(const Eigen::MatrixX3i& F);

/// Edge-connected components of a triangle set: triangle g joins the component of a neighbour
/// f across an edge when member(g) and joins(f, g).  Components are numbered in the order of
/// their first triangle; triangles that are no member get -1.
/// @param[out] count  if not null, the number of components
std::vector<int> face_components(const Eigen::MatrixX3i& F, const std::function<bool(int)>& member,
                                 const std::function<bool(int, int)>& joins, int* count = nullptr);

/// As above, with F's edge_faces_of made beforehand (for callers that ask many times).
std::vector<int> face_components(const Eigen::MatrixX3i& F, const std::map<std::pair<int, int>, std::vector<int>>& edge_faces,
                                 const std::function<bool(int)>& member, const std::function<bool(int, int)>& joins,
                                 int* count = nullptr);

/// Genus of a closed triangle surface: the handles summed over its edge-connected components,
/// (2 components - (V - E + F)) / 2 with V the vertices the triangles use.  A torus has 1,
/// libcgal-demo's elephant 3 (its trunk and tusks close loops), the knot 1.
/// @return -1 when the triangles do not make a closed surface (an edge with other than two)
long long surface_genus(const Eigen::MatrixX3i& F);

/// Median-split bounding-volume hierarchy over items given by their boxes; leaves hold at most
/// 4 items, split along the widest spread of the items' centres.
struct BoxTree {
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int begin = 0, end = 0;     // range in order for a leaf
  };
  /// @param lo, hi  #N item boxes
  BoxTree(const std::vector<Eigen::Vector3d>& lo, const std::vector<Eigen::Vector3d>& hi);
  BoxTree() = default;
  std::vector<int> order;  ///< item indices, leaves' ranges into it
  std::vector<Node> nodes;  ///< nodes[0] is the root (empty tree: no nodes)

  /// Depth-first walk: the nodes whose box passes enter(lo, hi) are opened, and item(i) is
  /// called for each item of an opened leaf; the walk stops when item returns false.
  template <class Enter, class Item>
  void visit(Enter&& enter, Item&& item) const {
    if (nodes.empty()) return;
    std::vector<int> stack{0};
    while (!stack.empty()) {
      const Node& n = nodes[stack.back()];
      stack.pop_back();
      if (!enter(n.lo, n.hi)) continue;
      if (n.left >= 0) {
        stack.push_back(n.left);
        stack.push_back(n.right);
        continue;
      }
      for (int i = n.begin; i < n.end; ++i)
        if (!item(order[i])) return;
    }
  }

 private:
  int build(int begin, int end, const std::vector<Eigen::Vector3d>& lo, const std::vector<Eigen::Vector3d>& hi,
            const std::vector<Eigen::Vector3d>& centre);
};

/// AABB tree over a triangle set.  Keeps copies of V and F; immutable after construction.
class TriangleTree {
 public:
  /// @param V  #V x 3 positions
  /// @param F  #F x 3 triangles (any orientation); must not be empty
  TriangleTree(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

  /// Squared distance from p to the nearest triangle; optionally that point and triangle.
  double squared_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest = nullptr,
                          int* face = nullptr) const;

  /// First triangle hit by the ray o + t d, 0 < t <= t_max (Moller & Trumbore 1997).
  /// @return the hit's t, or a negative value if the ray hits nothing
  double ray_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, int* face = nullptr) const;

 private:
  Eigen::MatrixX3d V_;
  Eigen::MatrixX3i F_;
  BoxTree tree_;
};

}  // namespace hexmag
