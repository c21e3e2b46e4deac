#pragma once
/// @file extract_polycube.h
/// Uniform hex mesh inside a tet volume through its polycube (issue 8; paper section 3.3, which
/// used the l1-polycube of Huang et al. 2014): the boundary is labelled and the tets deformed
/// into the polycube (polycube.h); the planes are moved to multiples of the element size h
/// (quantization, distinct planes of one axis kept at least h apart so that no chart collapses)
/// and the tets untangled with the planes held; the cells of the integer lattice inside the
/// polycube form the mesh, and one padding layer is added by pushing the lattice's boundary
/// vertices inwards (pillowing) under the charts that are not bounded by creases, so that no hex
/// has two faces on the surface across a smooth polycube edge; every vertex is
/// sent back through the polycube map to the volume.  Where parts of the polycube lie over one
/// another (section 3.4: the knot's rings pass through each other), a lattice cell is taken
/// once in each part, each part's cells get their own vertices, and those go to the volume
/// through that part's tets (the paper splits the overlap by clusters of the volume; here the
/// clusters are the parts' tets themselves).  Planes that touch after quantization are
/// detected and reported as errors.
#include <string>
#include <vector>

#include "hexmag/extract_grid.h"
#include "hexmag/features.h"
#include "hexmag/polycube.h"
#include "hexmag/status.h"
#include "hexmag/types.h"
#include "hexmag/untangle.h"

namespace hexmag {

struct PolycubeParams {
  PolycubeAlignParams align;  ///< rounds turning the volume towards the axes before the labelling
  PolycubeLabelParams label;
  PolycubeDeformParams deform;
  double h = 0;                    ///< element size in the polycube (0: from target_hexes)
  long long target_hexes = 10000;  ///< element count aimed at when h = 0, padding included
  /// The boundary lattice vertices are pushed inwards by this many h along the sum of their
  /// faces' inward normals, and the gap is filled by one layer of hexes; 0: no padding.
  double padding = 0.3;
  /// Selective padding (after Cherchi, Livesu, Scateni, Attene 2019): a chart whose boundary runs
  /// along creases of the surface for at least this fraction of its length is not padded, so a
  /// flat cap on a cylinder keeps its rim as a ring of edges instead of squeezing a polycube
  /// corner onto it (a boundary quad with a ~180 degree angle); charts meeting an unpadded one
  /// at a concave polycube edge are padded all the same.  Above 1: every chart is padded.
  double unpadded_sharp_fraction = 0.9;
  double crease_angle_deg = kCreaseAngleDeg;  ///< dihedral angle over which a surface edge is a crease
  bool principal_axes = true;      ///< label in the volume's principal axes (false: x, y, z)
  /// Tets the deformation (and the quantization) may leave inverted, as a fraction of the
  /// polycube's tets.  They are local folds of the map: the lattice hexes through them come out
  /// folded in the volume, where the pipeline untangles them with the rest of the mesh and
  /// checks it, falling back to the grid when a hex stays inverted.  The magnified bunny00's
  /// deformation leaves 10 of 24,722 tets inverted (17 after the quantization), and its mesh
  /// untangles to 0.306 / 0.888 with 60 base-complex components (bench/README.md, session 28).
  /// 0: a polycube with an inverted tet is an error.
  double max_inverted_fraction = 1e-3;
  /// The interior's untangling and smoothing after the map, the boundary held.
  UntangleOptions interior = shape_options(UntangleOptions{}.theta, 8, 100);
};

struct PolycubeExtraction {
  GridHexMesh hex;           ///< the mesh in the volume's space, lattice hexes first, then the padding
  PolycubeLabeling labeling; ///< of the surface's triangles
  PolycubeMap map;           ///< the tets in the quantized polycube (frame coordinates)
  double h = 0;              ///< the lattice spacing in the polycube
  long long lattice_hexes = 0, padding_hexes = 0;
  std::vector<char> chart_padded;  ///< per chart: it got a padding layer
};

/// Hex mesh of the volume of `tets`, whose first surface.V.rows() vertices are the surface's.
/// @return error naming the step that failed: the labelling (what is left invalid), the
///         deformation or the quantization (more tets inverted than max_inverted_fraction, and
///         the charts around them), lattice cells that do not fill the polycube, or a
///         self-touching polycube; `out` then holds
///         what was built up to that step.  Inverted tets within the fraction give a warning
///         in `stats` naming their charts.
Status extract_polycube(const TetMesh& tets, const TriMesh& surface, const PolycubeParams& params,
                        PolycubeExtraction& out, StageStats* stats = nullptr);

}  // namespace hexmag
