#pragma once
/// @file map_back.h
/// The map between the magnified and the original space (paper section 3.4): a point of the
/// deformed tet mesh is located in its tet and sent to the same barycentric coordinates in the
/// original tet mesh, which has the same connectivity.
#include <vector>

#include "hexmag/aabb.h"
#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag {

/// Point location in a tet mesh: a bounding-volume hierarchy over the tets' boxes.  Immutable.
class TetLocator {
 public:
  /// @param mesh  #V x 3, #T x 4 tets (kept by reference: it must outlive the locator)
  explicit TetLocator(const TetMesh& mesh);

  /// The tet holding p and p's barycentric coordinates in it (each >= -1e-9).  A point outside
  /// the mesh gets the tet it is least outside of (largest smallest coordinate, found among the
  /// tets near it) and its coordinates clamped to that tet.
  /// @return false if p lies outside the mesh (the clamped answer is still given)
  bool locate(const Eigen::Vector3d& p, int& tet, Eigen::Vector4d& bary) const;
  /// Whether p lies in a tet (coordinates >= -1e-9); no search for the nearest tet.
  bool contains(const Eigen::Vector3d& p) const;
  /// Every tet whose box lies within `pad` of p and whose barycentric coordinates of p are all
  /// at least -tol, with those coordinates (appended, in the tree's order).
  void holding(const Eigen::Vector3d& p, double pad, double tol, std::vector<int>& tets,
               std::vector<Eigen::Vector4d>& bary) const;
  /// p's barycentric coordinates in tet t, unclamped (negative ones when p lies outside t).
  Eigen::Vector4d barycentric(int t, const Eigen::Vector3d& p) const;

 private:
  /// Best tet (largest smallest coordinate) among those whose box lies within r of p.
  double search(const Eigen::Vector3d& p, double r, int& tet, Eigen::Vector4d& bary, double best) const;
  const TetMesh& mesh_;
  std::vector<Eigen::Vector3d> lo_, hi_;
  BoxTree tree_;
  double diag_ = 0;
};

struct MapBackReport {
  long long points = 0;
  long long outside = 0;       ///< points outside the deformed mesh, sent to the nearest tet
  double max_outside_rel = 0;  ///< largest distance of such a point to its tet / bbox diagonal
};

/// Send points from the deformed space to the original one.
/// @param[in]  deformed, original  the two tet meshes (same T)
/// @param[in]  X  #P x 3 points in the deformed space
/// @param[out] Y  #P x 3 their images in the original space
/// @return error if the meshes do not share their connectivity
Status map_back(const TetMesh& deformed, const TetMesh& original, const Eigen::MatrixX3d& X, Eigen::MatrixX3d& Y,
                MapBackReport* report = nullptr);

}  // namespace hexmag
