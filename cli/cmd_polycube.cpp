// hexmag polycube INPUT: the polycube labelling of a surface and the deformation of its volume
// into the polycube (the polycube extractor's first steps, issue 8; `hexmag mesh --extractor
// polycube` runs the whole extractor).
#include <cstdio>
#include <iostream>

#include "args.h"
#include "commands.h"
#include "hexmag/io.h"
#include "hexmag/polycube.h"
#include "hexmag/segment.h"
#include "hexmag/surface_check.h"
#include "hexmag/tetrahedralize.h"
#include "pipeline_options.h"
#include "report.h"

namespace hexmag::cli {

int cmd_polycube(int argc, char** argv) {
  Args args("hexmag polycube INPUT [options]",
            "Polycube labelling of a closed triangle surface, the first step of the polycube\n"
            "extractor (hexmag mesh --extractor polycube runs all of it): the surface is remeshed\n"
            "to a working resolution, each triangle gets the direction +X, -X, +Y, -Y, +Z or -Z of\n"
            "the volume's principal axes nearest its normal, a graph cut makes the charts compact,\n"
            "and the labelling is checked (no chart beside its opposite, corners of three charts on\n"
            "three axes, four corners or more per chart) and repaired.  Exits 1 when it stays\n"
            "invalid.");
  args.positional("INPUT", "closed triangle surface (.off .obj .stl .ply)")
      .option("output", "FILE", "the working surface coloured by label (.ply or .off)")
      .option("polycube", "FILE", "also flatten the volume into the polycube and write its surface, coloured by label")
      .option("axes", "principal|xyz", "the frame of the labels", "principal")
      .option("compactness", "F", "cost of chart boundaries against normal misfit", "1")
      .option("faces", "N", "working resolution in triangles (0 keeps the input)", "8000");
  if (!args.parse(argc, argv, 2)) return 0;
  for (const char* o : {"output", "polycube"}) check_output_path(args.str(o));
  const std::string input = args.pos("INPUT");
  auto fail = [&](const Status& s) {
    std::cerr << "hexmag polycube: " << s.message() << "\n";
    return 1;
  };
  const std::string axes = args.str("axes");
  if (axes != "principal" && axes != "xyz") return fail(Status::error("--axes must be 'principal' or 'xyz', not '" + axes + "'"));
  PolycubeLabelParams lp;
  lp.compactness = args.number("compactness", 0.0, 1000.0);
  SegmentParams sp;
  sp.target_faces = static_cast<int>(args.integer("faces", 0, 200000));
  sp.remesh_tolerance_rel = 0;  // no hex mesh, no fitting surface
  std::vector<StageStats> stages;
  TriMesh surf;
  Segmentation seg;
  if (const Status s = read_and_remesh(input, sp, "polycube", surf, seg, stages); !s) return fail(s);
  StageStats lab_stats("label");
  const Eigen::Matrix3d frame = axes == "xyz" ? Eigen::Matrix3d::Identity() : volume_principal_axes(seg.surface);
  PolycubeLabeling lab;
  const Status ls = label_polycube(seg.surface, frame, lp, lab, &lab_stats);
  stages.push_back(lab_stats);
  int per_label[6] = {0, 0, 0, 0, 0, 0};
  for (const int l : lab.chart_label) ++per_label[l];
  std::printf("%s: %zu charts (+X %d, -X %d, +Y %d, -Y %d, +Z %d, -Z %d), %zu corners, %d repairs: %s\n", input.c_str(),
              lab.chart_label.size(), per_label[0], per_label[1], per_label[2], per_label[3], per_label[4], per_label[5],
              lab.corners.size(), lab.repairs, lab.valid() ? "a valid polycube labelling" : lab.problems().c_str());
  std::printf("%s", format_stage_table(stages).c_str());
  const Eigen::MatrixX3i colours = polycube_label_colours(lab.label);
  if (args.has("output"))
    if (const Status s = write_surface(args.str("output"), seg.surface, &colours); !s) return fail(s);
  if (!ls) return fail(Status::error(input + ": " + ls.message()));
  if (args.has("polycube")) {
    std::fprintf(stderr, "hexmag polycube: deforming the volume into the polycube...\n");
    TetMesh tets;
    StageStats tet_stats("tetrahedralize"), def_stats("deform");
    if (const Status s = tetrahedralize(seg.surface, TetParams{}, tets, &tet_stats); !s) return fail(Status::error(input + ": " + s.message()));
    stages.push_back(tet_stats);
    PolycubeMap pm;
    const Status ds = deform_to_polycube(tets, seg.surface.F, lab, PolycubeDeformParams{}, pm, &def_stats);
    stages.push_back(def_stats);
    if (pm.polycube.V.rows() == 0) return fail(Status::error(input + ": " + ds.message()));  // no map at all
    std::printf("%s: polycube of %zu planes, %lld inverted tets, normals within %.1f degrees of their labels before the snap\n",
                input.c_str(), lab.chart_label.size(), pm.inverted_tets, pm.misfit_deg);
    std::printf("%s", format_stage_table({def_stats}).c_str());
    const Eigen::MatrixX3i cube_colours = polycube_label_colours(pm.face_label);
    if (const Status s = write_surface(args.str("polycube"), polycube_surface(pm), &cube_colours); !s) return fail(s);
    if (!ds) return fail(Status::error(input + ": " + ds.message()));
  }
  return 0;
}

}  // namespace hexmag::cli
