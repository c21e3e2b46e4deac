#pragma once
/// @file types.h
/// The meshes that flow between hexmag's stages. Plain Eigen matrices, 0-based indices, no logic.
#include <Eigen/Core>

namespace hexmag {

/// Closed triangle surface.  V: #V x 3 positions, F: #F x 3 vertex indices, outward (counter-
/// clockwise seen from outside).
struct TriMesh {
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;
};

/// Tetrahedral mesh.  V: #V x 3 positions, T: #T x 4 vertex indices with positive volume
/// (det[v1-v0, v2-v0, v3-v0] > 0, the VTK_TETRA convention).
struct TetMesh {
  Eigen::MatrixX3d V;
  Eigen::MatrixX4i T;
};

/// All-hex mesh.  V: #V x 3 positions, H: #H x 8 vertex indices in VTK_HEXAHEDRON order:
///
///            7 -------- 6
///           /|         /|          bottom face 0-1-2-3 counter-clockwise seen from the top,
///          / |        / |          top face 4-5-6-7 above it (i+4 over i), so that
///         4 -------- 5  |          (v1-v0) x (v3-v0) . (v4-v0) > 0 for a valid element.
///         |  3 ------|- 2
///         | /        | /           local axes: x = 0->1, y = 0->3, z = 0->4
///         |/         |/
///         0 -------- 1
///
/// Medit (.mesh) and Gmsh (.msh) order their 8-node hexahedra the same way.
struct HexMesh {
  Eigen::MatrixX3d V;
  Eigen::Matrix<int, Eigen::Dynamic, 8, Eigen::RowMajor> H;
};

}  // namespace hexmag
