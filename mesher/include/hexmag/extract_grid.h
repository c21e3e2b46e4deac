#pragma once
/// @file extract_grid.h
/// Uniform hex mesh inside a tet volume, grid-based (paper section 3.3 names grid-based and
/// polycube methods): a regular grid of spacing h along the volume's principal axes; the cells
/// well inside form the core, which is made manifold; one padding layer joins the core's boundary
/// quads to their projections on the surface, so no hex has two faces on the surface across a
/// feature (the padding of octree and polycube meshers; Marechal 2009, Gregson et al. 2011).
#include <array>
#include <vector>

#include "hexmag/status.h"
#include "hexmag/features.h"
#include "hexmag/hex_topology.h"
#include "hexmag/types.h"

namespace hexmag {

struct GridParams {
  double h = 0;               ///< element size (0: from target_hexes)
  long long target_hexes = 10000;  ///< element count aimed at when h = 0 (core and padding)
  double tol_hexes = 0.05;          ///< with h = 0, the count is corrected to within this fraction of it
  int count_corrections = 2;        ///< of the element size, at most, towards the count asked
  /// With h = 0, the element size of the first extraction, which the count then corrects (0:
  /// (volume / target_hexes)^(1/3)); a mesh made again in another way starts from the first's.
  double h_start = 0;
  /// A cell joins the core when all its corners lie inside, at least this many h from the surface:
  /// the padding layer is then between core_offset and about 1 + core_offset elements thick.
  double core_offset = 0.1;
  int max_repair_rounds = 20;  ///< rounds of non-manifold repair
  /// The lattice moved by this many h along each of its axes from its centred position: another
  /// alignment of the same cells against the surface, for a second attempt.
  double shift = 0;
  /// Orient the grid by the volume's principal axes; false: along x, y, z (for parts whose faces
  /// are axis-aligned, as the generated plate and bracket are: their principal axes are diagonal).
  bool principal_axes = true;
  /// Pillow the padding by surface patch (the triangles between creases), so creases in any
  /// direction can run along boundary edges; the crease and corner vertices then come from the
  /// patches instead of the parallelogram completion.  No effect on a surface without creases.
  bool pillow_patches = false;
  /// Closing of the core's concave steps (off when negative).  A cell with three or more core
  /// face-neighbours whose corners lie at most this many h outside joins the core, in rounds,
  /// unless a segment between two of its inside corners crosses the surface (a gap).  Then each
  /// core boundary vertex shallower than core_offset is pulled in along its core normal by what
  /// it lacks.  A staircase core puts a convex and a concave core corner on one padding quad:
  /// on the knot at 10,000 hexes those padding hexes average 0.64 against 0.87 for the padding
  /// on flat core (see bench/README.md, session 30).
  double fill_outside = -1;
  /// Each hex of the extracted mesh split into split^3 (split_hexes): the lattice is split times
  /// coarser and the count asked split^3 times smaller, so the mesh has about the same element
  /// size and count with the base complex of the coarse mesh.  h, h_start and target_hexes stay
  /// those of the split mesh.  1: no split.
  int split = 1;
};

struct GridHexMesh {
  HexMesh mesh;                ///< core hexes first, then the padding layer
  long long core_hexes = 0, padding_hexes = 0;
  std::vector<char> on_surface;  ///< #V: the vertex was projected onto the surface
  /// #V: 1 the vertex was put on a crease of the surface, 2 on a corner (0 otherwise).  A core
  /// vertex on an edge (corner) of the core, whose rays along its two (three) quad normals meet
  /// the surface at points completing a parallelogram (box) that lies on the surface, goes to
  /// that point: the padding then follows box-like edges instead of cutting them.
  std::vector<char> feature;
  /// With the pillowing (GridParams::pillow_patches): the surface's patches and each boundary
  /// vertex's, for the optimizer's projections.  Empty otherwise.
  SurfaceLabels labels;
  double h = 0;  ///< the element size: the lattice's spacing over GridParams::split
  long long feature_vertices = 0;  ///< outer vertices put on creases and corners
  long long pillow_hexes = 0;      ///< hexes the pillowing by patch added
  long long relabelled_quads = 0;  ///< boundary quads relabelled to make the patch regions manifold
  long long repaired_cells = 0;  ///< cells added or removed to make the core manifold
  long long detached_cells = 0;  ///< core cells dropped for lying apart from its largest part
  long long cut_cells = 0;       ///< cells with every corner deep enough kept out of the core because the surface crosses them
  long long filled_cells = 0;    ///< cells the closing of concave steps (fill_outside) added
  long long pulled_in = 0;       ///< core boundary vertices then pulled in to core_offset
};

/// A hex mesh of these points and hexes (VTK order).
HexMesh to_hex_mesh(const std::vector<Eigen::Vector3d>& points, const std::vector<std::array<int, 8>>& hexes);

/// Is the set of present cells around a lattice vertex (2x2x2 block, bit b = cell (b&1, b>>1&1,
/// b>>2&1)) a manifold configuration: present and absent cells each face-connected (or empty)?
bool manifold_vertex_block(int mask);

/// Hex mesh of the volume of `tets`, whose boundary is `surface` (vertices and triangles).
/// @param[in] tets     #TV x 3, #T x 4 (the deformed volume)
/// @param[in] surface  its boundary triangles, outward
/// @return error if the core is empty (h too large for the volume) or cannot be made manifold
Status extract_grid(const TetMesh& tets, const TriMesh& surface, const GridParams& params, GridHexMesh& out,
                    StageStats* stats = nullptr);

}  // namespace hexmag
