#pragma once
/// @file aabb.h
/// Bounding-volume hierarchy over triangles for closest-point queries (Hausdorff distance,
/// projection onto a surface).  Eigen only.
#include <Eigen/Core>
#include <vector>

namespace hexmag {

/// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// AABB tree over a triangle set.  Keeps copies of V and F; immutable after construction.
class TriangleTree {
 public:
  /// @param V  #V x 3 positions
  /// @param F  #F x 3 triangles (any orientation); must not be empty
  TriangleTree(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

  /// Squared distance from p to the nearest triangle; optionally that point and triangle.
  double squared_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest = nullptr,
                          int* face = nullptr) const;

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int begin = 0, end = 0;     // range in order_ for a leaf
  };
  int build(int begin, int end);
  Eigen::MatrixX3d V_;
  Eigen::MatrixX3i F_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
  std::vector<Eigen::Vector3d> centroid_;
};

}  // namespace hexmag
