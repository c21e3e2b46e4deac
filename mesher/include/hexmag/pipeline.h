#pragma once
/// @file pipeline.h
/// Steps 3 to 6 of the adaptive mesher (paper sections 3.2-3.5) on a segmentation whose ROIs
/// are chosen: magnification and the tet map, a uniform hex mesh of the magnified volume,
/// optimized there, mapped back, and optimized in the original space.  `hexmag mesh` and the
/// adaptive loop (adapt/) both run it.
#include <functional>
#include <string>
#include <vector>

#include "hexmag/extract_grid.h"
#include "hexmag/extract_polycube.h"
#include "hexmag/magnify.h"
#include "hexmag/optimize.h"
#include "hexmag/segment.h"
#include "hexmag/status.h"

namespace hexmag {

struct PipelineParams {
  MagnifyParams surface;
  VolumeParams volume;
  GridParams grid;          ///< its core_offset is replaced by each of core_offsets in turn
  OptimizeParams optimize;
  /// Core offsets tried in turn until the mesh has no inverted element.  0.1 fitted bear best
  /// (Hausdorff 7.7 per mille at 11,696 hexes, against 42 at 0.35) but left hexes inverted where
  /// parts are thin; the thicker paddings rescue those.
  std::vector<double> core_offsets = {0.1, 0.35, 0.6};
  /// Lattice shifts (GridParams::shift) tried at each core offset before the next offset: the
  /// same element size, aligned otherwise against creases and thin parts.  Anchor at 9,954
  /// hexes kept a hex inverted at every offset with the centred lattice.
  std::vector<double> grid_shifts = {0, 0.5};
  /// A valid grid mesh whose least scaled Jacobian is under this is followed by the next
  /// shifted lattice at the same core offset, and the mesh with the greater least scaled
  /// Jacobian is kept (issue 5's bound; 0: the first valid mesh is kept).
  double grid_retry_below = 0.3;
  /// A valid grid mesh whose mean scaled Jacobian is under grid_fill_below is made once more at
  /// the same core offset and lattice shift with the core's concave steps closed
  /// (GridParams::fill_outside = grid_fill), and that mesh is kept when it is valid, its mean is
  /// greater, its least is at least the smaller of the first's and grid_retry_below, its
  /// boundary's genus is no farther from the input's, and with a count asked, its count is within
  /// grid.tol_hexes of it or no farther than the first's.  The closing raises the average where the
  /// padding sits over the core's staircase (the knot at 10,000 hexes: 0.846 -> 0.867) but, made
  /// everywhere, costs other models their least scaled Jacobian or their handles (fandisk 0.430 ->
  /// 0.339, part's genus 0 -> 1; bench/README.md, session 30), hence a second candidate, not a
  /// default.  Issue 5's bound; 0: no second mesh.  Not when grid.fill_outside closes already.
  double grid_fill_below = 0.85;
  double grid_fill = 0.2;
  /// The last grid attempt may give up in the magnified space too, as the others do, when half
  /// its inverted hexes stay there (its failure is the result either way, found sooner): for a
  /// remeshing whose failure leaves the mesh before (adapt/distance.h).
  bool grid_give_up_last = false;
  /// The uniform mesher of the magnified volume: "grid", or "polycube" (extract_polycube.h; its
  /// target_hexes is grid.target_hexes).  When the polycube fails at any step or its mesh keeps
  /// an inverted hex, the grid extractor runs instead and the stage says why.
  std::string extractor = "grid";
  PolycubeParams polycube;
  /// The magnification's free band (MagnifyParams::band) with the polycube extractor, in place
  /// of surface.band.  The grid gains from the wider default band, the polycube loses:
  /// `bench/table1`, band 1.0 against 0.5, the magnified bear 0.117 against 0.326, the
  /// magnified sphere with cylinder 0.252 against 0.601 (bench/README.md, session 19).
  double polycube_band = 0.5;
  /// When the polycube fails, the grid runs instead.  run_pipeline turns this off for the
  /// polycube and, on a failure, magnifies again with surface.band before the grid, so the grid
  /// gives the mesh `--extractor grid` gives (the magnified elephant's grid on the polycube's
  /// band had no tusk: its first two lattices kept 117 and 88 hexes inverted, the third, with
  /// the thicker padding, has no core there).  Off, run_pipeline_on returns the failure.
  bool polycube_falls_back = true;
  /// The grid that runs when the polycube fails splits its hexes (GridParams::split) by this,
  /// when grid.split is 1: the polycube was asked for its simple structure, and the split grid
  /// keeps about the count with about split^3 times fewer base-complex components (the elephant,
  /// whose polycube fails: see bench/README.md, session 32).  1: the plain grid.
  int polycube_fallback_split = 2;
  /// A second polycube when the first, made without alignment (polycube.align.rounds 0), gives
  /// a valid mesh whose least scaled Jacobian is under polycube_retry_below: the volume is first
  /// turned towards the axes for polycube_retry_align rounds (align_to_axes), and the mesh with
  /// the greater least scaled Jacobian is kept (0 rounds: no second polycube).  bunny00 --roi
  /// none: 0.166 without, 0.232 with 6 rounds; 8 give 0.183, and elephant's polycube keeps 1,114
  /// tets inverted with 6 (262 without), so the rounds are no default for the first polycube.
  double polycube_retry_below = 0.2;
  int polycube_retry_align = 6;
  /// The optimizer of the polycube's mesh, which starts valid: polishing only (20 short guarded
  /// sliding rounds), with the surface fitting on, since the crease vertices would otherwise
  /// bunch along the rims (a 59 degree gap on the cylinder's cap, 9.5 per mille).  The long
  /// sliding rounds of `optimize` moved its surface vertices so far in their tangent planes that
  /// the projection folded 460 hexes of the sphere with cylinder.
  OptimizeParams polycube_optimize = polycube_optimize_params();
  static OptimizeParams polycube_optimize_params() {
    OptimizeParams o;
    o.slide_rounds = 0;
    o.polish_rounds = 20;
    o.fit_weight = 2;
    return o;
  }
};

struct PipelineResult {
  VolumeMagnification vm;
  TriMesh deformed_surface;  ///< the magnified working surface
  GridHexMesh grid;          ///< the uniform mesh of the magnified volume (optimized there)
  HexMesh mesh;              ///< the adaptive mesh in the original space
  double core_offset = 0;    ///< the one that was kept (grid extractor)
  double grid_shift = 0;     ///< the lattice shift that was kept (grid extractor)
  double core_fill = -1;     ///< the GridParams::fill_outside that was kept (grid extractor)
  int grid_split = 1;        ///< the GridParams::split of the grid's mesh (grid extractor)
  std::string extractor;     ///< the extractor whose mesh this is: "grid" or "polycube"
  /// Why the polycube extractor was not kept, when it was asked for ("" otherwise).
  std::string polycube_failure;
  PolycubeExtraction polycube;  ///< its labelling and polycube, when it was asked for
  int polycube_align = 0;       ///< the alignment rounds of the polycube whose mesh this is
  /// ok, or the optimizer's error: some hex stayed inverted with every core offset (the mesh of
  /// the last attempt is kept for inspection; it is not a valid result)
  Status optimized;
};

/// Run the stages on seg (its working surface and its ROIs with their factors).
/// @param[out] stages    one record per stage and attempt is appended
/// @param[in]  progress  called with a short description as each long stage starts (may be empty)
/// @return error if a stage fails outright (magnification, extraction, map back); an element
///         left inverted is reported in out.optimized instead
Status run_pipeline(const Segmentation& seg, const PipelineParams& params, PipelineResult& out,
                    std::vector<StageStats>* stages = nullptr,
                    const std::function<void(const char*)>& progress = {});

/// Steps 4-6 on a magnification made elsewhere (e.g. by a sizing field, magnify_by_scale):
/// out.vm is taken as given; seg.surface is the original working surface, whose vertices are
/// the first vm.surface_vertices of the tet meshes and whose triangles bound them.  In the
/// original space the grid's hex boundary slides on seg.fitting_surface(), the polycube's on
/// seg.surface.
Status run_pipeline_on(const Segmentation& seg, const PipelineParams& params, PipelineResult& out,
                       std::vector<StageStats>* stages = nullptr,
                       const std::function<void(const char*)>& progress = {});

/// Per hex: the id of the ROI whose box holds its centroid, or -1.
std::vector<double> hex_roi_ids(const HexMesh& mesh, const VolumeMagnification& vm);

}  // namespace hexmag
