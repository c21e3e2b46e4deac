#pragma once
/// @file features.h
/// Sharp features of a triangle surface: its creases (edges whose dihedral angle exceeds a
/// threshold) and corners (vertices where three or more creases meet), with closest-point
/// queries, so hex vertices put on a crease or a corner can be kept there.
#include <vector>

#include "hexmag/aabb.h"
#include "hexmag/types.h"

namespace hexmag {

/// Dihedral angle (degrees) above which an edge is a crease, for the grid padding and the
/// optimizer alike.
constexpr double kCreaseAngleDeg = 45;

class FeatureEdges {
 public:
  /// @param angle_deg  an edge is a crease when its two faces' normals differ by more than this
  explicit FeatureEdges(const TriMesh& surface, double angle_deg = kCreaseAngleDeg);
  bool empty() const { return a_.empty(); }
  long long creases() const { return static_cast<long long>(a_.size()); }
  long long corners() const { return static_cast<long long>(corners_.size()); }
  /// Distance from p to the nearest crease; that point and the crease's unit direction there.
  /// Infinite when there is no crease.
  double closest(const Eigen::Vector3d& p, Eigen::Vector3d* cp = nullptr, Eigen::Vector3d* dir = nullptr) const;
  /// Distance from p to the nearest corner, and that corner; infinite when there is none.
  double closest_corner(const Eigen::Vector3d& p, Eigen::Vector3d* corner = nullptr) const;

 private:
  std::vector<Eigen::Vector3d> a_, b_;  // crease segments
  std::vector<Eigen::Vector3d> corners_;
  BoxTree tree_;
};

}  // namespace hexmag
