#include "fem_setup.h"

#include <Eigen/Geometry>
#include <cmath>

#include "hexmag/hex_topology.h"
#include "hexmag/io.h"
#include "report.h"

namespace hexmag::cli {

Status load_fem_mesh(const std::string& path, HexMesh& mesh, StageStats& stats) {
  const double t0 = now_seconds();
  Status s = read_hex_mesh(path, mesh, nullptr, &stats);
  if (!s) return s;
  if (const long long removed = remove_unreferenced_vertices(mesh); removed > 0)
    stats.warn(path + ": removed " + std::to_string(removed) + " nodes that belong to no hexahedron");
  long long flipped = 0;
  s = fem::orient_cells(mesh, &flipped);
  if (!s) return Status::error(path + ": " + s.message());
  if (flipped > 0)
    stats.warn(path + ": " + std::to_string(flipped) + " cells listed with the opposite handedness were reoriented");
  stats.add("hexes", static_cast<double>(mesh.H.rows()));
  stats.add("nodes", static_cast<double>(mesh.V.rows()));
  stats.seconds = seconds_since(t0);
  return {};
}

void declare_material_options(Args& args) {
  args.option("E", "VALUE", "Young's modulus", "1")
      .option("nu", "VALUE", "Poisson's ratio, in (-1, 0.5)", "0.3")
      .option("rho", "VALUE", "mass density", "1")
      .option("quad", "N", "Gauss points per direction (N^3 per hex)", "10");
}

fem::Material material_from(const Args& args) {
  fem::Material m;
  m.E = args.number("E", 1e-300, 1e300);
  m.nu = args.number("nu", -0.999999, 0.499999);
  m.rho = args.number("rho", 1e-300, 1e300);
  return m;
}

double plane_tolerance(const HexMesh& mesh) {
  return 1e-6 * (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
}

std::pair<int, double> parse_plane(const std::string& spec) {
  const size_t eq = spec.find('=');
  if (eq != 1 || (spec[0] != 'x' && spec[0] != 'y' && spec[0] != 'z'))
    throw UsageError("plane '" + spec + "': expected AXIS=VALUE, e.g. x=0");
  char* end = nullptr;
  const double v = std::strtod(spec.c_str() + 2, &end);
  if (end == spec.c_str() + 2 || *end != '\0' || !std::isfinite(v))
    throw UsageError("plane '" + spec + "': the value is not a number");
  return {spec[0] - 'x', v};
}

namespace {

Status vec3(const nlohmann::json& j, const char* key, const std::string& where, Eigen::Vector3d& out) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3)
    return Status::error(where + ": '" + key + "' must be an array of 3 numbers");
  for (int i = 0; i < 3; ++i) {
    if (!j[key][i].is_number()) return Status::error(where + ": '" + key + "' must be an array of 3 numbers");
    out[i] = j[key][i].get<double>();
    if (!std::isfinite(out[i])) return Status::error(where + ": '" + key + "' is not finite");
  }
  return {};
}

// Nodes (and boundary faces) selected by {"plane": {"axis": "x", "value": 0}},
// {"box": {"min": [..], "max": [..]}} or {"facing": {"normal": [..], "max_angle_deg": 10}}.
Status select(const nlohmann::json& j, const HexMesh& mesh, const std::string& where,
              std::vector<int>& nodes, std::vector<std::array<int, 4>>* faces) {
  const double tol = plane_tolerance(mesh);
  if (j.contains("plane")) {
    const auto& p = j["plane"];
    if (!p.contains("axis") || !p["axis"].is_string() || !p.contains("value") || !p["value"].is_number())
      return Status::error(where + ": 'plane' needs 'axis' (x, y or z) and 'value'");
    const std::string a = p["axis"];
    if (a != "x" && a != "y" && a != "z") return Status::error(where + ": axis must be x, y or z");
    const int axis = a[0] - 'x';
    const double value = p["value"];
    nodes = fem::nodes_on_plane(mesh, axis, value, tol);
    if (faces) *faces = fem::boundary_faces_on_plane(mesh, axis, value, tol);
  } else if (j.contains("box")) {
    Eigen::Vector3d lo, hi;
    Status s = vec3(j["box"], "min", where + " box", lo);
    if (!s) return s;
    s = vec3(j["box"], "max", where + " box", hi);
    if (!s) return s;
    nodes = fem::nodes_in_box(mesh, lo.array() - tol, hi.array() + tol);
    if (faces) {
      faces->clear();
      for (const auto& f : fem::boundary_faces(mesh)) {
        bool in = true;
        for (int v : f) in = in && (mesh.V.row(v).transpose().array() >= lo.array() - tol).all() &&
                              (mesh.V.row(v).transpose().array() <= hi.array() + tol).all();
        if (in) faces->push_back(f);
      }
    }
  } else if (j.contains("facing")) {
    // The boundary-face group whose outward normals lie within max_angle_deg of a direction.
    const auto& fj = j["facing"];
    Eigen::Vector3d dir;
    Status s = vec3(fj, "normal", where + " facing", dir);
    if (!s) return s;
    if (dir.norm() == 0) return Status::error(where + ": facing normal is zero");
    dir.normalize();
    const double cos_max = std::cos(fj.value("max_angle_deg", 10.0) * std::acos(-1.0) / 180.0);
    std::vector<std::array<int, 4>> group;
    std::vector<char> mark(mesh.V.rows(), 0);
    for (const auto& f : fem::boundary_faces(mesh)) {
      const Eigen::Vector3d d1 = (mesh.V.row(f[2]) - mesh.V.row(f[0])).transpose();
      const Eigen::Vector3d d2 = (mesh.V.row(f[3]) - mesh.V.row(f[1])).transpose();
      const Eigen::Vector3d n = d1.cross(d2).normalized();
      if (n.dot(dir) < cos_max) continue;
      group.push_back(f);
      for (int v : f) mark[v] = 1;
    }
    nodes.clear();
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
      if (mark[v]) nodes.push_back(static_cast<int>(v));
    if (faces) *faces = group;
  } else {
    return Status::error(where + ": needs a 'plane', a 'box' or a 'facing' group");
  }
  if (nodes.empty()) return Status::error(where + " selects no nodes");
  return {};
}

}  // namespace

