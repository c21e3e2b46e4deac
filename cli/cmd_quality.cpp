// hexmag quality MESH: the hex-mesh quality report (scaled Jacobian, singularities, base complex,
// Hausdorff distance to a reference surface).
#include <cstdio>
#include <iostream>

#include "args.h"
#include "commands.h"
#include "hexmag/io.h"
#include "hexmag/quality.h"
#include "hexmag/surface_check.h"
#include "report.h"

namespace hexmag::cli {

int cmd_quality(int argc, char** argv) {
  Args args("hexmag quality MESH [options]",
            "Measure an all-hex mesh (.mesh .vtk .vtu): scaled Jacobian (Verdict), inverted\n"
            "elements, singular edges and curves, base-complex components, volume, edge lengths,\n"
            "and with --surface the Hausdorff distance to a reference surface.  Exit code 1 when\n"
            "the mesh has inverted elements (the report is still written).");
  args.positional("MESH", "hex mesh")
      .option("surface", "REF", "reference triangle surface for the Hausdorff distance")
      .option("json", "FILE", "write the report as JSON")
      .option("output", "FILE", "write the mesh with per-cell scaled Jacobian, and with --surface each hex's distance from it (surface_distance, per mille of its diagonal) (.vtu or .vtk)")
      .option("bins", "N", "bins of the scaled-Jacobian histogram", "10");
  if (!args.parse(argc, argv, 2)) return 0;
  for (const char* o : {"output", "json"}) check_output_path(args.str(o));
  QualityParams params;
  params.histogram_bins = static_cast<int>(args.integer("bins", 1, 1000));

  const std::string path = args.pos("MESH");
  HexMesh mesh;
  StageStats read{"read"};
  Status s = read_hex_mesh(path, mesh, nullptr, &read);
  if (!s) {
    std::cerr << "hexmag quality: " << s.message() << "\n";
    return 1;
  }
  for (const auto& w : read.warnings) std::cerr << "warning: " << w << "\n";
  TriMesh ref;
  const TriMesh* refp = nullptr;
  if (args.has("surface")) {
    SurfaceCheckParams sp;
    sp.self_intersections = false;  // a reference only needs to be readable
    sp.allow_components = true;
    s = load_surface(args.str("surface"), ref, sp);
    if (!s) {
      std::cerr << "hexmag quality: " << s.message() << "\n";
      return 1;
    }
    refp = &ref;
  }
  QualityReport rep;
  s = quality_report(mesh, refp, params, rep);
  if (!s) {
    std::cerr << "hexmag quality: " << path << ": " << s.message() << "\n";
    return 1;
  }
  std::printf("%s\n%s", path.c_str(), format_quality_table(rep).c_str());
  if (args.has("json")) {
    nlohmann::json j = to_json(rep);
    j["mesh"] = path;
    s = write_json(args.str("json"), j);
    if (!s) {
      std::cerr << "hexmag quality: " << s.message() << "\n";
      return 1;
    }
  }
  if (args.has("output")) {
    MeshData data;
    const Eigen::VectorXd sj = scaled_jacobian(mesh);
    data.cell_data.push_back({"scaled_jacobian", 1, std::vector<double>(sj.data(), sj.data() + sj.size())});
    if (rep.surface_distance.size() == mesh.H.rows())
      data.cell_data.push_back({"surface_distance", 1, std::vector<double>(rep.surface_distance.data(), rep.surface_distance.data() + rep.surface_distance.size())});
    s = write_hex_mesh(args.str("output"), mesh, &data);
    if (!s) {
      std::cerr << "hexmag quality: " << s.message() << "\n";
      return 1;
    }
  }
  if (rep.inverted_count > 0) {
    std::cerr << "hexmag quality: " << path << ": " << rep.inverted_count
              << " inverted elements (scaled Jacobian <= 0)\n";
    return 1;
  }
  return 0;
}

}  // namespace hexmag::cli
