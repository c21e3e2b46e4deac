#include "pipeline_options.h"

#include <cstdio>

#include "hexmag/surface_check.h"
#include "report.h"

namespace hexmag::cli {

void declare_segment_options(Args& args, bool fitting) {
  args.option("faces", "N", "working resolution in triangles (0 keeps the input)", "8000");
  if (fitting)
    args.option("fit-tolerance", "E",
                "where the working surface misses the input by more than E per mille of the diagonal, the hex boundary is "
                "fitted to the input remeshed with edges up to 8 times finer there (bunny00's ear: 11.9 per mille at 8,000 "
                "faces, 1.4 so; 0: the working surface)",
                "1");
  args.option("roi", "WHICH", "auto, none, or segment ids ID,ID,...", "auto")
      .option("scale", "ID=F|ID=AxBxC", "scale factor of a segment (repeatable; makes it an ROI)")
      .option("min-scale", "F", "automatic ROI when mean size / segment size >= F", "1.25")
      .option("max-scale", "F", "cap on automatic scale factors, the paper's 2 by default (hexmag mesh bunny00.off: 0.49/0.88 and Hausdorff 24 per mille at 2, 0.46/0.85 and 65 at 4: see bench/README.md)", "2")
      .option("merge-ratio", "F", "merge neighbouring segments whose sizes differ by less", "1.6")
      .option("min-aspect", "F", "automatic ROI needs area / (2 pi size^2) >= F (a protrusion)", "1")
      .option("min-bulge", "F",
              "automatic ROI needs the segment's bulge (see hexmag segment; 1 a sphere, negative a bore or socket) > F: "
              "0 leaves holes out (the pipe's bore, anchor's sockets), whose magnification enlarges no material (-1: off)",
              "0");
}

SegmentParams read_segment_options(const Args& args, bool fitting) {
  SegmentParams p;
  p.target_faces = static_cast<int>(args.integer("faces", 0, 2000000));
  if (p.target_faces > 0 && p.target_faces < 200) throw UsageError("--faces: at least 200 (or 0)");
  p.remesh_tolerance_rel = fitting ? args.number("fit-tolerance", 0.0, 1000.0) / 1000 : 0.0;
  p.min_scale = args.number("min-scale", 1.0, 100.0);
  p.max_scale = args.number("max-scale", 1.0, 100.0);
  p.merge_ratio = args.number("merge-ratio", 1.0, 100.0);
  p.min_roi_aspect = args.number("min-aspect", 0.0, 1000.0);
  p.min_roi_bulge = args.number("min-bulge", -1.0, 1.0);
  return p;
}

void declare_magnify_options(Args& args, bool fitting) {
  declare_segment_options(args, fitting);
  args.option("band", "F", "free band around an ROI, in widths of its box base (the wider, the gentler the size transition; hexmag mesh --extractor polycube uses 0.5 unless this is given)", "1")
      .option("merge-after", "N", "two ROIs whose surfaces still meet after N factor reductions of both are magnified together, by one similarity (elephant's tusk beside its trunk; -1: never)", "3")
      .option("tet-volume", "F", "max tet volume / bbox diagonal^3 (0: no bound)", "1e-4")
      .option("tet-quality", "F", "TetGen radius-edge bound, >= 1.1 (0: none)", "1.5");
}

MagnifyOptions read_magnify_options(const Args& args, bool fitting) {
  MagnifyOptions o;
  o.segment = read_segment_options(args, fitting);
  MagnifyParams& mp = o.surface;
  VolumeParams& vp = o.volume;
  mp.band = args.number("band", 0.0, 10.0);
  vp.merge_after = static_cast<int>(args.integer("merge-after", -1, 100));
  vp.tet.max_volume_rel = args.number("tet-volume", 0.0, 1.0);
  if (vp.tet.max_volume_rel > 0 && vp.tet.max_volume_rel < 1e-7)
    throw UsageError("--tet-volume: at least 1e-7 (or 0); smaller bounds ask for billions of tets");
  vp.tet.radius_edge = args.number("tet-quality", 0.0, 100.0);
  if (vp.tet.radius_edge > 0 && vp.tet.radius_edge < 1.1) throw UsageError("--tet-quality: at least 1.1 (or 0)");
  return o;
}

Status read_and_remesh(const std::string& input, const SegmentParams& sp, const char* command, TriMesh& surf,
                       Segmentation& seg, std::vector<StageStats>& stages) {
  StageStats read("read");
  const double t0 = now_seconds();
  Status s = load_surface(input, surf, SurfaceCheckParams{}, nullptr, &read);
  if (!s) return s;
  read.seconds = seconds_since(t0);
  read.add("faces", static_cast<double>(surf.F.rows()));
  stages.push_back(read);
  std::fprintf(stderr, "hexmag %s: segmenting %s...\n", command, input.c_str());
  StageStats seg_stats("segment");
  if (!(s = segment_surface(surf, sp, seg, &seg_stats))) return Status::error(input + ": " + s.message());
  stages.push_back(seg_stats);
  return {};
}

Status read_and_segment(const std::string& input, const Args& args, const SegmentParams& sp, const char* command,
                        TriMesh& surf, Segmentation& seg, std::vector<StageStats>& stages) {
  const Status s = read_and_remesh(input, sp, command, surf, seg, stages);
  if (!s) return s;
  return select_rois(args.str("roi"), args.all("scale"), sp, seg);
}

std::string format_roi_table(const VolumeMagnification& vm) {
  std::string out = "  ROI  factor asked    factor used     volume before  volume after  ratio  magnified with\n";
  for (const auto& r : vm.rois) {
    std::string with;
    for (int id : r.together) with += (with.empty() ? "" : ",") + std::to_string(id);
    char buf[256];
    std::snprintf(buf, sizeof buf, "  %3d  %-14s  %-14s  %-13.5g  %-12.5g  %-5.3g  %s\n", r.id, scale_text(r.scale_asked).c_str(),
                  scale_text(r.scale_used).c_str(), r.volume_before, r.volume_after,
                  r.volume_before > 0 ? r.volume_after / r.volume_before : 0.0, with.empty() ? "-" : with.c_str());
    out += buf;
  }
  return out;
}

nlohmann::json rois_json(const VolumeMagnification& vm) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& r : vm.rois)
    a.push_back({{"id", r.id},
                 {"scale_asked", r.scale_asked},
                 {"scale_used", r.scale_used},
                 {"together", r.together},
                 {"volume_before", r.volume_before},
                 {"volume_after", r.volume_after},
                 {"box", {{"centre", {r.box.centre.x(), r.box.centre.y(), r.box.centre.z()}},
                          {"normal", {r.box.axes(0, 2), r.box.axes(1, 2), r.box.axes(2, 2)}},
                          {"extent", {r.box.extent.x(), r.box.extent.y(), r.box.extent.z()}},
                          {"neighbor", r.box.neighbor}}}});
  return a;
}

MeshData tet_map_data(const VolumeMagnification& vm) {
  MeshData d;
  const Eigen::Index nt = vm.original.T.rows(), nv = vm.original.V.rows();
  const Eigen::VectorXd v0 = tet_volumes(vm.original), v1 = tet_volumes(vm.deformed);
  DataArray roi{"roi", 1, std::vector<double>(nt, -1.0), true}, ratio{"volume_ratio", 1, {}, false};
  ratio.values.resize(nt);
  for (Eigen::Index t = 0; t < nt; ++t) {
    const Eigen::Vector3d c = tet_centroid(vm.original, t);
    for (const auto& r : vm.rois)
      if (box_distance(r.box, c) == 0) roi.values[t] = r.id;
    ratio.values[t] = v1[t] / v0[t];
  }
  DataArray disp{"displacement", 3, {}, false};
  disp.values.resize(3 * nv);
  for (Eigen::Index i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) disp.values[3 * i + k] = vm.deformed.V(i, k) - vm.original.V(i, k);
  d.cell_data = {roi, ratio};
  d.point_data = {disp};
  return d;
}

}  // namespace hexmag::cli