Status load_case(const nlohmann::json& j, const HexMesh& mesh, LoadCase& c) {
  if (!j.is_object()) return Status::error("the case must be a JSON object");
  if (j.contains("material")) {
    const auto& m = j["material"];
    c.material.E = m.value("E", c.material.E);
    c.material.nu = m.value("nu", c.material.nu);
    c.material.rho = m.value("rho", c.material.rho);
  }
  Status s = c.material.validate();
  if (!s) return s;
  c.quadrature = j.value("quadrature", c.quadrature);
  if (c.quadrature < 1 || c.quadrature > 64) return Status::error("quadrature must be 1 to 64");
  c.solver = j.value("solver", c.solver);
  if (!j.contains("supports") || !j["supports"].is_array() || j["supports"].empty())
    return Status::error("the case needs a non-empty 'supports' list");
  for (size_t i = 0; i < j["supports"].size(); ++i) {
    const auto& sj = j["supports"][i];
    const std::string where = "support " + std::to_string(i + 1);
    std::vector<int> nodes;
    s = select(sj, mesh, where, nodes, nullptr);
    if (!s) return s;
    const std::string comps = sj.value("components", std::string("xyz"));
    int mask = 0;
    for (char ch : comps) {
      if (ch < 'x' || ch > 'z') return Status::error(where + ": components must be letters of xyz");
      mask |= 1 << (ch - 'x');
    }
    c.supports.fix(nodes, mask, sj.value("value", 0.0));
    c.notes.push_back(where + ": " + std::to_string(nodes.size()) + " nodes, components " + comps);
  }
  c.loads = Eigen::VectorXd::Zero(3 * mesh.V.rows());
  if (!j.contains("loads") || !j["loads"].is_array()) return Status::error("the case needs a 'loads' list");
  for (size_t i = 0; i < j["loads"].size(); ++i) {
    const auto& lj = j["loads"][i];
    const std::string where = "load " + std::to_string(i + 1);
    const std::string type = lj.value("type", std::string());
    if (type == "body") {
      Eigen::Vector3d b;
      s = vec3(lj, "force", where, b);
      if (!s) return s;
      fem::add_body_force(mesh, [&](const Eigen::Vector3d&) { return b; }, std::min(c.quadrature, 4), c.loads);
      c.notes.push_back(where + ": body force");
      continue;
    }
    std::vector<int> nodes;
    std::vector<std::array<int, 4>> faces;
    s = select(lj, mesh, where, nodes, &faces);
    if (!s) return s;
    if (type == "traction") {
      if (faces.empty()) return Status::error(where + " selects no boundary faces");
      Eigen::Vector3d t;
      if (lj.contains("total_force")) {
        s = vec3(lj, "total_force", where, t);
        if (!s) return s;
        t /= fem::faces_area(mesh, faces);
      } else {
        s = vec3(lj, "traction", where, t);
        if (!s) return s;
      }
      fem::add_traction(mesh, faces, t, 2, c.loads);
      c.notes.push_back(where + ": traction on " + std::to_string(faces.size()) + " faces");
    } else if (type == "nodal") {
      Eigen::Vector3d F;
      s = vec3(lj, "total_force", where, F);
      if (!s) return s;
      for (int v : nodes) c.loads.segment<3>(3 * v) += F / static_cast<double>(nodes.size());
      c.notes.push_back(where + ": nodal force on " + std::to_string(nodes.size()) + " nodes");
    } else {
      return Status::error(where + ": type must be traction, nodal or body");
    }
  }
  return {};
}

}  // namespace hexmag::cli
