#pragma once
/// @file hex_topology.h
/// Faces and edges of a hex mesh with their incidences: the vocabulary the quality report, the
/// padding stage and the FEM boundary conditions share.  Eigen only.
#include <array>
#include <vector>

#include "hexmag/types.h"

namespace hexmag {

/// The 6 faces of a VTK hexahedron as local corner indices, each counter-clockwise seen from
/// outside the element (outward normal for a valid element): -z, +z, -y, +x, +y, -x.
extern const std::array<std::array<int, 4>, 6> kHexFaces;
/// The 12 edges of a VTK hexahedron as local corner pairs: 4 along x, 4 along y, 4 along z
/// (edges 0..3 bottom ring, 4..7 top ring, 8..11 verticals).
extern const std::array<std::array<int, 2>, 12> kHexEdges;
/// For each local edge, the two local faces of the hexahedron that contain it.
extern const std::array<std::array<int, 2>, 12> kHexEdgeFaces;
/// For each corner, its three neighbours in right-handed order (det > 0 for a valid element).
extern const std::array<std::array<int, 3>, 8> kHexCornerNeighbors;

/// Corner c (VTK order) of lattice cell (i, j, k) as offsets from (i, j, k).
inline constexpr int kLatticeCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                             {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

/// Unique faces and edges of a hex mesh.
struct HexTopology {
  /// #Q x 4 vertex indices of each unique face, oriented outward from face_hex[q][0].
  std::vector<std::array<int, 4>> faces;
  /// #Q x 2: the hexes on either side of each face; [1] is -1 on the boundary.
  std::vector<std::array<int, 2>> face_hex;
  /// #Q: which local face of face_hex[q][0] the face is.
  std::vector<int> face_local;
  /// #H x 6: the unique face of each local face.
  std::vector<std::array<int, 6>> hex_faces;
  /// #E x 2 vertex indices of each unique edge (smaller index first).
  std::vector<std::array<int, 2>> edges;
  /// #H x 12: the unique edge of each local edge.
  std::vector<std::array<int, 12>> hex_edges;
  /// #E: number of hexes around each edge (its valence).
  std::vector<int> edge_valence;
  /// #E: whether the edge lies on the boundary (is an edge of a boundary face).
  std::vector<char> edge_on_boundary;
  /// #V: whether the vertex lies on the boundary.
  std::vector<char> vertex_on_boundary;
  /// Indices into faces of the boundary faces (face_hex[q][1] == -1), in increasing order.
  std::vector<int> boundary_faces;
  /// Faces shared by more than two hexes (a broken mesh); empty for a valid mesh.
  std::vector<int> nonmanifold_faces;
};

/// The 4 unique edges of unique face q.
std::array<int, 4> hex_face_edges(const HexTopology& t, int q);

/// The mean length of each hex's 12 edges (defined for inverted elements too): the edge of the
/// reference cube the untangler measures each hex against.  @return #H values
Eigen::VectorXd hex_mean_edge_lengths(const HexMesh& mesh);

/// Remove the vertices no hexahedron uses and renumber the rest in their order.
/// @param[in,out] mesh  #V x 3, #H x 8
/// @return the number of vertices removed
long long remove_unreferenced_vertices(HexMesh& mesh);

/// Build the unique faces and edges of a hex mesh and their incidences.
/// @param[in] mesh  #V x 3 positions, #H x 8 hexes in VTK order; every index in [0, #V)
/// @return the topology; O(#H log #H)
HexTopology hex_topology(const HexMesh& mesh);

/// A hex mesh with each hex split into k x k x k by its trilinear map: the split of a coarse
/// mesh carries its base complex over (no new singular edge), at k times its element count per
/// direction.  The new vertices on a face or an edge shared by two hexes are shared too.
struct HexSplit {
  HexMesh mesh;  ///< the coarse mesh's vertices first, at their indices; hex e's children at k^3 e ..
  /// #V of mesh: the coarse vertices the vertex is interpolated from, sorted: one (a coarse
  /// vertex), two (inside a coarse edge), four (inside a face) or eight (inside a hex)
  std::vector<std::vector<int>> support;
};

/// Split every hex of `coarse` into k^3 (k >= 1), children in the order x fastest, then y, z.
HexSplit split_hexes(const HexMesh& coarse, int k);

/// The structured mesh of nx x ny x nz hexes (VTK order) filling the box [0, sx] x [0, sy] x
/// [0, sz]; vertex (i, j, k) is number i + (nx + 1) (j + (ny + 1) k), at (sx i / nx, sy j / ny,
/// sz k / nz).  For tests and benchmarks.
HexMesh box_hexes(int nx, int ny, int nz, double sx = 1, double sy = 1, double sz = 1);

}  // namespace hexmag
