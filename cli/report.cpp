#include "report.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

namespace hexmag::cli {

nlohmann::json to_json(const QualityReport& r) {
  nlohmann::json j;
  j["hex_count"] = r.hex_count;
  j["vertex_count"] = r.vertex_count;
  j["min_scaled_jacobian"] = r.min_scaled_jacobian;
  j["avg_scaled_jacobian"] = r.avg_scaled_jacobian;
  j["inverted_count"] = r.inverted_count;
  j["worst_hex"] = r.worst_hex;
  j["worst_hex_at"] = {r.worst_hex_at[0], r.worst_hex_at[1], r.worst_hex_at[2]};
  j["scaled_jacobian_histogram"] = r.sj_histogram;
  j["singular_edges_interior"] = r.singular_edges_interior;
  j["singular_edges_boundary"] = r.singular_edges_boundary;
  nlohmann::json iv = nlohmann::json::object(), bv = nlohmann::json::object();
  for (auto [v, n] : r.interior_valence) iv[std::to_string(v)] = n;
  for (auto [v, n] : r.boundary_valence) bv[std::to_string(v)] = n;
  j["singular_valence_interior"] = iv;
  j["singular_valence_boundary"] = bv;
  j["singular_curves"] = r.singular_curves;
  j["base_complex_components"] = r.base_complex_components;
  j["nonmanifold_faces"] = r.nonmanifold_faces;
  j["volume"] = r.volume;
  j["boundary_genus"] = r.boundary_genus;
  j["edge_length"] = {{"min", r.edge_min}, {"avg", r.edge_avg}, {"max", r.edge_max}};
  j["bbox_diag"] = r.bbox_diag;
  if (r.has_hausdorff) {
    j["hausdorff_permille"] = r.hausdorff_permille;
    j["hausdorff_mesh_to_ref_permille"] = r.hausdorff_mesh_to_ref;
    j["hausdorff_ref_to_mesh_permille"] = r.hausdorff_ref_to_mesh;
    j["hausdorff_mesh_to_ref_at"] = {r.hausdorff_mesh_to_ref_at[0], r.hausdorff_mesh_to_ref_at[1], r.hausdorff_mesh_to_ref_at[2]};
    j["hausdorff_ref_to_mesh_at"] = {r.hausdorff_ref_to_mesh_at[0], r.hausdorff_ref_to_mesh_at[1], r.hausdorff_ref_to_mesh_at[2]};
    j["hexes_off_surface"] = r.hexes_off_surface;
    j["reference_volume"] = r.reference_volume;
    j["volume_ratio"] = r.volume_ratio;
    j["reference_genus"] = r.reference_genus;
  }
  return j;
}

nlohmann::json to_json(const SurfaceReport& r) {
  return {{"vertices", r.vertices},
          {"faces", r.faces},
          {"unreferenced_vertices", r.unreferenced_vertices},
          {"nonfinite_vertices", r.nonfinite_vertices},
          {"degenerate_faces", r.degenerate_faces},
          {"border_edges", r.border_edges},
          {"nonmanifold_edges", r.nonmanifold_edges},
          {"nonmanifold_vertices", r.nonmanifold_vertices},
          {"components", r.components},
          {"self_intersecting_pairs", r.self_intersecting_pairs},
          {"flipped_faces", r.flipped_faces},
          {"genus", r.genus},
          {"area", r.area},
          {"volume", r.volume},
          {"bbox_diag", r.bbox_diag}};
}

nlohmann::json to_json(const std::vector<StageStats>& stages) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& s : stages) {
    nlohmann::json j{{"name", s.name}, {"seconds", s.seconds}};
    nlohmann::json f = nlohmann::json::object();
    for (const auto& [k, v] : s.figures) f[k] = v;
    j["sizes"] = f;
    j["warnings"] = s.warnings;
    a.push_back(j);
  }
  return a;
}

Status write_json(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  if (!out) return Status::error(path + ": cannot open for writing");
  out << j.dump(2) << "\n";
  out.close();
  if (!out) return Status::error(path + ": write error");
  return {};
}

std::string format_stage_table(const std::vector<StageStats>& stages) {
  // the name column as wide as the longest name ("optimize magnified (refined 1)")
  size_t width = 16;
  for (const auto& s : stages) width = std::max(width, s.name.size());
  std::string out = "  " + std::string("stage") + std::string(width - 5, ' ') + "  seconds  figures\n";
  for (const auto& s : stages) {
    // The name and the time in a fixed buffer; the figures, which may run long (the polycube's
    // over 500 characters), are appended as they come.
    char head[160];
    std::snprintf(head, sizeof head, "  %-*s %8.3f ", static_cast<int>(std::min<size_t>(width, 120)), s.name.c_str(), s.seconds);
    out += head;
    bool first = true;
    for (const auto& [k, v] : s.figures) {
      char b[48];
      std::snprintf(b, sizeof b, " %.6g", v);
      out += (first ? " " : ", ") + k + b;
      first = false;
    }
    out += "\n";
  }
  for (const auto& s : stages)
    for (const auto& w : s.warnings) out += "  warning: " + w + "\n";
  return out;
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double seconds_since(double t0) { return now_seconds() - t0; }

}  // namespace hexmag::cli
