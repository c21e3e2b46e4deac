// hexmag compare CASE.json: the paper's section 4 experiment as a command -- a uniform and an
// adaptive hex mesh with the same hex count, their quality, and their FEM results against a
// much finer uniform reference.
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "adapt_case.h"
#include "args.h"
#include "commands.h"
#include "hexmag/io.h"
#include "hexmag/quality.h"
#include "report.h"

namespace hexmag::cli {

namespace {

struct Side {
  std::string name;
  PipelineResult res;
  Analysis a;
  QualityReport q;
};

nlohmann::json side_json(const Side& s) {
  nlohmann::json j = to_json(s.q);
  j["hex_count"] = s.a.hexes;
  j["dofs"] = s.a.dofs;
  j["stiffness_eigenvalues"] = s.a.stiffness_eigenvalues;
  j["eigenvalues"] = s.a.eigenvalues;
  j["frequencies"] = s.a.frequencies;
  j["qoi"] = s.a.qoi;
  j["relative_error_estimate"] = s.a.estimate.relative;
  return j;
}

}  // namespace

int cmd_compare(int argc, char** argv) {
  Args args("hexmag compare CASE.json [options]",
            "Uniform against adaptive meshes at the same hex count (within 2%), as in the paper's\n"
            "section 4: the adaptive mesh magnifies the automatic ROIs (thin segments) of the\n"
            "model; the uniform one is the same pipeline without ROIs, its target tuned until the\n"
            "counts agree.  Both, and a finer uniform reference, get the quality report (Table 1\n"
            "columns) and the FEM analysis of the case: the smallest non-trivial eigenvalues of K\n"
            "(the paper's measure), the lowest (K, M) frequencies and the case's quantity of\n"
            "interest, each compared with the reference.");
  args.positional("CASE", "case file (JSON): model, mesh, material, analysis, supports, loads, qoi")
      .option("output", "DIR", "folder for the three meshes (.vtu)", "compare_out")
      .option("data", "DIR", "where the libcgal-demo models are unpacked", ".cache/data")
      .option("target-hex", "N", "hexes of the adaptive mesh (default: the case's mesh.target_hex)")
      .option("reference-hex", "N", "hexes of the reference (default: 4 x the adaptive count)")
      .option("json", "FILE", "write uniform, adaptive and reference results as JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  check_output_path(args.str("json"));
  const std::string case_path = args.pos("CASE"), dir = args.str("output");
  auto fail = [&](const Status& s) {
    std::cerr << "hexmag compare: " << s.message() << "\n";
    return 1;
  };
  std::vector<StageStats> stages;
  AdaptCase c;
  std::fprintf(stderr, "hexmag compare: reading %s...\n", case_path.c_str());
  Status s = load_adapt_case(case_path, args.str("data"), c, stages);
  if (!s) return fail(s);
  const long long target = args.has("target-hex") ? args.integer("target-hex", 100, 2000000) : c.pipeline.grid.target_hexes;
  ::mkdir(dir.c_str(), 0755);
  // the counts are matched within 2% below, so each extraction's own correction aims closer
  c.pipeline.grid.tol_hexes = 0.01;
  auto measure = [&](Side& side) -> Status {
    Status st = analyse(c, side.res.mesh, true, side.a, stages);
    if (!st) return Status::error(side.name + " mesh: " + st.message());
    return quality_report(side.res.mesh, &c.input, QualityParams{}, side.q);
  };
  // adaptive: the automatic ROIs magnified
  Side ad{"adaptive", {}, {}, {}};
  {
    Segmentation seg = c.seg;
    if (!(s = select_rois("auto", {}, c.segment, seg))) return fail(Status::error(case_path + ": " + s.message()));
    PipelineParams pp = c.pipeline;
    pp.grid.target_hexes = target;
    std::fprintf(stderr, "hexmag compare: adaptive mesh (%lld hexes asked)...\n", target);
    if (!(s = run_pipeline(seg, pp, ad.res, &stages))) return fail(Status::error(case_path + ": adaptive mesh: " + s.message()));
    if (!ad.res.optimized) return fail(Status::error(case_path + ": adaptive mesh: " + ad.res.optimized.message()));
  }
  const long long n = ad.res.mesh.H.rows();
  // uniform: the target tuned (secant on the count) until the counts agree within 2%
  Side un{"uniform", {}, {}, {}};
  long long t = target, best_diff = -1;
  PipelineResult best;
  for (int attempt = 0; attempt < 5; ++attempt) {
    std::fprintf(stderr, "hexmag compare: uniform mesh (%lld hexes asked, %lld wanted)...\n", t, n);
    PipelineResult r;
    if (!(s = mesh_case(c, t, nullptr, {}, r, stages))) {
      // a target whose mesh keeps an inverted hex: a slightly different one usually does not
      std::fprintf(stderr, "hexmag compare: %s; trying 3%% more hexes\n", s.message().c_str());
      t = std::llround(1.03 * static_cast<double>(t));
      continue;
    }
    const long long diff = std::llabs(r.mesh.H.rows() - n);
    if (best_diff < 0 || diff < best_diff) {
      best_diff = diff;
      best = r;
    }
    if (diff <= 0.02 * n) break;
    t = std::max<long long>(100, std::llround(static_cast<double>(t) * n / r.mesh.H.rows()));
  }
  if (best_diff < 0) return fail(Status::error(case_path + ": no uniform mesh without inverted hexes near " + std::to_string(n) + " hexes"));
  un.res = best;
  if (best_diff > 0.02 * n)
    std::fprintf(stderr, "hexmag compare: warning: the uniform mesh has %lld hexes against %lld (more than 2%% apart)\n",
                 static_cast<long long>(un.res.mesh.H.rows()), n);
  // reference
  Side ref{"reference", {}, {}, {}};
  const long long nref = args.has("reference-hex") ? args.integer("reference-hex", 100, 5000000) : 4 * n;
  std::fprintf(stderr, "hexmag compare: reference mesh (%lld hexes)...\n", nref);
  if (!(s = mesh_case(c, nref, nullptr, {}, ref.res, stages))) return fail(Status::error(case_path + ": reference mesh: " + s.message()));
  for (Side* side : {&un, &ad, &ref}) {
    std::fprintf(stderr, "hexmag compare: analysing the %s mesh...\n", side->name.c_str());
    if (!(s = measure(*side))) return fail(Status::error(case_path + ": " + s.message()));
    MeshData d;
    const Eigen::VectorXd sj = scaled_jacobian(side->res.mesh);
    d.cell_data.push_back({"scaled_jacobian", 1, std::vector<double>(sj.data(), sj.data() + sj.size())});
    d.cell_data.push_back({"error", 1, std::vector<double>(side->a.estimate.eta.data(), side->a.estimate.eta.data() + side->a.estimate.eta.size())});
    if (!(s = write_hex_mesh(dir + "/" + side->name + ".vtu", side->res.mesh, &d))) return fail(s);
  }
  // table
  auto rel = [](double x, double r) { return r != 0 ? std::abs(x - r) / std::abs(r) : 0.0; };
  std::printf("%s (%s analysis):\n", c.path.c_str(), c.analysis.c_str());
  std::printf("  %-10s %7s %8s %13s %7s %7s %9s %6s %6s\n", "mesh", "#Hex", "dofs", "MSJ/ASJ", "#Sin", "#Com", "H_dis", "ROIs",
              "error");
  for (const Side* side : {&un, &ad, &ref})
    std::printf("  %-10s %7lld %8lld %6.3f/%.3f %7lld %7lld %9.3f %6zu %6.4f\n", side->name.c_str(), side->q.hex_count, side->a.dofs,
                side->q.min_scaled_jacobian, side->q.avg_scaled_jacobian,
                side->q.singular_edges_interior + side->q.singular_edges_boundary, side->q.base_complex_components,
                side->q.hausdorff_permille, side->res.vm.rois.size(), side->a.estimate.relative);
  const size_t nk = std::min({un.a.stiffness_eigenvalues.size(), ad.a.stiffness_eigenvalues.size(), ref.a.stiffness_eigenvalues.size()});
  const size_t nf = std::min({un.a.frequencies.size(), ad.a.frequencies.size(), ref.a.frequencies.size()});
  std::printf("  %-26s %14s %14s %14s %10s %10s\n", "quantity", "uniform", "adaptive", "reference", "err unif", "err adapt");
  if (nk > 0)
    std::printf("  %-26s %14.8g %14.8g %14.8g %10.2e %10.2e\n", "smallest eigenvalue of K", un.a.stiffness_eigenvalues[0],
                ad.a.stiffness_eigenvalues[0], ref.a.stiffness_eigenvalues[0],
                rel(un.a.stiffness_eigenvalues[0], ref.a.stiffness_eigenvalues[0]),
                rel(ad.a.stiffness_eigenvalues[0], ref.a.stiffness_eigenvalues[0]));
  for (size_t k = 0; k < nf; ++k)
    std::printf("  %-26s %14.8g %14.8g %14.8g %10.2e %10.2e\n", ("frequency " + std::to_string(k + 1)).c_str(), un.a.frequencies[k],
                ad.a.frequencies[k], ref.a.frequencies[k], rel(un.a.frequencies[k], ref.a.frequencies[k]),
                rel(ad.a.frequencies[k], ref.a.frequencies[k]));
  std::printf("  %-26s %14.8g %14.8g %14.8g %10.2e %10.2e\n", ("qoi: " + un.a.qoi_name).c_str(), un.a.qoi, ad.a.qoi, ref.a.qoi,
              rel(un.a.qoi, ref.a.qoi), rel(ad.a.qoi, ref.a.qoi));
  // plot: relative frequency error per mode
  std::vector<PlotSeries> series(2);
  series[0] = {"adaptive (ROIs magnified)", "#c0392b", {}, {}};
  series[1] = {"uniform", "#2c3e50", {}, {}};
  for (size_t k = 0; k < nf; ++k) {
    series[0].x.push_back(static_cast<double>(k + 1));
    series[0].y.push_back(std::max(rel(ad.a.frequencies[k], ref.a.frequencies[k]), 1e-12));
    series[1].x.push_back(static_cast<double>(k + 1));
    series[1].y.push_back(std::max(rel(un.a.frequencies[k], ref.a.frequencies[k]), 1e-12));
  }
  if (nf > 0 && !(s = write_loglog_svg(dir + "/frequencies.svg", c.name + ": frequency error against the reference", "mode",
                                       "relative error", series, false)))
    return fail(s);
  if (args.has("json")) {
    nlohmann::json j{{"case", case_path},
                     {"name", c.name},
                     {"analysis", c.analysis},
                     {"qoi", un.a.qoi_name},
                     {"uniform", side_json(un)},
                     {"adaptive", side_json(ad)},
                     {"reference", side_json(ref)},
                     {"adaptive_rois", ad.res.vm.rois.size()},
                     {"stages", to_json(stages)}};
    if (!(s = write_json(args.str("json"), j))) return fail(s);
  }
  return 0;
}

}  // namespace hexmag::cli
