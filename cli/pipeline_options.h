#pragma once
// Options shared by the subcommands that run the pipeline's first stages (segment, magnify,
// mesh): declared once, read once, so the three commands agree on names, defaults and ranges.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "args.h"
#include "hexmag/io.h"
#include "hexmag/magnify.h"
#include "hexmag/segment.h"

namespace hexmag::cli {

/// --faces --roi --scale --min-scale --max-scale --merge-ratio --min-aspect --min-bulge, and
/// with `fitting` --fit-tolerance (commands that make no hex mesh have no use for the fitting
/// surface: without `fitting` it is not made).
void declare_segment_options(Args& args, bool fitting = true);
SegmentParams read_segment_options(const Args& args, bool fitting = true);

/// Everything the commands that magnify (magnify, mesh) read: the segment options, then
/// --band --tet-volume --tet-quality.
struct MagnifyOptions {
  SegmentParams segment;
  MagnifyParams surface;
  VolumeParams volume;
};
void declare_magnify_options(Args& args, bool fitting = true);  ///< declares the segment options too
MagnifyOptions read_magnify_options(const Args& args, bool fitting = true);

/// Read and check the surface, then segment it (no ROIs selected); a record per step is
/// appended to stages.  Errors name the input.
Status read_and_remesh(const std::string& input, const SegmentParams& sp, const char* command, TriMesh& surf,
                       Segmentation& seg, std::vector<StageStats>& stages);

/// Steps 1 and 2 of the pipeline: read and check the surface, segment it, select the ROIs
/// (--roi, --scale); a record per step is appended to stages.  Errors name the input.
Status read_and_segment(const std::string& input, const Args& args, const SegmentParams& sp, const char* command,
                        TriMesh& surf, Segmentation& seg, std::vector<StageStats>& stages);

/// One line per ROI: id, factors asked and used, volumes before and after.
std::string format_roi_table(const VolumeMagnification& vm);
/// The "rois" list of the magnification report.
nlohmann::json rois_json(const VolumeMagnification& vm);

/// Per-tet ROI id (the ROI whose box holds the original centroid, or -1) and volume ratio,
/// and per-vertex displacement, for ParaView.
MeshData tet_map_data(const VolumeMagnification& vm);

}  // namespace hexmag::cli
