// hexmag adapt CASE.json -o DIR: the error-driven loop mesh -> solve -> estimate -> size ->
// magnify -> mesh again, beside uniform refinement of the same case.
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "adapt_case.h"
#include "args.h"
#include "commands.h"
#include "hexmag/adapt/sizing.h"
#include "hexmag/io.h"
#include "hexmag/quality.h"
#include "report.h"

namespace hexmag::cli {

namespace {

struct Row {
  std::string kind;  // "adaptive" or "uniform"
  int iteration = 0;
  long long target = 0;
  Analysis a;
  double max_scale = 1, seconds = 0;
};

nlohmann::json row_json(const Row& r) {
  return {{"kind", r.kind},           {"iteration", r.iteration},
          {"target_hex", r.target},   {"hex_count", r.a.hexes},
          {"dofs", r.a.dofs},         {"relative_error", r.a.estimate.relative},
          {"eta", r.a.estimate.eta_total}, {"energy_norm", r.a.estimate.energy_norm},
          {"qoi", r.a.qoi},           {"min_scaled_jacobian", r.a.min_sj},
          {"avg_scaled_jacobian", r.a.avg_sj}, {"max_scale", r.max_scale},
          {"seconds", r.seconds}};
}

void print_row(const Row& r) {
  std::printf("  %-9s %4d %8lld %9lld %12.5g %14.8g %7.3f %7.3f %6.2f %7.1f\n", r.kind.c_str(), r.iteration, r.a.hexes,
              r.a.dofs, r.a.estimate.relative, r.a.qoi, r.a.min_sj, r.a.avg_sj, r.max_scale, r.seconds);
  std::fflush(stdout);
}

std::vector<long long> parse_levels(const std::string& s) {
  std::vector<long long> out;
  std::stringstream ss(s);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    char* end = nullptr;
    const long long v = std::strtoll(tok.c_str(), &end, 10);
    if (tok.empty() || *end != '\0' || v < 100 || v > 2000000) throw UsageError("--uniform: '" + tok + "' is not a hex count from 100 to 2e6");
    out.push_back(v);
  }
  return out;
}

Status write_iteration(const std::string& path, const HexMesh& mesh, const Analysis& a, const Eigen::VectorXd& scale) {
  MeshData d;
  const Eigen::VectorXd sj = scaled_jacobian(mesh);
  d.cell_data.push_back({"scaled_jacobian", 1, std::vector<double>(sj.data(), sj.data() + sj.size())});
  d.cell_data.push_back({"error", 1, std::vector<double>(a.estimate.eta.data(), a.estimate.eta.data() + a.estimate.eta.size())});
  if (scale.size() == mesh.H.rows()) d.cell_data.push_back({"scale_next", 1, std::vector<double>(scale.data(), scale.data() + scale.size())});
  d.point_data.push_back({"displacement", 3, std::vector<double>(a.u.data(), a.u.data() + a.u.size())});
  return write_hex_mesh(path, mesh, &d);
}

}  // namespace

