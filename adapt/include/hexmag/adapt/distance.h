#pragma once
/// @file distance.h
/// Remeshing where the hex boundary misses the input surface: the geometric counterpart of the
/// error-driven loop.  The boundary hexes farther than a target distance from the input, and the
/// tets at the input triangles farther than it from the hex boundary, ask for the factor
/// sqrt(d / target), at most max_scale (the gap between a curved surface and a boundary quad of
/// size h goes as h^2, so that factor brings d to the target); the magnified volume is magnified
/// again by that field (magnify_by_scale, which keeps the tet connectivity, so the map back goes
/// straight to the original tets) and the pipeline's steps 4-6 run on it at the same hex count.
/// The new mesh is kept only when its distance is smaller and its scaled Jacobian is not pushed
/// under issue 5's bounds: its least not under min(0.3, the first mesh's), its average not under
/// min(0.85, the first mesh's).
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "hexmag/adapt/sizing.h"
#include "hexmag/magnify.h"
#include "hexmag/pipeline.h"
#include "hexmag/quality.h"
#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag::adapt {

struct DistanceRefineParams {
  double target_permille = 3;  ///< distance aimed at, per mille of the input's diagonal (issue 5's bound)
  int rounds = 1;              ///< remeshings at most
  /// The factors of the rounds multiply, at most this (one round: at most sizing.max_scale).
  double total_max_scale = 3;
  /// The field: the factors graded by 1.15 between face-adjacent tets (max_scale and gradation
  /// are used, not the smoothing), at most 1.8.  bunny00 / bear H_dis at 10,000 hexes (from 18.65
  /// / 12.08): gradation 1.5 12.34 / 6.27, 1.3 11.61 / 6.15, 1.15 9.15 / 5.85, 1.1 10.05 / 6.00;
  /// with 1.15, largest factor 1.5 12.90 / 6.61, 2.2 14.98 / 6.27 (bench/README.md, session 25).
  SizingParams sizing = default_sizing();
  static SizingParams default_sizing() {
    SizingParams s;
    s.max_scale = 1.8;
    s.gradation = 1.15;
    return s;
  }
  /// Where the magnified surface would cross itself, the factors within two rings of tets of the
  /// faces that meet fall back to 1, and the deformation is tried again, this many times.
  int intersection_retries = 3;
  ScaleFieldParams scale_field;
};

/// The factor of each tet of vm.original asked by a mesh's distances from the input.
/// @param[in]  quality  the mesh's quality report against `input` (its surface_distance)
/// @param[out] hexes    the boundary hexes over the target; faces: the input faces over it
Eigen::VectorXd distance_tet_scale(const VolumeMagnification& vm, const HexMesh& mesh, const QualityReport& quality,
                                   const TriMesh& input, const DistanceRefineParams& params, long long* hexes = nullptr,
                                   long long* faces = nullptr);

struct DistanceRefineReport {
  int rounds = 0;                 ///< remeshings run
  int kept = 0;                   ///< of those, the meshes kept
  double before = 0, after = 0;   ///< Hausdorff distance hex boundary -> input, per mille
  /// The quality report of the mesh in `result` at the end, against `input` (made also when the
  /// remeshing is off, so the caller need not measure the mesh again), and its seconds.
  QualityReport quality;
  double quality_seconds = 0;
};

/// Measure `result` (a mesh of run_pipeline on seg with params) against `input`, and remesh it
/// where it misses `input` when it is a valid grid mesh and the target is positive.
/// Each round's stages are appended to `stages` with " (refined K)" after their names.
/// @return error only if a stage fails outright; a round that does not improve leaves result
///         as it was
Status refine_by_distance(const Segmentation& seg, const TriMesh& input, const PipelineParams& params,
                          const DistanceRefineParams& refine, PipelineResult& result, DistanceRefineReport& report,
                          std::vector<StageStats>* stages = nullptr, const std::function<void(const char*)>& progress = {});

}  // namespace hexmag::adapt
