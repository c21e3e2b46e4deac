// hexmag segment INPUT: segmentation and regions of interest (paper section 3.1).
#include <cstdio>
#include <iostream>

#include "args.h"
#include "commands.h"
#include "hexmag/io.h"
#include "hexmag/segment.h"
#include "hexmag/surface_check.h"
#include "pipeline_options.h"
#include "report.h"

namespace hexmag::cli {

int cmd_segment(int argc, char** argv) {
  Args args("hexmag segment INPUT [options]",
            "Segment a closed triangle surface by its mean-curvature-flow skeleton: the surface is\n"
            "remeshed to a working resolution, each vertex gets its medial ball size (distance to\n"
            "its skeletal point), faces are grouped by skeleton branch and neighbouring groups of\n"
            "similar thickness merged.  Segments clearly thinner than the mesh average are the\n"
            "regions of interest (ROIs), magnified by mean size / segment size.");
  args.positional("INPUT", "closed triangle surface (.off .obj .stl .ply)")
      .option("output", "FILE", "the working surface coloured by segment (.ply or .off)")
      .option("json", "FILE", "segments, feature sizes, ROIs and scales as JSON")
      .flag("sdf", "also measure each segment by the ray-cast shape diameter (independent check)");
  declare_segment_options(args);
  if (!args.parse(argc, argv, 2)) return 0;
  for (const char* o : {"output", "json"}) check_output_path(args.str(o));
  SegmentParams p = read_segment_options(args);
  p.ray_cast_sdf = args.has("sdf");
  const std::string input = args.pos("INPUT");
  auto fail = [&](const Status& s) {
    std::cerr << "hexmag segment: " << s.message() << "\n";
    return 1;
  };
  std::vector<StageStats> stages;
  TriMesh surf;
  Segmentation seg;
  Status s = read_and_segment(input, args, p, "segment", surf, seg, stages);
  if (!s) return fail(s);

  std::printf("%s: %zu segments, mean feature size %.5g\n", input.c_str(), seg.segments.size(), seg.mean_feature_size);
  std::printf("  id  faces   area        feature size  aspect  bulge   ROI  scale\n");
  for (const auto& g : seg.segments)
    std::printf("  %2d  %6lld  %-10.5g  %-12.5g  %-6.3g  %-6.3f  %-3s  %.3g x %.3g x %.3g\n", g.id, g.faces, g.area,
                g.feature_size, roi_aspect(g), g.bulge, g.roi ? "yes" : "no", g.scale[0], g.scale[1], g.scale[2]);
  std::printf("%s", format_stage_table(stages).c_str());
  if (args.has("output")) {
    const Eigen::MatrixX3i colors = segment_colors(seg);
    s = write_surface(args.str("output"), seg.surface, &colors);
    if (!s) return fail(s);
  }
  if (args.has("json")) {
    nlohmann::json segs = nlohmann::json::array();
    for (const auto& g : seg.segments)
      segs.push_back({{"id", g.id}, {"faces", g.faces}, {"area", g.area}, {"feature_size", g.feature_size}, {"aspect", roi_aspect(g)},
                      {"bulge", g.bulge}, {"sdf_radius", g.sdf_radius},
                      {"neighbors", g.neighbors}, {"roi", g.roi}, {"scale", g.scale}});
    nlohmann::json j{{"input", input},
                     {"faces", seg.surface.F.rows()},
                     {"mean_feature_size", seg.mean_feature_size},
                     {"segments", segs},
                     {"face_segment", std::vector<int>(seg.face_segment.data(), seg.face_segment.data() + seg.face_segment.size())},
                     {"stages", to_json(stages)}};
    s = write_json(args.str("json"), j);
    if (!s) return fail(s);
  }
  return 0;
}

}  // namespace hexmag::cli