int cmd_adapt(int argc, char** argv) {
  Args args("hexmag adapt CASE.json [-o DIR] [options]",
            "Error-driven adaptive meshing: mesh the case uniformly, solve, estimate the error\n"
            "(Zienkiewicz-Zhu), turn it into a magnification field (equidistribution for Q1),\n"
            "deform the volume by that field (--route scale), or magnify the surface regions that\n"
            "ask for refinement as ROIs in their boxes (--route boxes, the paper's), mesh it\n"
            "uniformly again and map back, so the hexes shrink where the error was; repeat.  Uniform meshes of the same case are solved\n"
            "beside it.  Writes DIR/adaptive_K.vtu (error, next factor), convergence.csv, .json and\n"
            "convergence.svg (estimated error against dofs).  Options override the case's \"adapt\"\n"
            "block.");
  args.positional("CASE", "case file (JSON): model, mesh, material, supports, loads, qoi, adapt")
      .option("output", "DIR", "output folder", "adapt_out")
      .option("data", "DIR", "where the libcgal-demo models are unpacked", ".cache/data")
      .option("iterations", "N", "adaptive iterations (meshes) at most")
      .option("start", "N", "hexes of the first mesh")
      .option("growth", "F", "hex budget factor per iteration (1: constant budget)")
      .option("target-error", "E", "stop when the estimated relative error is below E")
      .option("max-scale", "S", "largest magnification factor of the sizing field")
      .option("route", "scale|boxes", "how the field magnifies the volume (default scale)")
      .option("uniform", "N1,N2,...", "hex counts of the uniform meshes (default: the adaptive budgets and two more)");
  if (!args.parse(argc, argv, 2)) return 0;
  const std::string case_path = args.pos("CASE"), dir = args.str("output");
  auto fail = [&](const Status& s) {
    std::cerr << "hexmag adapt: " << s.message() << "\n";
    return 1;
  };
  std::vector<StageStats> stages;
  AdaptCase c;
  std::fprintf(stderr, "hexmag adapt: reading %s...\n", case_path.c_str());
  Status s = load_adapt_case(case_path, args.str("data"), c, stages);
  if (!s) return fail(s);
  const nlohmann::json aj = c.j.value("adapt", nlohmann::json::object());
  int iterations = aj.value("iterations", 5);
  long long start = aj.value("start", c.pipeline.grid.target_hexes);
  double growth = aj.value("growth", 1.5);
  double target_error = aj.value("target_error", 0.0);
  adapt::SizingParams sp;
  sp.max_scale = aj.value("max_scale", sp.max_scale);
  if (args.has("iterations")) iterations = static_cast<int>(args.integer("iterations", 1, 50));
  if (args.has("start")) start = args.integer("start", 100, 2000000);
  if (args.has("growth")) growth = args.number("growth", 1.0, 8.0);
  if (args.has("target-error")) target_error = args.number("target-error", 0.0, 1.0);
  if (args.has("max-scale")) sp.max_scale = args.number("max-scale", 1.0, 10.0);
  c.route = args.has("route") ? args.str("route") : aj.value("route", c.route);
  if (c.route != "scale" && c.route != "boxes")
    return fail(Status::error(case_path + ": adapt: route must be 'scale' or 'boxes', not '" + c.route + "'"));
  if (iterations < 1 || iterations > 50 || start < 100 || growth < 1 || growth > 8 || sp.max_scale < 1 || sp.max_scale > 10)
    return fail(Status::error(case_path + ": adapt: iterations 1-50, start >= 100, growth 1-8, max_scale 1-10 expected"));
  std::vector<long long> budgets;
  for (int k = 0; k < iterations; ++k) budgets.push_back(static_cast<long long>(std::llround(start * std::pow(growth, k))));
  std::vector<long long> uniform;
  if (args.has("uniform")) uniform = parse_levels(args.str("uniform"));
  else if (aj.contains("uniform")) uniform = aj["uniform"].get<std::vector<long long>>();
  else {
    uniform = budgets;
    for (int k = 0; k < 2; ++k) uniform.push_back(static_cast<long long>(std::llround(uniform.back() * std::max(growth, 1.5))));
  }
  ::mkdir(dir.c_str(), 0755);
  struct stat sb;
  if (::stat(dir.c_str(), &sb) != 0 || !S_ISDIR(sb.st_mode)) return fail(Status::error(dir + ": cannot create the output folder"));

  std::printf("%s: %s analysis, adaptive budgets", c.path.c_str(), c.analysis.c_str());
  for (long long b : budgets) std::printf(" %lld", b);
  std::printf("; uniform");
  for (long long b : uniform) std::printf(" %lld", b);
  std::printf("\n  %-9s %4s %8s %9s %12s %14s %7s %7s %6s %7s\n", "kind", "it", "hexes", "dofs", "rel_error", "qoi", "min_sj",
              "avg_sj", "scale", "sec");
  std::vector<Row> rows;
  std::vector<std::string> skipped;
  std::string stop_reason;
  // adaptive loop
  TetMesh tets;  // the working surface's tet mesh: every scale field lives on it
  Eigen::VectorXd tet_scale;
  HexMesh first_mesh;  // the first adaptive mesh is uniform: a uniform level of its size reuses it
  for (int it = 0; it < iterations; ++it) {
    const double t0 = now_seconds();
    std::fprintf(stderr, "hexmag adapt: adaptive mesh %d (%lld hexes)...\n", it, budgets[it]);
    PipelineResult res;
    Row r;
    r.kind = "adaptive";
    r.iteration = it;
    r.target = budgets[it];
    // A field the deformation cannot follow (an element left inverted, or one whose Jacobian
    // turns negative inside) is halved (its factor - 1), up to three times.
    Status m;
    for (int attempt = 0;; ++attempt) {
      m = mesh_case(c, budgets[it], it == 0 ? nullptr : &tets, tet_scale, res, stages);
      if (m) m = analyse(c, res.mesh, false, r.a, stages);
      if (m || it == 0 || attempt == 3) break;
      std::fprintf(stderr, "hexmag adapt: %s; halving the factors\n", m.message().c_str());
      tet_scale = (tet_scale.array() - 1) * 0.5 + 1;
    }
    if (!m) {
      if (it == 0) return fail(Status::error(case_path + ": the first mesh: " + m.message()));
      stop_reason = "iteration " + std::to_string(it) + " failed: " + m.message();
      break;
    }
    if (it == 0) {
      tets = res.vm.original;
      first_mesh = res.mesh;
    }
    // the largest factor the deformation used (the boxes route may have reduced its ROIs')
    r.max_scale = tet_scale.size() ? tet_scale.maxCoeff() : 1.0;
    if (c.route == "boxes" && tet_scale.size()) {
      r.max_scale = 1;
      for (const auto& roi : res.vm.rois) r.max_scale = std::max({r.max_scale, roi.scale_used[0], roi.scale_used[1], roi.scale_used[2]});
    }
    r.seconds = seconds_since(t0);
    rows.push_back(r);
    print_row(r);
    Eigen::VectorXd hs;
    const bool last = it + 1 == iterations;
    const bool reached = target_error > 0 && r.a.estimate.relative <= target_error;
    if (!last && !reached) {
      hs = adapt::hex_scale_field(res.mesh, r.a.estimate.eta, sp);
      tet_scale = adapt::tet_scale_field(tets, res.mesh, hs, sp);
    }
    if (!(s = write_iteration(dir + "/adaptive_" + std::to_string(it) + ".vtu", res.mesh, r.a, hs))) return fail(s);
    if (reached) {
      stop_reason = "the estimated error " + std::to_string(r.a.estimate.relative) + " is below the target " + std::to_string(target_error);
      break;
    }
    if (last) stop_reason = "iteration limit (" + std::to_string(iterations) + ") reached";
  }
  // uniform refinement
  for (size_t k = 0; k < uniform.size(); ++k) {
    const double t0 = now_seconds();
    std::fprintf(stderr, "hexmag adapt: uniform mesh %zu (%lld hexes)...\n", k, uniform[k]);
    PipelineResult res;
    Row r;
    r.kind = "uniform";
    r.iteration = static_cast<int>(k);
    r.target = uniform[k];
    if (!rows.empty() && uniform[k] == budgets[0]) {  // the same run as adaptive mesh 0
      r.a = rows.front().a;
      r.seconds = rows.front().seconds;
      rows.push_back(r);
      print_row(r);
      if (!(s = write_iteration(dir + "/uniform_" + std::to_string(k) + ".vtu", first_mesh, r.a, {}))) return fail(s);
      continue;
    }
    // a level that cannot be meshed or analysed is reported and skipped
    Status m = mesh_case(c, uniform[k], nullptr, {}, res, stages);
    if (m) m = analyse(c, res.mesh, false, r.a, stages);
    if (!m) {
      const std::string why = "uniform level " + std::to_string(k) + " (" + std::to_string(uniform[k]) + " hexes) skipped: " + m.message();
      std::fprintf(stderr, "hexmag adapt: warning: %s\n", why.c_str());
      skipped.push_back(why);
      continue;
    }
    r.seconds = seconds_since(t0);
    rows.push_back(r);
    print_row(r);
    if (!(s = write_iteration(dir + "/uniform_" + std::to_string(k) + ".vtu", res.mesh, r.a, {}))) return fail(s);
  }
  std::printf("  stop: %s\n", stop_reason.c_str());
  for (const auto& w : skipped) std::printf("  %s\n", w.c_str());
  // the measure: dofs the adaptive loop needs to reach the finest uniform error
  const Row* finest = nullptr;
  for (const auto& r : rows)
    if (r.kind == "uniform") finest = &r;
  const Row* reach = nullptr;
  for (const auto& r : rows)
    if (r.kind == "adaptive" && finest && r.a.estimate.relative <= finest->a.estimate.relative) {
      reach = &r;
      break;
    }
  nlohmann::json summary = nlohmann::json::object();
  if (finest) {
    summary["uniform_finest_error"] = finest->a.estimate.relative;
    summary["uniform_finest_dofs"] = finest->a.dofs;
    if (reach) {
      summary["adaptive_dofs_at_that_error"] = reach->a.dofs;
      summary["dof_ratio"] = static_cast<double>(reach->a.dofs) / static_cast<double>(finest->a.dofs);
      std::printf("  the adaptive loop reaches the finest uniform error %.4g with %lld dofs, %.2f of the uniform %lld\n",
                  finest->a.estimate.relative, reach->a.dofs, static_cast<double>(reach->a.dofs) / finest->a.dofs, finest->a.dofs);
    } else {
      std::printf("  the adaptive loop does not reach the finest uniform error %.4g\n", finest->a.estimate.relative);
    }
  }
  // outputs
  {
    std::ofstream csv(dir + "/convergence.csv");
    csv << "kind,iteration,target_hex,hex_count,dofs,relative_error,eta,energy_norm,qoi,min_sj,avg_sj,max_scale,seconds\n";
    char buf[512];
    for (const auto& r : rows) {
      std::snprintf(buf, sizeof buf, "%s,%d,%lld,%lld,%lld,%.10g,%.10g,%.10g,%.12g,%.6f,%.6f,%.4f,%.2f\n", r.kind.c_str(), r.iteration,
                    r.target, r.a.hexes, r.a.dofs, r.a.estimate.relative, r.a.estimate.eta_total, r.a.estimate.energy_norm, r.a.qoi,
                    r.a.min_sj, r.a.avg_sj, r.max_scale, r.seconds);
      csv << buf;
    }
    if (!csv) return fail(Status::error(dir + "/convergence.csv: write failed"));
  }
  nlohmann::json rj = nlohmann::json::array();
  for (const auto& r : rows) rj.push_back(row_json(r));
  const std::string qoi_name = rows.empty() ? "" : rows.front().a.qoi_name;
  nlohmann::json j{{"case", case_path}, {"name", c.name}, {"analysis", c.analysis}, {"qoi", qoi_name},
                   {"stop_reason", stop_reason}, {"skipped", skipped}, {"rows", rj}, {"summary", summary}, {"stages", to_json(stages)}};
  if (!(s = write_json(dir + "/convergence.json", j))) return fail(s);
  std::vector<PlotSeries> series(2);
  series[0] = {"adaptive (magnification by the error)", "#c0392b", {}, {}};
  series[1] = {"uniform", "#2c3e50", {}, {}};
  for (const auto& r : rows) {
    auto& se = series[r.kind == "adaptive" ? 0 : 1];
    se.x.push_back(static_cast<double>(r.a.dofs));
    se.y.push_back(r.a.estimate.relative);
  }
  if (!(s = write_loglog_svg(dir + "/convergence.svg", c.name + ": estimated relative energy error", "degrees of freedom",
                             "relative error (ZZ)", series)))
    return fail(s);
  std::printf("  wrote %s/convergence.csv, .json, .svg and the meshes\n", dir.c_str());
  return 0;
}

}  // namespace hexmag::cli
