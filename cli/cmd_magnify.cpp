// hexmag magnify INPUT: segmentation, ROI magnification and the tet map between the two spaces
// (paper sections 3.1 and 3.2).
#include <cstdio>
#include <iostream>

#include "args.h"
#include "commands.h"
#include "hexmag/io.h"
#include "hexmag/magnify.h"
#include "hexmag/surface_check.h"
#include "pipeline_options.h"
#include "report.h"

namespace hexmag::cli {

namespace {
// "out/deformed.vtk" -> "out/deformed.original.vtk"
std::string sibling(const std::string& path, const std::string& tag) {
  const std::string ext = file_extension(path);
  return path.substr(0, path.size() - ext.size()) + "." + tag + ext;
}
}  // namespace

int cmd_magnify(int argc, char** argv) {
  Args args("hexmag magnify INPUT [options]",
            "Magnify the regions of interest of a closed triangle surface: segment it (as 'hexmag\n"
            "segment'), build each ROI's box on the plane of its boundary with its thickest\n"
            "neighbour, send the ROI's vertices to their places in the magnified box, let an\n"
            "as-rigid-as-possible deformation carry the band around it, and move the interior of a\n"
            "tet mesh with the surface.  An ROI whose deformation makes the surface intersect\n"
            "itself, or inverts a tet, gets a smaller factor.  The result is a pair of tet meshes\n"
            "with the same connectivity: the map between the original and the magnified space.");
  args.positional("INPUT", "closed triangle surface (.off .obj .stl .ply)")
      .option("output", "FILE", "deformed tet mesh (.vtk or .mesh)", "deformed.vtk")
      .option("original", "FILE", "original tet mesh (default: OUTPUT with .original before the extension)")
      .option("surface", "FILE", "deformed surface coloured by segment (.ply or .off)")
      .option("json", "FILE", "report: tets, inverted_tets, self_intersections, rois, stages");
  declare_magnify_options(args, false);  // no hex mesh, no fitting surface
  if (!args.parse(argc, argv, 2)) return 0;
  for (const char* o : {"output", "original", "surface", "json"}) check_output_path(args.str(o));
  const MagnifyOptions opts = read_magnify_options(args, false);
  const std::string input = args.pos("INPUT"), output = args.str("output");
  const std::string original = args.has("original") ? args.str("original") : sibling(output, "original");
  for (const std::string& f : {output, original}) {
    const std::string ext = file_extension(f);
    if (ext != ".vtk" && ext != ".mesh") throw UsageError(f + ": tet meshes are written as .vtk or .mesh");
  }
  auto fail = [&](const Status& s) {
    std::cerr << "hexmag magnify: " << s.message() << "\n";
    return 1;
  };
  std::vector<StageStats> stages;
  // 1-2. read, check, segment, ROIs
  TriMesh surf;
  Segmentation seg;
  Status s = read_and_segment(input, args, opts.segment, "magnify", surf, seg, stages);
  if (!s) return fail(s);
  // 3. magnification and the tet map
  std::fprintf(stderr, "hexmag magnify: magnifying...\n");
  VolumeMagnification vm;
  s = magnify_volume(seg, opts.surface, opts.volume, vm, &stages);
  if (!s) return fail(Status::error(input + ": " + s.message()));
  if (vm.rois.empty()) stages.back().warn("no ROI: the deformed mesh is the original one");

  std::printf("%s: %zu segments, %zu ROIs, %lld tets, %lld inverted, %lld self-intersecting face pairs\n",
              input.c_str(), seg.segments.size(), vm.rois.size(), static_cast<long long>(vm.original.T.rows()),
              vm.inverted_tets, vm.self_intersections);
  if (!vm.rois.empty()) std::printf("%s", format_roi_table(vm).c_str());
  std::printf("%s", format_stage_table(stages).c_str());
  // 4. outputs
  const MeshData data = tet_map_data(vm);
  if (!(s = write_tet_mesh(output, vm.deformed, &data))) return fail(s);
  if (!(s = write_tet_mesh(original, vm.original, &data))) return fail(s);
  if (args.has("surface")) {
    const Eigen::MatrixX3i colors = segment_colors(seg);
    const TriMesh deformed{vm.deformed.V.topRows(vm.surface_vertices), seg.surface.F};
    if (!(s = write_surface(args.str("surface"), deformed, &colors))) return fail(s);
  }
  if (args.has("json")) {
    nlohmann::json j{{"input", input},
                     {"deformed", output},
                     {"original", original},
                     {"tets", vm.original.T.rows()},
                     {"vertices", vm.original.V.rows()},
                     {"surface_vertices", vm.surface_vertices},
                     {"inverted_tets", vm.inverted_tets},
                     {"untangled_tets", vm.repaired_tets},
                     {"self_intersections", vm.self_intersections},
                     {"reductions", vm.reductions},
                     {"segments", seg.segments.size()},
                     {"rois", rois_json(vm)},
                     {"stages", to_json(stages)}};
    if (!(s = write_json(args.str("json"), j))) return fail(s);
  }
  // A mesh with an inverted tet or a self-intersecting surface is never a success (magnify_volume
  // reduces factors until neither is left; this guards the invariant).
  if (vm.inverted_tets > 0 || vm.self_intersections > 0)
    return fail(Status::error(input + ": the result has inverted tets or self-intersections"));
  return 0;
}

}  // namespace hexmag::cli
