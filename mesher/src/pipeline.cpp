#include "hexmag/pipeline.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "hexmag/aabb.h"
#include "hexmag/map_back.h"
#include "hexmag/quality.h"

namespace hexmag {
namespace {

// The warning of a polycube that failed and gave way to the grid (`where`: on what, or empty).
std::string polycube_fallback(const std::string& failure, const std::string& where, int split) {
  return "the polycube extractor failed (" + failure + "): the grid extractor runs instead" +
         (split > 1 ? ", its hexes split by " + std::to_string(split) : "") + (where.empty() ? "" : ", " + where);
}

// The grid's error after a polycube's failure names both (the stage table that holds the
// polycube's warning is not printed when the pipeline stops).
Status after_polycube(const std::string& failure, const Status& s) {
  if (s || failure.empty()) return s;
  return Status::error("the polycube extractor failed (" + failure + "), then the grid extractor: " + s.message());
}

// The split of the grid that follows a failed polycube: the one asked for, or by default
// PipelineParams::polycube_fallback_split.
int fallback_split(const PipelineParams& p) { return p.grid.split == 1 ? p.polycube_fallback_split : p.grid.split; }

// The grid that follows a failed polycube, on out.vm: its hexes split by `split`
// (PipelineParams::polycube_fallback_split), and made again unsplit when that fails (the
// magnified knot's coarse lattice falls apart at 10,000 hexes).
Status grid_after_polycube(const Segmentation& seg, PipelineParams pg, int split, PipelineResult& out,
                           std::vector<StageStats>& st, const std::function<void(const char*)>& progress) {
  pg.extractor = "grid";
  pg.grid.split = split;
  if (split == 1) return run_pipeline_on(seg, pg, out, &st, progress);
  // the split grid's own error, not wrapped in the polycube's (the unsplit grid's error is)
  const std::string failure = std::move(out.polycube_failure);
  out.polycube_failure.clear();
  Status s = run_pipeline_on(seg, pg, out, &st, progress);
  out.polycube_failure = failure;
  if (s && out.optimized) return s;
  if (st.empty()) st.push_back(StageStats("extract grid"));
  st.back().warn("the grid with its hexes split by " + std::to_string(split) + " failed (" +
                 (s ? out.optimized.message() : s.message()) + "): the grid runs again unsplit");
  pg.grid.split = 1;
  out.optimized = Status{};
  return run_pipeline_on(seg, pg, out, &st, progress);
}

}  // namespace

Status run_pipeline(const Segmentation& seg, const PipelineParams& p, PipelineResult& out,
                    std::vector<StageStats>* stages, const std::function<void(const char*)>& progress) {
  out = PipelineResult{};
  if (progress) progress("magnifying");
  MagnifyParams mp = p.surface;
  if (p.extractor == "polycube") mp.band = p.polycube_band;
  Status s = magnify_volume(seg, mp, p.volume, out.vm, stages);
  if (!s) return s;
  const bool own_band = p.extractor == "polycube" && p.polycube_falls_back && mp.band != p.surface.band && !out.vm.rois.empty();
  if (!own_band) return run_pipeline_on(seg, p, out, stages, progress);
  PipelineParams pc = p;
  pc.polycube_falls_back = false;
  s = run_pipeline_on(seg, pc, out, stages, progress);
  if (s || out.polycube_failure.empty()) return s;
  // the polycube failed: the grid on the grid's own magnification
  const std::string failure = out.polycube_failure;
  if (progress) progress("magnifying again with the grid's band");
  std::vector<StageStats> local;
  std::vector<StageStats>& st = stages ? *stages : local;
  if (st.empty()) st.push_back(StageStats("extract polycube"));
  char band[32];
  std::snprintf(band, sizeof band, "%g", p.surface.band);
  const int split = fallback_split(p);
  st.back().warn(polycube_fallback(failure, std::string("on the magnification with band ") + band, split));
  PolycubeExtraction failed = std::move(out.polycube);  // its labelling stays in the result
  out = PipelineResult{};
  // its stages are named apart from the polycube's magnification, which ran too
  const size_t first = st.size();
  if (!(s = magnify_volume(seg, p.surface, p.volume, out.vm, &st))) return s;
  for (size_t i = first; i < st.size(); ++i) st[i].name += std::string(" (band ") + band + ")";
  s = grid_after_polycube(seg, p, split, out, st, progress);
  out.polycube = std::move(failed);
  out.polycube_failure = failure;
  return after_polycube(failure, s);
}

namespace {

// PipelineParams::grid_fill_below: out holds a valid grid mesh; when its mean scaled Jacobian is
// under the bound, the mesh with the core's concave steps closed is made at the same core offset
// and lattice shift, and kept if it is better.  `finish` optimizes, maps back and optimizes out's
// grid mesh (false: given up in the magnified space), and sets s when a stage fails outright; a
// failure of the second mesh leaves the first in out, so nothing fails here.
template <class Finish, class Say>
void close_the_core(const Segmentation& seg, const PipelineParams& p, PipelineResult& out, std::vector<StageStats>& st,
                      Status& s, Finish& finish, Say& say) {
  const Eigen::VectorXd sj = scaled_jacobian(out.mesh);
  const double mean = sj.mean(), least = sj.minCoeff();
  if (mean >= p.grid_fill_below) return;
  const long long genus_in = surface_genus(seg.surface.F);
  const auto genus_miss = [&](const HexMesh& m) { return std::llabs(surface_genus(hex_boundary_surface(m).F) - genus_in); };
  char why[240];
  std::snprintf(why, sizeof why, "the mean scaled Jacobian is %.4f, under %g: the mesh is made again with the core's concave steps closed",
                mean, p.grid_fill_below);
  st.back().warn(why);
  GridHexMesh first_grid = out.grid;
  HexMesh first_mesh = out.mesh;
  const long long first_miss = genus_miss(first_mesh);
  GridParams gp = p.grid;
  gp.core_offset = out.core_offset;
  gp.shift = out.grid_shift;
  gp.fill_outside = p.grid_fill;
  if (gp.h == 0) gp.h_start = out.grid.h;  // the closing adds a few per cent of cells
  say("extracting the hex mesh with the core's concave steps closed");
  StageStats ex("extract grid (closed core)");
  Status e = extract_grid(out.vm.deformed, out.deformed_surface, gp, out.grid, &ex);
  ex.add("core_offset", gp.core_offset);
  ex.add("shift", gp.shift);
  st.push_back(ex);
  std::string verdict;
  if (e) {
    const size_t first = st.size();
    out.optimized = Status::error("not optimized");
    const bool done = finish("the core closed", true, p.optimize, true);
    for (size_t i = first; i < st.size(); ++i) st[i].name += " (closed core)";
    if (!s) {
      verdict = s.message();
      s = Status{};
    } else if (!done || !out.optimized) {
      verdict = "its mesh keeps hexes inverted";
    } else {
      const Eigen::VectorXd sj2 = scaled_jacobian(out.mesh);
      const double mean2 = sj2.mean(), least2 = sj2.minCoeff();
      const long long miss2 = genus_miss(out.mesh);
      // with a count asked, no farther from it than the first mesh or the tolerance
      const auto off_count = [&](const HexMesh& m) {
        return std::abs(static_cast<double>(m.H.rows()) / static_cast<double>(std::max<long long>(p.grid.target_hexes, 1)) - 1);
      };
      const bool counted = p.grid.h > 0 || off_count(out.mesh) <= std::max(p.grid.tol_hexes, off_count(first_mesh));
      std::snprintf(why, sizeof why, "%.3f / %.4f, the boundary's genus %lld from the input's, %lld hexes", least2, mean2, miss2,
                    static_cast<long long>(out.mesh.H.rows()));
      if (mean2 > mean && least2 >= std::min(least, p.grid_retry_below) && miss2 <= first_miss && counted) {
        out.core_fill = gp.fill_outside;
        st.back().warn(std::string("the mesh with the core closed is kept: ") + why);
        return;
      }
      verdict = std::string("its mesh is no better: ") + why;
    }
  } else {
    verdict = e.message();
  }
  std::snprintf(why, sizeof why, "the first mesh is kept (%.3f / %.4f, genus %lld from the input's, %lld hexes): ", least, mean,
                first_miss, static_cast<long long>(first_mesh.H.rows()));
  st.back().warn(why + verdict);
  out.grid = std::move(first_grid);
  out.mesh = std::move(first_mesh);
  out.optimized = Status{};
}

}  // namespace

Status run_pipeline_on(const Segmentation& seg, const PipelineParams& p, PipelineResult& out,
                       std::vector<StageStats>* stages, const std::function<void(const char*)>& progress) {
  auto say = [&](const char* what) {
    if (progress) progress(what);
  };
  std::vector<StageStats> local;
  std::vector<StageStats>& st = stages ? *stages : local;
  Status s;
  // In the magnified space the surface vertices slide on the deformed working surface; in the
  // original space on the fitting surface, the input remeshed finer where the working surface
  // misses it (projecting onto bunny00's 75k raw triangles folded hexes).
  out.deformed_surface = TriMesh{out.vm.deformed.V.topRows(out.vm.surface_vertices), seg.surface.F};
  if (p.core_offsets.empty()) return Status::error("pipeline: no core offset to try");
  // Optimize the uniform mesh in the magnified space, map it back and optimize it there.
  // @return false when a hex stayed inverted in the magnified space and `may_give_up` let the
  // caller try another mesh at once (nothing is mapped back then)
  // `fitting`: the original-space optimizer slides on the fitting surface (else the working one)
  auto finish = [&](const char* what, bool may_give_up, const OptimizeParams& op, bool fitting) {
    say("optimizing in the magnified space");
    StageStats o1("optimize magnified");
    OptimizeReport r1;
    OptimizeParams op1 = op;
    if (may_give_up) op1.give_up_fraction = 0.5;  // the next attempt is there
    // The map back moves every vertex again: the worst hexes are raised in the original space,
    // and only there a flat hex is as bad as an inverted one (counted so in the magnified space,
    // anchor's first attempt at 9,500 hexes was given up, where the original space makes it
    // 0.284 / 0.859; the third gave 0.253 / 0.838).
    op1.worst.sweeps = 0;
    op1.flat = 0;
    (void)optimize_hex(out.deformed_surface, out.grid.on_surface, out.grid.feature, out.grid.labels, op1, out.grid.mesh, &r1, &o1);
    // Inverted hexes the magnified-space optimizer leaves have not been untangled in the original
    // space either (elephant at core offset 0.1: 204 left after 77 s of both), so the next
    // attempt is made at once.
    if (r1.inverted_after > 0 && may_give_up) {
      o1.warn(std::to_string(r1.inverted_after) + " hexes stay inverted in the magnified space with " + what);
      st.push_back(o1);
      out.optimized = Status::error(std::to_string(r1.inverted_after) + " hexes stay inverted in the magnified space");
      return false;
    }
    st.push_back(o1);
    say("mapping back");
    StageStats mb("map back");
    const auto t0 = std::chrono::steady_clock::now();
    out.mesh = out.grid.mesh;
    MapBackReport mbr;
    if (!(s = map_back(out.vm.deformed, out.vm.original, out.grid.mesh.V, out.mesh.V, &mbr))) return true;
    mb.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    mb.add("points", static_cast<double>(mbr.points));
    mb.add("outside", static_cast<double>(mbr.outside));
    const Eigen::VectorXd sj = scaled_jacobian(out.mesh);
    mb.add("inverted", static_cast<double>((sj.array() <= 0).count()));
    mb.add("min_sj", sj.minCoeff());
    st.push_back(mb);
    say("optimizing");
    StageStats o2("optimize");
    // (patch labels number the working surface's faces: with them, the working surface)
    const TriMesh& surface = fitting && out.grid.labels.empty() ? seg.fitting_surface() : seg.surface;
    out.optimized = optimize_hex(surface, out.grid.on_surface, out.grid.feature, out.grid.labels, op, out.mesh, nullptr, &o2);
    if (!out.optimized && may_give_up) o2.warn(out.optimized.message() + " with " + what);
    st.push_back(o2);
    return true;
  };
  if (p.extractor != "grid" && p.extractor != "polycube")
    return Status::error("pipeline: unknown extractor '" + p.extractor + "' (grid or polycube)");
  if (p.extractor == "polycube") {
    // @return true when the polycube's mesh is valid (out holds it), false when it failed (out's
    // polycube_failure says why) or a stage failed outright (s)
    auto polycube = [&](const PolycubeParams& pp) {
      say(pp.align.rounds > 0 ? "extracting the hex mesh through the polycube of the aligned volume"
                              : "extracting the hex mesh through the polycube");
      StageStats ex("extract polycube");
      const Status ps = extract_polycube(out.vm.deformed, out.deformed_surface, pp, out.polycube, &ex);
      ex.add("align_rounds", pp.align.rounds);
      if (!ps) {
        out.polycube_failure = ps.message();
        st.push_back(ex);
        return false;
      }
      out.grid = out.polycube.hex;
      st.push_back(ex);
      out.polycube_align = pp.align.rounds;
      // The polycube's mesh slides on the working surface: on the fitting surface the magnified
      // bear fell from 0.333 to 0.145 and the unmagnified one went from 25.7 to 47.2 per mille
      // (session 27).  Remeshed finer, the fitting surface has none of the creases along which
      // the working surface keeps 26 of the magnified bear's boundary vertices; the fitting pull
      // is not the cause (the same meshes with fit_weight 0).
      if (finish("the polycube", true, p.polycube_optimize, false) && s && out.optimized) return true;
      if (s) out.polycube_failure = out.optimized.message();
      return false;
    };
    PolycubeParams pp = p.polycube;
    pp.target_hexes = p.grid.target_hexes;
    if (polycube(pp)) {
      out.extractor = "polycube";
      const double least = scaled_jacobian(out.mesh).minCoeff();
      if (least >= p.polycube_retry_below || pp.align.rounds > 0 || p.polycube_retry_align <= 0) return {};
      st.back().warn("the polycube's least scaled Jacobian is " + std::to_string(least) + ": a second polycube with " +
                     std::to_string(p.polycube_retry_align) + " alignment rounds follows");
      PipelineResult first = out;
      pp.align.rounds = p.polycube_retry_align;
      const bool second = polycube(pp);
      if (!s) return s;
      const double least2 = second ? scaled_jacobian(out.mesh).minCoeff() : -1;
      if (second && least2 > least) {
        st.back().warn("the aligned polycube's mesh is kept (least scaled Jacobian " + std::to_string(least2) + ")");
        return {};
      }
      const std::string why = second ? "reaches " + std::to_string(least2) : "failed (" + out.polycube_failure + ")";
      out = std::move(first);
      st.back().warn("the first polycube's mesh is kept: the aligned one " + why);
      return {};
    }
    if (!s) return s;
    if (!p.polycube_falls_back) return Status::error("pipeline: the polycube extractor failed: " + out.polycube_failure);
    const int split = fallback_split(p);
    st.back().warn(polycube_fallback(out.polycube_failure, "", split));
    if (split != p.grid.split) return grid_after_polycube(seg, p, split, out, st, progress);
  }
  out.extractor = "grid";
  out.polycube_align = 0;
  out.grid_split = p.grid.split;
  const size_t shifts = std::max<size_t>(p.grid_shifts.size(), 1);
  const size_t attempts = p.core_offsets.size() * shifts;
  // a valid mesh under grid_retry_below, kept while the next shifted lattice is tried
  struct Kept {
    GridHexMesh grid;
    HexMesh mesh;
    double core_offset, shift, least;
  };
  std::optional<Kept> kept;
  for (size_t a = 0; a < attempts; ++a) {
    GridParams gp = p.grid;
    gp.core_offset = p.core_offsets[a / shifts];
    gp.shift = p.grid_shifts.empty() ? 0.0 : p.grid_shifts[a % shifts];
    say("extracting the hex mesh");
    StageStats ex("extract grid");
    if (!(s = extract_grid(out.vm.deformed, out.deformed_surface, gp, out.grid, &ex))) {
      if (!kept) return after_polycube(out.polycube_failure, s);
      ex.warn(s.message() + ": the kept mesh stays");
      st.push_back(ex);
      s = Status{};
      break;
    }
    ex.add("core_offset", gp.core_offset);
    ex.add("shift", gp.shift);
    st.push_back(ex);
    out.core_offset = gp.core_offset;
    out.grid_shift = gp.shift;
    out.core_fill = gp.fill_outside;
    const bool last = a + 1 == attempts, last_shift = (a + 1) % shifts == 0;
    char what[160];
    std::snprintf(what, sizeof what, "core offset %g and lattice shift %g: trying %s", gp.core_offset, gp.shift,
                  last_shift ? "a thicker padding" : "a shifted lattice");
    if (!finish(what, (!last || p.grid_give_up_last) && !kept, p.optimize, true)) continue;
    if (!s) return s;
    if (!out.optimized) {
      if (kept) break;  // restored below
      continue;         // the next attempt (after the last, its failure is the result)
    }
    const double least = scaled_jacobian(out.mesh).minCoeff();
    if (kept && kept->least >= least) break;
    kept.reset();
    if (least >= p.grid_retry_below || last_shift) break;
    kept = Kept{out.grid, out.mesh, gp.core_offset, gp.shift, least};
    st.back().warn("the least scaled Jacobian is " + std::to_string(least) + ", under " +
                   std::to_string(p.grid_retry_below) + ": a shifted lattice follows");
  }
  if (kept) {
    out.grid = std::move(kept->grid);
    out.mesh = std::move(kept->mesh);
    out.core_offset = kept->core_offset;
    out.grid_shift = kept->shift;
    out.optimized = Status{};
    st.back().warn("the mesh of lattice shift " + std::to_string(out.grid_shift) + " is kept (least scaled Jacobian " +
                   std::to_string(kept->least) + ")");
  }
  if (out.optimized && p.grid_fill_below > 0 && p.grid.fill_outside < 0) close_the_core(seg, p, out, st, s, finish, say);
  return {};
}

std::vector<double> hex_roi_ids(const HexMesh& mesh, const VolumeMagnification& vm) {
  std::vector<double> roi(mesh.H.rows(), -1);
  for (Eigen::Index e = 0; e < mesh.H.rows(); ++e) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 8; ++k) c += mesh.V.row(mesh.H(e, k)).transpose() / 8;
    for (const auto& r : vm.rois)
      if (box_distance(r.box, c) == 0) roi[e] = r.id;
  }
  return roi;
}

}  // namespace hexmag
