#include "adapt_case.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "fem_setup.h"
#include "hexmag/adapt/sizing.h"
#include "hexmag/fem/assemble.h"
#include "hexmag/fem/solve.h"
#include "hexmag/fem/stress.h"
#include "hexmag/io.h"
#include "hexmag/quality.h"
#include "hexmag/shapes.h"
#include "hexmag/surface_check.h"
#include "report.h"

namespace hexmag::cli {

Status load_adapt_case(const std::string& path, const std::string& data_dir, AdaptCase& c,
                       std::vector<StageStats>& stages) {
  c = AdaptCase{};
  c.path = path;
  std::ifstream in(path);
  if (!in) return Status::error(path + ": cannot open file for reading");
  try {
    in >> c.j;
  } catch (const std::exception& e) {
    return Status::error(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  auto bad = [&](const std::string& why) { return Status::error(path + ": " + why); };
  try {
    if (!c.j.is_object()) return bad("the case must be a JSON object");
    c.name = c.j.value("name", std::string("case"));
    if (!c.j.contains("model") || !c.j["model"].is_object()) return bad("the case needs a 'model' object");
    const auto& mj = c.j["model"];
    StageStats read("read");
    const double t0 = now_seconds();
    Status s;
    if (mj.contains("shape")) {
      std::map<std::string, double> params;
      for (const auto& [k, v] : mj.items())
        if (k != "shape") {
          if (!v.is_number()) return bad("model: parameter '" + k + "' must be a number");
          params[k] = v.get<double>();
        }
      s = make_shape(mj["shape"].get<std::string>(), params, c.input);
      if (s) s = check_surface(mj["shape"].get<std::string>(), c.input, SurfaceCheckParams{});
    } else if (mj.contains("file")) {
      s = load_surface(data_dir + "/" + mj["file"].get<std::string>(), c.input, SurfaceCheckParams{});
    } else {
      return bad("model: needs a 'shape' or a 'file'");
    }
    if (!s) return bad(s.message());
    read.seconds = seconds_since(t0);
    read.add("faces", static_cast<double>(c.input.F.rows()));
    stages.push_back(read);
    // mesh options
    const nlohmann::json mo = c.j.value("mesh", nlohmann::json::object());
    SegmentParams sp;
    sp.target_faces = mo.value("faces", sp.target_faces);
    if (sp.target_faces < 500 || sp.target_faces > 200000) return bad("mesh.faces must be 500 to 200000");
    const std::string axes = mo.value("grid_axes", std::string("principal"));
    if (axes != "principal" && axes != "xyz") return bad("mesh.grid_axes must be 'principal' or 'xyz'");
    c.pipeline.grid.principal_axes = axes == "principal";
    for (const char* key : {"keep_planes", "float_planes", "pillow"})
      if (mo.contains(key) && !mo[key].is_boolean()) return bad(std::string("mesh.") + key + " must be true or false");
    c.pipeline.grid.pillow_patches = mo.value("pillow", false);
    c.scale_field.keep_planes = mo.value("keep_planes", false);
    c.scale_field.float_planes = mo.value("float_planes", false);
    c.pipeline.grid.target_hexes = mo.value("target_hex", 2000LL);
    if (c.pipeline.grid.target_hexes < 100 || c.pipeline.grid.target_hexes > 2000000) return bad("mesh.target_hex must be 100 to 2e6");
    StageStats seg("segment");
    if (!(s = segment_surface(c.input, sp, c.seg, &seg))) return bad(s.message());
    if (!(s = select_rois("none", {}, sp, c.seg))) return bad(s.message());
    c.segment = sp;
    stages.push_back(seg);
    // material and analysis
    if (c.j.contains("material")) {
      const auto& m = c.j["material"];
      c.material.E = m.value("E", c.material.E);
      c.material.nu = m.value("nu", c.material.nu);
      c.material.rho = m.value("rho", c.material.rho);
    }
    if (!(s = c.material.validate())) return bad(s.message());
    c.analysis = c.j.value("analysis", std::string("static"));
    if (c.analysis != "static" && c.analysis != "modal") return bad("analysis must be 'static' or 'modal'");
    c.modes = c.j.value("modes", 6);
    if (c.modes < 1 || c.modes > 50) return bad("modes must be 1 to 50");
  } catch (const nlohmann::json::exception& e) {
    return bad(std::string("wrong type of value (") + e.what() + ")");
  }
  return {};
}

namespace {

int voigt_index(const std::string& comp) {
  static const char* names[6] = {"xx", "yy", "zz", "yz", "xz", "xy"};
  for (int i = 0; i < 6; ++i)
    if (comp == names[i]) return i;
  return -1;
}

}  // namespace

Status analyse(const AdaptCase& c, HexMesh& mesh, bool spectra, Analysis& a, std::vector<StageStats>& stages) {
  a = Analysis{};
  Status s = fem::orient_cells(mesh);
  if (!s) return s;
  const Eigen::VectorXd sj = scaled_jacobian(mesh);
  a.hexes = mesh.H.rows();
  a.dofs = 3 * mesh.V.rows();
  a.min_sj = sj.minCoeff();
  a.avg_sj = sj.mean();
  StageStats asmb("assemble"), solve("solve"), est("estimate");
  fem::AssemblyParams ap;
  ap.quadrature = c.j.value("quadrature", 10);
  const nlohmann::json q = c.j.value("qoi", nlohmann::json{{"type", c.analysis == "modal" ? "frequency" : "strain_energy"}});
  const std::string type = q.value("type", std::string());
  // the (K, M) modes: for a modal analysis, for compare, or for a frequency as the QoI
  const bool need_modes = c.analysis == "modal" || spectra || type == "frequency";
  fem::SparseMatrix K, M;
  if (!(s = fem::assemble(mesh, c.material, ap, K, need_modes ? &M : nullptr, &asmb))) return s;
  stages.push_back(asmb);
  fem::Dirichlet bc;
  if (c.analysis == "static") {
    LoadCase lc;
    try {
      s = load_case(c.j, mesh, lc);
    } catch (const nlohmann::json::exception& e) {
      s = Status::error(std::string("wrong type of value (") + e.what() + ")");
    }
    if (!s) return Status::error(c.path + ": " + s.message());
    bc = lc.supports;
    fem::StaticResult r;
    if (!(s = fem::solve_static(mesh, K, lc.loads, lc.supports, fem::StaticParams{}, r, &solve))) return s;
    a.u = r.u;
    a.strain_energy = r.strain_energy;
  }
  fem::ModalParams mp;
  mp.modes = c.modes;
  if (need_modes) {
    fem::ModalResult gr;
    if (!(s = fem::generalized_eigenvalues(K, M, bc, mp, gr, &solve))) return s;
    const double two_pi = 2 * std::acos(-1.0);
    for (Eigen::Index i = 0; i < gr.eigenvalues.size(); ++i) {
      a.eigenvalues.push_back(gr.eigenvalues[i]);
      a.frequencies.push_back(std::sqrt(std::max(0.0, gr.eigenvalues[i])) / two_pi);
    }
    if (c.analysis == "modal") a.u = gr.vectors.col(0);
  }
  if (spectra) {
    fem::ModalResult kr;
    if (!(s = fem::stiffness_eigenvalues(K, bc, mp, kr, &solve))) return s;
    a.stiffness_eigenvalues.assign(kr.eigenvalues.data(), kr.eigenvalues.data() + kr.eigenvalues.size());
  }
  stages.push_back(solve);
  const double t0 = now_seconds();
  a.estimate = adapt::zz_estimate(mesh, c.material, a.u);
  est.seconds = seconds_since(t0);
  est.add("relative_error", a.estimate.relative);
  stages.push_back(est);
  // quantity of interest
  const double divide = q.value("divide_by", 1.0);
  if (type == "strain_energy") {
    if (c.analysis != "static") return Status::error(c.path + ": qoi strain_energy needs a static analysis");
    a.qoi = a.strain_energy;
  } else if (type == "max_von_mises" || type == "max_stress") {
    if (c.analysis != "static") return Status::error(c.path + ": qoi " + type + " needs a static analysis");
    const Eigen::MatrixXd S = fem::nodal_stress(mesh, c.material, a.u);
    if (type == "max_von_mises") {
      a.qoi = fem::von_mises(S).maxCoeff();
    } else {
      const int k = voigt_index(q.value("component", std::string("xx")));
      if (k < 0) return Status::error(c.path + ": qoi component must be one of xx yy zz yz xz xy");
      a.qoi = S.col(k).maxCoeff();
    }
  } else if (type == "displacement") {
    if (c.analysis != "static") return Status::error(c.path + ": qoi displacement needs a static analysis");
    const auto p = q.value("point", std::vector<double>{});
    const std::string comp = q.value("component", std::string("x"));
    if (p.size() != 3 || comp.size() != 1 || comp[0] < 'x' || comp[0] > 'z')
      return Status::error(c.path + ": qoi displacement needs a 'point' [x, y, z] and a 'component' x, y or z");
    Eigen::Index v = 0;
    (mesh.V.rowwise() - Eigen::RowVector3d(p[0], p[1], p[2])).rowwise().squaredNorm().minCoeff(&v);
    a.qoi = a.u[3 * v + (comp[0] - 'x')];
  } else if (type == "frequency") {
    const int mode = q.value("mode", 1);
    if (mode < 1 || mode > static_cast<int>(a.frequencies.size())) return Status::error(c.path + ": qoi mode out of range");
    a.qoi = a.frequencies[mode - 1];
  } else {
    return Status::error(c.path + ": qoi type must be strain_energy, max_von_mises, max_stress, displacement or frequency");
  }
  a.qoi /= divide;
  a.qoi_name = q.value("name", type);
  return {};
}

Status mesh_case(const AdaptCase& c, long long target_hex, const TetMesh* vm_original, const Eigen::VectorXd& tet_scale,
                 PipelineResult& out, std::vector<StageStats>& stages) {
  PipelineParams pp = c.pipeline;
  pp.grid.target_hexes = target_hex;
  Status s;
  if (tet_scale.size() > 0 && !vm_original) return Status::error("mesh: a scale field needs its tet mesh");
  if (tet_scale.size() == 0) {
    s = run_pipeline(c.seg, pp, out, &stages);
  } else if (c.route == "boxes") {
    Segmentation seg;
    int rois = 0;
    StageStats st("ROI clusters");
    if (!(s = adapt::rois_from_scale(c.seg, *vm_original, tet_scale, adapt::RoiClusterParams{}, seg, &rois))) return s;
    st.add("rois", rois);
    stages.push_back(st);
    s = run_pipeline(seg, pp, out, &stages);
  } else {
    out = PipelineResult{};
    StageStats st("magnify by scale");
    s = magnify_by_scale(*vm_original, c.seg.surface.F, c.seg.surface.V.rows(), tet_scale, c.scale_field, out.vm, &st);
    stages.push_back(st);
    if (s) s = run_pipeline_on(c.seg, pp, out, &stages);
  }
  if (!s) return s;
  if (!out.optimized) return out.optimized;
  return {};
}

Status write_loglog_svg(const std::string& path, const std::string& title, const std::string& xlabel,
                        const std::string& ylabel, const std::vector<PlotSeries>& series, bool log_x) {
  auto lx = [&](double x) { return log_x ? std::log10(x) : x; };
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size(); ++i)
      if (s.x[i] > 0 && s.y[i] > 0) {
        x0 = std::min(x0, lx(s.x[i]));
        x1 = std::max(x1, lx(s.x[i]));
        y0 = std::min(y0, std::log10(s.y[i]));
        y1 = std::max(y1, std::log10(s.y[i]));
      }
  if (x0 > x1) return Status::error(path + ": nothing positive to plot");
  if (log_x) {
    x0 = std::floor(x0 * 4) / 4;
    x1 = std::ceil(x1 * 4) / 4 + (x1 == x0 ? 0.25 : 0);
  } else {
    x0 -= 0.5;
    x1 += 0.5;
  }
  y0 = std::floor(y0 * 4) / 4;
  y1 = std::ceil(y1 * 4) / 4 + (y1 == y0 ? 0.25 : 0);
  const double W = 640, H = 440, L = 80, R = 20, T = 40, B = 60;
  auto px = [&](double x) { return L + (lx(x) - x0) / (x1 - x0) * (W - L - R); };
  auto py = [&](double y) { return H - B - (std::log10(y) - y0) / (y1 - y0) * (H - T - B); };
  std::ofstream o(path);
  if (!o) return Status::error(path + ": cannot open file for writing");
  char buf[512];
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  std::snprintf(buf, sizeof buf, "<text x=\"%g\" y=\"24\" text-anchor=\"middle\" font-size=\"14\">%s</text>\n", W / 2, title.c_str());
  o << buf;
  // grid lines at 1, 2, 5 times the powers of ten
  if (!log_x)
    for (int k = static_cast<int>(std::ceil(x0)); k <= static_cast<int>(std::floor(x1)); ++k) {
      std::snprintf(buf, sizeof buf,
                    "<line x1=\"%.1f\" y1=\"%g\" x2=\"%.1f\" y2=\"%g\" stroke=\"#ddd\"/><text x=\"%.1f\" y=\"%g\" text-anchor=\"middle\">%d</text>\n",
                    px(k), T, px(k), H - B, px(k), H - B + 16, k);
      o << buf;
    }
  for (int axis = log_x ? 0 : 1; axis < 2; ++axis) {
    const double lo = axis == 0 ? x0 : y0, hi = axis == 0 ? x1 : y1;
    for (int e = static_cast<int>(std::floor(lo)); e <= static_cast<int>(std::ceil(hi)); ++e)
      for (double m : {1.0, 2.0, 5.0}) {
        const double v = m * std::pow(10.0, e);
        if (std::log10(v) < lo - 1e-9 || std::log10(v) > hi + 1e-9) continue;
        if (axis == 0)
          std::snprintf(buf, sizeof buf,
                        "<line x1=\"%.1f\" y1=\"%g\" x2=\"%.1f\" y2=\"%g\" stroke=\"#ddd\"/><text x=\"%.1f\" y=\"%g\" text-anchor=\"middle\">%g</text>\n",
                        px(v), T, px(v), H - B, px(v), H - B + 16, v);
        else
          std::snprintf(buf, sizeof buf,
                        "<line x1=\"%g\" y1=\"%.1f\" x2=\"%g\" y2=\"%.1f\" stroke=\"#ddd\"/><text x=\"%g\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n",
                        L, py(v), W - R, py(v), L - 4, py(v) + 4, v);
        o << buf;
      }
  }
  std::snprintf(buf, sizeof buf, "<rect x=\"%g\" y=\"%g\" width=\"%g\" height=\"%g\" fill=\"none\" stroke=\"black\"/>\n", L, T, W - L - R, H - T - B);
  o << buf;
  std::snprintf(buf, sizeof buf, "<text x=\"%g\" y=\"%g\" text-anchor=\"middle\">%s</text>\n", (L + W - R) / 2, H - 16, xlabel.c_str());
  o << buf;
  std::snprintf(buf, sizeof buf, "<text transform=\"translate(18,%g) rotate(-90)\" text-anchor=\"middle\">%s</text>\n", (T + H - B) / 2, ylabel.c_str());
  o << buf;
  for (size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    o << "<polyline fill=\"none\" stroke=\"" << s.colour << "\" stroke-width=\"2\" points=\"";
    for (size_t i = 0; i < s.x.size(); ++i)
      if (s.x[i] > 0 && s.y[i] > 0) o << px(s.x[i]) << "," << py(s.y[i]) << " ";
    o << "\"/>\n";
    for (size_t i = 0; i < s.x.size(); ++i)
      if (s.x[i] > 0 && s.y[i] > 0) o << "<circle cx=\"" << px(s.x[i]) << "\" cy=\"" << py(s.y[i]) << "\" r=\"3.5\" fill=\"" << s.colour << "\"/>\n";
    std::snprintf(buf, sizeof buf, "<text x=\"%g\" y=\"%g\" fill=\"%s\">%s</text>\n", W - R - 200, T + 18 + 16.0 * k, s.colour.c_str(), s.label.c_str());
    o << buf;
  }
  o << "</svg>\n";
  if (!o) return Status::error(path + ": write failed");
  return {};
}

}  // namespace hexmag::cli
