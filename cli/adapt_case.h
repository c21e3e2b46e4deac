#pragma once
// What hexmag adapt and hexmag compare share: the case file (model, mesh options, material,
// supports, loads, quantity of interest), meshing a budget of hexes on the case's surface
// (uniformly or following a scale field), and one FEM analysis with its error estimate.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hexmag/adapt/estimator.h"
#include "hexmag/fem/material.h"
#include "hexmag/magnify.h"
#include "hexmag/pipeline.h"
#include "hexmag/segment.h"
#include "hexmag/types.h"

namespace hexmag::cli {

struct AdaptCase {
  std::string path, name;
  nlohmann::json j;
  TriMesh input;       ///< the model's surface, checked
  Segmentation seg;    ///< its working surface (remeshed), no ROIs
  SegmentParams segment;  ///< how it was segmented (for automatic ROIs)
  PipelineParams pipeline;
  ScaleFieldParams scale_field;  ///< how a sizing field magnifies the volume (mesh.keep_planes)
  /// "scale": magnify_by_scale (route (b)); "boxes": the surface clusters that ask for
  /// refinement become ROIs magnified in their boxes (route (a), rois_from_scale)
  std::string route = "scale";
  fem::Material material;
  std::string analysis = "static";  ///< "static" (supports and loads) or "modal" (free body)
  int modes = 6;
};

/// Read a case file: the model is {"shape": NAME, params...} or {"file": PATH relative to
/// data_dir, "sha256": ...}; "mesh" holds target_hex, grid_axes, faces (working surface),
/// keep_planes (magnify_by_scale keeps planar faces planar; default false).
/// Errors name the file and the entry.
Status load_adapt_case(const std::string& path, const std::string& data_dir, AdaptCase& c,
                       std::vector<StageStats>& stages);

/// One analysis of a mesh of the case.
struct Analysis {
  long long hexes = 0, dofs = 0;
  double min_sj = 0, avg_sj = 0;
  adapt::ErrorEstimate estimate;  ///< of the static solution, or of the first elastic mode
  double qoi = 0;                 ///< the case's quantity of interest
  std::string qoi_name;
  Eigen::VectorXd u;              ///< the field estimated
  /// (K, M) eigenvalues and their frequencies sqrt(lambda) / 2 pi, and the smallest non-trivial
  /// eigenvalues of K (modal analyses, compare, a frequency QoI)
  std::vector<double> eigenvalues, frequencies, stiffness_eigenvalues;
  double strain_energy = 0;
};

/// Solve the case on mesh (oriented in place) and estimate the error; with `spectra`, also the
/// smallest non-trivial eigenvalues of K and the lowest (K, M) frequencies.
Status analyse(const AdaptCase& c, HexMesh& mesh, bool spectra, Analysis& a, std::vector<StageStats>& stages);

/// Mesh the case with a hex budget: uniform (tet_scale empty) or by the scale field on the
/// tets of `vm_original` (magnify_by_scale, or ROI boxes by c.route).  Errors name the stage.
Status mesh_case(const AdaptCase& c, long long target_hex, const TetMesh* vm_original, const Eigen::VectorXd& tet_scale,
                 PipelineResult& out, std::vector<StageStats>& stages);

/// An SVG log-log plot of several series (x, y), with a title and axis labels.
struct PlotSeries {
  std::string label, colour;
  std::vector<double> x, y;
};
Status write_loglog_svg(const std::string& path, const std::string& title, const std::string& xlabel,
                        const std::string& ylabel, const std::vector<PlotSeries>& series, bool log_x = true);

}  // namespace hexmag::cli
