// hexmag mesh INPUT -o OUT: the whole adaptive mesher (paper sections 3.1-3.5).
#include <cstdio>
#include <iostream>

#include "args.h"
#include "commands.h"
#include "hexmag/adapt/distance.h"
#include "hexmag/extract_grid.h"
#include "hexmag/io.h"
#include "hexmag/magnify.h"
#include "hexmag/map_back.h"
#include "hexmag/optimize.h"
#include "hexmag/pipeline.h"
#include "hexmag/quality.h"
#include "hexmag/surface_check.h"
#include "pipeline_options.h"
#include "report.h"

namespace hexmag::cli {

namespace {

std::string stem_of(const std::string& path) { return path.substr(0, path.size() - file_extension(path).size()); }

// Hexes per unit volume inside each box and far (> 0.1 diagonal) from every box.
struct Density {
  std::vector<double> in_box;  // per box
  double far = 0;
};

Density hex_density(const HexMesh& m, const std::vector<RoiBox>& boxes) {
  Density d;
  d.in_box.assign(boxes.size(), 0);
  std::vector<double> n(boxes.size(), 0), v(boxes.size(), 0);
  double nf = 0, vf = 0;
  const double diag = (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
  for (Eigen::Index e = 0; e < m.H.rows(); ++e) {
    Eigen::Matrix<double, 8, 3> X;
    for (int k = 0; k < 8; ++k) X.row(k) = m.V.row(m.H(e, k));
    const Eigen::Vector3d c = X.colwise().mean().transpose();
    const double vol = hex_volume(X);
    bool far = true;
    for (size_t b = 0; b < boxes.size(); ++b) {
      const double dist = box_distance(boxes[b], c);
      if (dist == 0) {
        n[b] += 1;
        v[b] += vol;
      }
      if (dist < 0.1 * diag) far = false;
    }
    if (far) {
      nf += 1;
      vf += vol;
    }
  }
  for (size_t b = 0; b < boxes.size(); ++b) d.in_box[b] = v[b] > 0 ? n[b] / v[b] : 0;
  d.far = vf > 0 ? nf / vf : 0;
  return d;
}

}  // namespace

int cmd_mesh(int argc, char** argv) {
  Args args("hexmag mesh INPUT -o OUT [options]",
            "Adaptive all-hex mesh of a closed triangle surface by magnification of its regions of\n"
            "interest (Xu et al. 2017): segment the surface, magnify the thin segments, build a\n"
            "uniform grid-based hex mesh (core plus one padding layer) in the magnified volume, map\n"
            "it back through the tet mesh, so that the ROIs hold smaller hexes, then untangle and\n"
            "optimize it with its surface vertices sliding on the input.  --roi none gives the\n"
            "uniform mesh by the same pipeline.");
  args.positional("INPUT", "closed triangle surface (.off .obj .stl .ply)")
      .option("output", "FILE", "hex mesh (.vtu with scaled Jacobian, ROI, padding and surface distance (per mille) per cell, .vtk, .mesh, .msh)", "mesh.vtu")
      .option("target-hex", "N", "number of hexes aimed at", "10000")
      .option("extractor", "grid|polycube", "uniform hex mesher of the magnified volume: the grid, or the polycube (experimental; when it fails, the grid runs instead and the report says why)", "grid")
      .option("polycube", "FILE", "with --extractor polycube: write the polycube's surface, coloured by label (.ply or .off)")
      .option("polycube-padding", "F", "with --extractor polycube: depth of the padding layer in elements (0: none); charts bounded by creases get none", "0.3")
      .option("polycube-align", "N", "experimental, with --extractor polycube: rounds turning the magnified volume towards the axes before the labelling, for every polycube (0: none, and the retry below)", "0")
      .option("polycube-retry-align", "N", "with --extractor polycube and --polycube-align 0: when the polycube's mesh is valid but its least scaled Jacobian is under --polycube-retry-below, a second polycube after N alignment rounds, and the mesh with the greater least scaled Jacobian is kept (bunny00 --roi none: 0.166, then 0.232 with 6; see bench/README.md) (0: no second polycube)", "6")
      .option("polycube-retry-below", "F", "the least scaled Jacobian under which the second polycube is made (issue 8's bound)", "0.2")
      .option("polycube-compactness", "F",
              "with --extractor polycube: cost of chart boundaries against normal misfit in the labelling's graph cut (bunny00 --roi none: 4 tets left inverted by the deformation at 0.7, 7 at 1; see bench/README.md)",
              "1")
      .option("polycube-max-inverted", "F",
              "with --extractor polycube: fraction of the tets the polycube may keep inverted, as local folds whose hexes are untangled in the magnified space (the mesh is checked all the same; the magnified bunny00 keeps 17 of 24,722 and meshes at 0.306 / 0.888; see bench/README.md) (0: none)",
              "0.001")
      .option("polycube-fallback-split", "K", "with --extractor polycube: when the polycube fails, the grid that runs instead splits its hexes by K (see --split), for a structure about K^3 times simpler than the plain grid's (1: the plain grid)", "2")
      .option("report", "FILE", "JSON report (default: OUT with .report.json)")
      .option("grid-axes", "principal|xyz", "orient the grid by the volume's principal axes or along x, y, z", "principal")
      .option("core-offset", "F", "grid cells join the core when their corners are this many elements inside", "0.1")
      .option("core-fill", "F",
              "close the core's concave steps in every grid mesh: a grid cell with three or more core neighbours whose corners lie at most F elements outside joins the core, and the core's shallow vertices are pulled in to --core-offset; more regular padding (the knot at 10,000 hexes: average 0.846 -> 0.867), but made everywhere fandisk and anchor lose least scaled Jacobian and Hausdorff distance, see bench/README.md, session 30 (negative: only as --fill-below says)",
              "-1")
      .option("fill-below", "F",
              "a valid grid mesh whose mean scaled Jacobian is under F is made again with the core's concave steps closed (--core-fill 0.2), and that mesh is kept when it is valid, its mean greater, its least no lower than the first's or --retry-below (the smaller), its genus no farther from the input's and its count no farther from --target-hex than 5% or the first's (0: no second mesh)",
              "0.85")
      .option("lattice-shift", "F", "the grid's lattice moved by F elements along its axes (-0.5 to 0.5); without it the centred lattice is tried first, then the one shifted by 0.5 when a hex stays inverted or the least scaled Jacobian is under --retry-below", "0")
      .option("split", "K", "grid extractor: the lattice K times coarser, each of its hexes split into K^3, so the mesh keeps about the count asked with the coarse mesh's base complex (K^3 times fewer components, about), but parts thinner than about two coarse cells are lost (at 10,000 hexes with 2: bear 1,226 components against 9,990 and 12.1 per mille from the input against 6.3; knot and anchor fall apart; see bench/README.md, session 32); 1: no split", "1")
      .option("retry-below", "F", "a valid grid mesh whose least scaled Jacobian is under F is followed by the shifted lattice, and the better mesh is kept (0: no retry)", "0.3")
      .option("slide-rounds", "N", "optimization rounds of the grid's mesh with the surface vertices sliding on the surface (the polycube's mesh has none: see --polish-rounds)", "3")
      .option("polish-rounds", "N", "then, once the grid's mesh is valid, short sliding rounds whose projection may not make a hex under 0.3 worse (the polycube's mesh has 20)", "0")
      .option("worst-sweeps", "N", "last, up to N sweeps moving the vertices of the hexes under --worst-below one at a time to where their hexes' least scaled Jacobian is greatest, then up to --mean-sweeps raising the mean of those under --mean-below (both extractors; 0: off)", "10")
      .option("worst-below", "F", "with --worst-sweeps: the hexes whose vertices the first phase moves", "0.5")
      .option("mean-sweeps", "N", "with --worst-sweeps: sweeps of its second phase, raising the mean scaled Jacobian round the hexes under --mean-below (0: none)", "10")
      .option("mean-below", "F", "with --worst-sweeps: the hexes whose vertices the second phase moves", "0.9")
      .option("thin", "K", "experimental: with --roi auto, parts thinner than K elements (ray-cast shape diameter) outside the segmentation's ROIs, each at least 2% of the surface, become ROIs too; of the public models only the elephant has such parts (its tail and one more, which the skeleton misses): with 3 its tail is meshed, but its mesh is fragile (0.496 / 0.863 at 10,000 hexes, 0.006 / 0.812 at 11,000; see bench/README.md, session 27) (0: off)", "0")
      .option("fit-weight", "W", "pull of the grid mesh's surface vertices towards the surface parts the boundary misses (0: off; 2 fits tips and creases better, see bench/README.md; the polycube's mesh always has 2)", "0")
      .option("refine-distance", "E", "remesh where the hex boundary is more than E per mille of the diagonal from the input, or the input from it: the magnified volume magnified again there by sqrt(distance / E), and the new mesh kept when it is closer and its least and average scaled Jacobian do not fall under 0.3 and 0.85 (or under the first mesh's, if lower) (0: off, and off with --roi none unless given; at 10,000 hexes the bear's 11.6 per mille becomes 6.3, bunny00's 19.3 10.1; fandisk, anchor, knot and elephant keep their first mesh: see bench/README.md)", "3")
      .option("refine-rounds", "N", "with --refine-distance: remeshings at most; each magnifies the first magnified volume by the factors of the rounds before times those the last mesh asks for, and one farther from the input than the mesh it was measured on ends them (2 rounds: the bear at 10,000 hexes 6.26 -> 5.95 per mille, 20 s more on bunny00; see bench/README.md)", "1")
      .option("refine-max", "F", "with --refine-distance: largest factor one remeshing asks for", "1.8")
      .option("refine-total-max", "F", "with --refine-distance: largest factor of the rounds' factors multiplied", "3")
      .flag("pillow", "experimental: pillow the padding by surface patch (between creases), so creases in any direction run along boundary edges (the plate with a hole: 2.0 per mille at 2,400 hexes against 12 without; fandisk and anchor keep inverted hexes: see bench/README.md)");
  declare_magnify_options(args);
  if (!args.parse(argc, argv, 2)) return 0;
  for (const char* o : {"output", "report", "polycube"}) check_output_path(args.str(o));
  const MagnifyOptions opts = read_magnify_options(args);
  OptimizeParams op;
  op.slide_rounds = static_cast<int>(args.integer("slide-rounds", 0, 100));
  op.fit_weight = args.number("fit-weight", 0.0, 1e6);
  op.polish_rounds = static_cast<int>(args.integer("polish-rounds", 0, 1000));
  op.worst.sweeps = static_cast<int>(args.integer("worst-sweeps", 0, 1000));
  op.worst.below = args.number("worst-below", 0.0, 1.0);
  op.worst.mean_sweeps = static_cast<int>(args.integer("mean-sweeps", 0, 1000));
  op.worst.mean_below = args.number("mean-below", 0.0, 1.0);
  GridParams gp;
  gp.target_hexes = args.integer("target-hex", 100, 5000000);
  gp.core_offset = args.number("core-offset", 0.0, 3.0);
  gp.fill_outside = args.number("core-fill", -1.0, 1.0);
  gp.split = static_cast<int>(args.integer("split", 1, 8));
  const double lattice_shift = args.number("lattice-shift", -0.5, 0.5);
  const double retry_below = args.number("retry-below", 0.0, 1.0);
  const double fill_below = args.number("fill-below", 0.0, 1.0);
  if (args.str("grid-axes") != "principal" && args.str("grid-axes") != "xyz")
    throw UsageError("--grid-axes: 'principal' or 'xyz' expected, not '" + args.str("grid-axes") + "'");
  gp.principal_axes = args.str("grid-axes") == "principal";
  gp.pillow_patches = args.has("pillow");
  const std::string extractor = args.str("extractor");
  if (extractor != "grid" && extractor != "polycube")
    throw UsageError("--extractor: 'grid' or 'polycube' expected, not '" + extractor + "'");
  if (args.has("polycube") && extractor != "polycube") throw UsageError("--polycube needs --extractor polycube");
  const double polycube_padding = args.number("polycube-padding", 0.0, 0.49);
  const double polycube_compactness = args.number("polycube-compactness", 0.0, 1000.0);
  const double polycube_max_inverted = args.number("polycube-max-inverted", 0.0, 0.1);
  const int polycube_align = static_cast<int>(args.integer("polycube-align", 0, 100));
  if (polycube_align > 0 && extractor != "polycube") throw UsageError("--polycube-align needs --extractor polycube");
  const int polycube_retry_align = static_cast<int>(args.integer("polycube-retry-align", 0, 100));
  const double polycube_retry_below = args.number("polycube-retry-below", -1.0, 1.0);
  const int polycube_fallback_split = static_cast<int>(args.integer("polycube-fallback-split", 1, 8));
  for (const char* o : {"polycube-retry-align", "polycube-retry-below", "polycube-max-inverted", "polycube-fallback-split"})
    if (args.has(o) && extractor != "polycube") throw UsageError(std::string("--") + o + " needs --extractor polycube");
  adapt::DistanceRefineParams rp;
  rp.target_permille = args.number("refine-distance", 0.0, 1000.0);
  // --roi none is the uniform mesh, for comparison: no remeshing unless asked for
  if (args.str("roi") == "none" && !args.has("refine-distance")) rp.target_permille = 0;
  rp.rounds = static_cast<int>(args.integer("refine-rounds", 0, 20));
  rp.sizing.max_scale = args.number("refine-max", 1.0, 4.0);
  rp.total_max_scale = args.number("refine-total-max", 1.0, 8.0);
  ThinRoiParams tp;
  tp.target_hexes = gp.target_hexes;
  tp.elements_across = args.number("thin", 0.0, 100.0);
  tp.max_scale = opts.segment.max_scale;
  const std::string input = args.pos("INPUT"), output = args.str("output");
  const std::string ext = file_extension(output);
  if (ext != ".vtu" && ext != ".vtk" && ext != ".mesh" && ext != ".msh")
    throw UsageError(output + ": hex meshes are written as .vtu, .vtk, .mesh or .msh");
  const std::string stem = stem_of(output);
  const std::string report_path = args.has("report") ? args.str("report") : stem + ".report.json";
  auto fail = [&](const Status& s) {
    std::cerr << "hexmag mesh: " << input << ": " << s.message() << "\n";
    return 1;
  };
  auto progress = [](const char* what) { std::fprintf(stderr, "hexmag mesh: %s...\n", what); };
  std::vector<StageStats> stages;
  // 1-2. read, check, segment, ROIs
  TriMesh surf;
  Segmentation seg;
  Status s = read_and_segment(input, args, opts.segment, "mesh", surf, seg, stages);
  if (!s) {
    std::cerr << "hexmag mesh: " << s.message() << "\n";
    return 1;
  }
  int thin_rois = 0;
  if (tp.elements_across > 0 && args.str("roi") == "auto" && args.all("scale").empty()) {
    const double t0 = now_seconds();
    if (!(s = add_thin_rois(seg, tp, &thin_rois))) return fail(s);
    StageStats th("thin parts");
    th.seconds = seconds_since(t0);
    th.add("rois", thin_rois);
    stages.push_back(th);
  }
  // boxes of the automatic ROIs, where the adaptivity is measured (also with --roi none)
  std::vector<RoiBox> measure_boxes;
  {
    Segmentation autoseg = seg;
    if (!(s = select_rois("auto", {}, opts.segment, autoseg))) return fail(s);
    if (tp.elements_across > 0 && args.str("roi") == "none" && !(s = add_thin_rois(autoseg, tp))) return fail(s);
    const Segmentation& from = args.str("roi") == "none" && args.all("scale").empty() ? autoseg : seg;
    for (const auto& g : from.segments) {
      if (!g.roi) continue;
      RoiBox b;
      if (roi_box(from, g.id, b)) measure_boxes.push_back(b);
    }
  }
  // 3-6. magnification and the tet map; uniform hex mesh of the magnified volume, optimized
  //      there, mapped back, optimized in the original space
  PipelineParams pp;
  pp.surface = opts.surface;
  pp.volume = opts.volume;
  pp.grid = gp;
  pp.optimize = op;
  pp.polycube_optimize.worst = op.worst;
  pp.extractor = extractor;
  pp.polycube.principal_axes = gp.principal_axes;
  pp.polycube.padding = polycube_padding;
  pp.polycube.label.compactness = polycube_compactness;
  pp.polycube.max_inverted_fraction = polycube_max_inverted;
  pp.polycube.align.rounds = polycube_align;
  pp.polycube_retry_align = polycube_retry_align;
  pp.polycube_retry_below = polycube_retry_below;
  pp.polycube_fallback_split = polycube_fallback_split;
  if (args.has("core-offset")) pp.core_offsets = {gp.core_offset};
  if (args.has("lattice-shift")) pp.grid_shifts = {lattice_shift};
  pp.grid_retry_below = retry_below;
  pp.grid_fill_below = fill_below;
  if (args.has("band")) pp.polycube_band = opts.surface.band;
  PipelineResult res;
  if (!(s = run_pipeline(seg, pp, res, &stages, progress))) return fail(s);
  adapt::DistanceRefineReport refined;
  if (!(s = adapt::refine_by_distance(seg, surf, pp, rp, res, refined, &stages, progress))) return fail(s);
  const VolumeMagnification& vm = res.vm;
  const GridHexMesh& gm = res.grid;
  const HexMesh& mesh = res.mesh;
  const Status& opt = res.optimized;
  const TriMesh& deformed_surface = res.deformed_surface;
  if (!(s = write_hex_mesh(stem + ".magnified.vtu", gm.mesh))) return fail(s);
  if (args.has("polycube") && res.polycube.map.polycube.V.rows() > 0) {
    const TriMesh cube = polycube_surface(res.polycube.map);
    const Eigen::MatrixX3i colours = polycube_label_colours(res.polycube.map.face_label);
    if (!(s = write_surface(args.str("polycube"), cube, &colours))) return fail(s);
  }
  // 7. measure (refine_by_distance measured the mesh kept)
  StageStats q_stats("quality");
  const QualityReport& q = refined.quality;
  q_stats.seconds = refined.quality_seconds;
  q_stats.add("min_sj", q.min_scaled_jacobian);
  q_stats.add("avg_sj", q.avg_scaled_jacobian);
  q_stats.add("hausdorff_permille", q.hausdorff_permille);
  if (q.hausdorff_permille > 10) {
    const bool missing = q.hausdorff_ref_to_mesh >= q.hausdorff_mesh_to_ref;
    const Eigen::Vector3d& at = missing ? q.hausdorff_ref_to_mesh_at : q.hausdorff_mesh_to_ref_at;
    char where[160];
    std::snprintf(where, sizeof where, " (largest at %s (%.4g, %.4g, %.4g))", missing ? "the input point" : "the hex boundary point",
                  at[0], at[1], at[2]);
    q_stats.warn("the hex boundary is " + std::to_string(q.hausdorff_permille) +
                 " per mille of the diagonal from the input: parts thinner than the elements are missing or cut" + where);
  }
  if (const std::string g = genus_change(q); !g.empty()) q_stats.warn(g);
  const Density dens = hex_density(mesh, measure_boxes);
  stages.push_back(q_stats);

  std::printf("%s: %lld hexes, %lld vertices, min/avg scaled Jacobian %.3f / %.3f, %lld inverted\n", input.c_str(), q.hex_count,
              q.vertex_count, q.min_scaled_jacobian, q.avg_scaled_jacobian, q.inverted_count);
  std::printf("  singular edges %lld (interior %lld, boundary %lld), base-complex components %lld, Hausdorff %.3f per mille "
              "(mesh to input %.3f, input to mesh %.3f), volume %.4f of the input's\n",
              q.singular_edges_interior + q.singular_edges_boundary, q.singular_edges_interior, q.singular_edges_boundary,
              q.base_complex_components, q.hausdorff_permille, q.hausdorff_mesh_to_ref, q.hausdorff_ref_to_mesh, q.volume_ratio);
  std::printf("  least scaled Jacobian at hex %lld, centre (%.4g, %.4g, %.4g)\n", q.worst_hex, q.worst_hex_at[0],
              q.worst_hex_at[1], q.worst_hex_at[2]);
  if (!vm.rois.empty()) std::printf("%s", format_roi_table(vm).c_str());
  for (size_t b = 0; b < measure_boxes.size(); ++b)
    std::printf("  adaptivity: box %zu holds %.3g hexes per unit volume, %.3g x the density far from every box\n", b,
                dens.in_box[b], dens.far > 0 ? dens.in_box[b] / dens.far : 0.0);
  std::printf("%s", format_stage_table(stages).c_str());
  // 8. outputs
  MeshData data;
  {
    DataArray sjd{"scaled_jacobian", 1, {}, false}, roi{"roi", 1, {}, true};
    const Eigen::VectorXd sj = scaled_jacobian(mesh);
    sjd.values.assign(sj.data(), sj.data() + sj.size());
    roi.values = hex_roi_ids(mesh, vm);
    DataArray layer{"padding", 1, std::vector<double>(mesh.H.rows(), 0.0), true};
    for (Eigen::Index e = gm.core_hexes; e < mesh.H.rows(); ++e) layer.values[e] = 1;
    data.cell_data = {sjd, roi, layer};
    if (q.surface_distance.size() == mesh.H.rows())
      data.cell_data.push_back({"surface_distance", 1, std::vector<double>(q.surface_distance.data(), q.surface_distance.data() + q.surface_distance.size())});
  }
  if (!(s = write_hex_mesh(output, mesh, &data))) return fail(s);
  const MeshData tdata = tet_map_data(vm);
  if (!(s = write_tet_mesh(stem + ".deformed.vtk", vm.deformed, &tdata))) return fail(s);
  if (!(s = write_tet_mesh(stem + ".original.vtk", vm.original, &tdata))) return fail(s);
  {
    const Eigen::MatrixX3i colors = segment_colors(seg);
    if (!(s = write_surface(stem + ".deformed.ply", deformed_surface, &colors))) return fail(s);
  }
  nlohmann::json dj = nlohmann::json::array();
  for (size_t b = 0; b < measure_boxes.size(); ++b)
    dj.push_back({{"density", dens.in_box[b]}, {"ratio_to_far", dens.far > 0 ? dens.in_box[b] / dens.far : 0.0}});
  nlohmann::json j{{"input", input},
                   {"output", output},
                   {"extractor", res.extractor},
                   {"extractor_asked", extractor},
                   {"polycube_failure", res.polycube_failure},
                   {"polycube_align_rounds", res.polycube_align},
                   {"segments", seg.segments.size()},
                   {"quality", to_json(q)},
                   {"rois", rois_json(vm)},
                   {"adaptivity", {{"far_density", dens.far}, {"boxes", dj}}},
                   {"tets", vm.original.T.rows()},
                   {"inverted_tets", vm.inverted_tets},
                   {"self_intersections", vm.self_intersections},
                   {"h_magnified", gm.h},
                   {"core_hexes", gm.core_hexes},
                   {"padding_hexes", gm.padding_hexes},
                   {"hex_count_asked", gp.target_hexes},
                   {"core_offset", res.core_offset},
                   {"lattice_shift", res.grid_shift},
                   {"core_fill", res.core_fill},
                   {"grid_split", res.grid_split},
                   {"distance_refinement", {{"target_permille", rp.target_permille}, {"rounds", refined.rounds}, {"kept", refined.kept},
                                            {"hausdorff_before", refined.before}, {"hausdorff_after", refined.after}}},
                   {"success", opt.ok() && q.inverted_count == 0},
                   {"stages", to_json(stages)}};
  if (!(s = write_json(report_path, j))) return fail(s);
  // A mesh with an inverted element is never a success.
  if (!opt) return fail(opt);
  if (q.inverted_count > 0) return fail(Status::error(std::to_string(q.inverted_count) + " hexes are inverted"));
  return 0;
}

}  // namespace hexmag::cli
