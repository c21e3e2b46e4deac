// hexmag info INPUT: read a triangle surface, validate it and report what it is.
#include <cstdio>
#include <iostream>

#include "args.h"
#include "commands.h"
#include "hexmag/io.h"
#include "hexmag/surface_check.h"
#include "report.h"

namespace hexmag::cli {

int cmd_info(int argc, char** argv) {
  Args args("hexmag info INPUT [options]",
            "Read a triangle surface (.off .obj .stl .ply), check that it can be meshed (closed,\n"
            "manifold, one component, no degenerate faces, no self-intersections, finite\n"
            "coordinates; faces re-oriented outward if needed) and report its figures.");
  args.positional("INPUT", "triangle surface")
      .option("json", "FILE", "write the report as JSON")
      .option("output", "FILE", "write the checked (outward) surface as .off or .ply")
      .flag("no-self-intersection", "skip the self-intersection test");
  if (!args.parse(argc, argv, 2)) return 0;
  for (const char* o : {"output", "json"}) check_output_path(args.str(o));
  const std::string input = args.pos("INPUT");

  std::vector<StageStats> stages;
  StageStats read{"read"}, check{"check"};
  TriMesh surf;
  double t0 = now_seconds();
  Status s = read_surface(input, surf, &read);
  read.seconds = seconds_since(t0);
  if (!s) {
    std::cerr << "hexmag info: " << s.message() << "\n";
    return 1;
  }
  read.add("vertices", surf.V.rows());
  read.add("faces", surf.F.rows());
  stages.push_back(read);

  SurfaceCheckParams params;
  params.self_intersections = !args.has("no-self-intersection");
  SurfaceReport rep;
  t0 = now_seconds();
  s = check_surface(input, surf, params, &rep, &check);
  check.seconds = seconds_since(t0);
  if (!s) {
    std::cerr << "hexmag info: " << s.message() << "\n";
    return 1;
  }
  check.add("components", rep.components);
  check.add("flipped_faces", rep.flipped_faces);
  stages.push_back(check);

  const Eigen::RowVector3d lo = surf.V.colwise().minCoeff(), hi = surf.V.colwise().maxCoeff();
  std::printf("%s: closed manifold triangle surface\n", input.c_str());
  std::printf("  vertices %lld, faces %lld, genus %lld, area %.6g, volume %.6g\n", rep.vertices, rep.faces, rep.genus,
              rep.area, rep.volume);
  std::printf("  bounding box [%.4g %.4g %.4g] - [%.4g %.4g %.4g], diagonal %.6g\n", lo[0], lo[1],
              lo[2], hi[0], hi[1], hi[2], rep.bbox_diag);
  std::printf("%s", format_stage_table(stages).c_str());

  if (args.has("output")) {
    s = write_surface(args.str("output"), surf);
    if (!s) {
      std::cerr << "hexmag info: " << s.message() << "\n";
      return 1;
    }
  }
  if (args.has("json")) {
    nlohmann::json j{{"input", input}, {"surface", to_json(rep)}, {"stages", to_json(stages)}};
    s = write_json(args.str("json"), j);
    if (!s) {
      std::cerr << "hexmag info: " << s.message() << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace hexmag::cli
