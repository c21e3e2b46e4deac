#include "hexmag/shapes.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <map>
#include <vector>

namespace hexmag {
namespace {

TriMesh to_trimesh(const std::vector<Eigen::Vector3d>& V, const std::vector<Eigen::Vector3i>& F) {
  TriMesh m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (size_t i = 0; i < V.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F[i].transpose();
  return m;
}

// Surface of revolution about z from a profile (rho_i, z_i), i = 0..n-1, with rho_0 = rho_{n-1}
// = 0 (the poles), `segments` around.  Profile runs from the top pole to the bottom pole, which
// makes the faces outward.
TriMesh revolve(const std::vector<double>& rho, const std::vector<double>& z, int segments) {
  const int n = static_cast<int>(rho.size());
  const double pi = std::acos(-1.0);
  std::vector<Eigen::Vector3d> V;
  std::vector<Eigen::Vector3i> F;
  V.emplace_back(0, 0, z[0]);  // top pole
  std::vector<int> ring_start(n, 0);
  for (int i = 1; i + 1 < n; ++i) {
    ring_start[i] = static_cast<int>(V.size());
    for (int k = 0; k < segments; ++k) {
      const double a = 2 * pi * k / segments;
      V.emplace_back(rho[i] * std::cos(a), rho[i] * std::sin(a), z[i]);
    }
  }
  const int bottom = static_cast<int>(V.size());
  V.emplace_back(0, 0, z[n - 1]);
  auto at = [&](int i, int k) { return ring_start[i] + (k % segments); };
  for (int k = 0; k < segments; ++k) F.emplace_back(0, at(1, k), at(1, k + 1));
  for (int i = 1; i + 2 < n; ++i)
    for (int k = 0; k < segments; ++k) {
      F.emplace_back(at(i, k), at(i + 1, k), at(i + 1, k + 1));
      F.emplace_back(at(i, k), at(i + 1, k + 1), at(i, k + 1));
    }
  for (int k = 0; k < segments; ++k) F.emplace_back(bottom, at(n - 2, k + 1), at(n - 2, k));
  return to_trimesh(V, F);
}

// A prism over a planar region that is swept by rays from a centre: ray i runs from inner[i]
// (all equal: the centre itself, a fan) to outer[i], both listed with the angle about the centre
// increasing.  `closed`: the rays go all the way round; otherwise the first and last rays are
// straight walls (a sector).  Each ray is cut into `rings` pieces, the height [z0, z1] into
// `layers`.  Outward triangles.
TriMesh swept_prism(const std::vector<Eigen::Vector2d>& inner, const std::vector<Eigen::Vector2d>& outer, bool closed,
                    double z0, double z1, int rings, int layers) {
  const int n = static_cast<int>(outer.size());
  const bool fan = (inner.front() - inner.back()).norm() == 0 && (inner.front() - inner[n / 2]).norm() == 0;
  std::map<std::array<int, 3>, int> id;  // (ray, ring, layer) -> vertex
  std::vector<Eigen::Vector3d> V;
  std::vector<Eigen::Vector3i> F;
  auto vertex = [&](int i, int r, int k) {
    i = closed ? i % n : i;
    if (fan && r == 0) i = 0;
    auto [it, fresh] = id.emplace(std::array<int, 3>{i, r, k}, static_cast<int>(V.size()));
    if (fresh) {
      const Eigen::Vector2d p = inner[i] + (outer[i] - inner[i]) * (static_cast<double>(r) / rings);
      V.emplace_back(p.x(), p.y(), z0 + (z1 - z0) * k / layers);
    }
    return it->second;
  };
  auto quad = [&](int a, int b, int c, int d) {  // a b c d counter-clockwise seen from outside
    if (a != b && a != c && b != c) F.emplace_back(a, b, c);
    if (a != c && a != d && c != d) F.emplace_back(a, c, d);
  };
  const int cells = closed ? n : n - 1;
  for (int i = 0; i < cells; ++i)
    for (int r = 0; r < rings; ++r) {
      quad(vertex(i, r, layers), vertex(i, r + 1, layers), vertex(i + 1, r + 1, layers), vertex(i + 1, r, layers));  // top
      quad(vertex(i, r, 0), vertex(i + 1, r, 0), vertex(i + 1, r + 1, 0), vertex(i, r + 1, 0));                  // bottom
    }
  for (int i = 0; i < cells; ++i)
    for (int k = 0; k < layers; ++k) {
      quad(vertex(i, rings, k), vertex(i + 1, rings, k), vertex(i + 1, rings, k + 1), vertex(i, rings, k + 1));  // outer wall
      if (!fan) quad(vertex(i, 0, k), vertex(i, 0, k + 1), vertex(i + 1, 0, k + 1), vertex(i + 1, 0, k));       // inner wall
    }
  if (!closed)
    for (int r = 0; r < rings; ++r)
      for (int k = 0; k < layers; ++k) {
        quad(vertex(0, r, k), vertex(0, r + 1, k), vertex(0, r + 1, k + 1), vertex(0, r, k + 1));
        quad(vertex(n - 1, r, k), vertex(n - 1, r, k + 1), vertex(n - 1, r + 1, k + 1), vertex(n - 1, r + 1, k));
      }
  return to_trimesh(V, F);
}

// Points along a polyline, every segment cut into pieces of at most `spacing`; the corners are
// kept.  closed: the last corner joins the first (not repeated).
std::vector<Eigen::Vector2d> sample_polyline(const std::vector<Eigen::Vector2d>& corners, bool closed, double spacing) {
  std::vector<Eigen::Vector2d> out;
  const size_t n = corners.size(), segs = closed ? n : n - 1;
  for (size_t s = 0; s < segs; ++s) {
    const Eigen::Vector2d a = corners[s], b = corners[(s + 1) % n];
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int k = 0; k < pieces; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / pieces));
  }
  if (!closed) out.push_back(corners.back());
  return out;
}

int pieces(double length, double spacing) { return std::max(1, static_cast<int>(std::ceil(length / spacing))); }

}  // namespace

TriMesh sphere_with_cylinder(double R, double r, double L, int segments) {
  segments = std::max(segments, 8);
  const double pi = std::acos(-1.0);
  const double h = 2 * pi * r / segments;  // spacing along the cylinder and its cap
  const double z0 = std::sqrt(R * R - r * r), top = z0 + L;
  std::vector<double> rho, z;
  // cap: concentric rings from the axis out to r
  const int cap = std::max(1, static_cast<int>(std::ceil(r / h)));
  for (int i = 0; i <= cap; ++i) {
    rho.push_back(r * i / cap);
    z.push_back(top);
  }
  const int along = std::max(2, static_cast<int>(std::ceil(L / h)));
  for (int i = 1; i <= along; ++i) {
    rho.push_back(r);
    z.push_back(top - L * i / along);
  }
  // the sphere from the junction (polar angle asin(r/R)) to the south pole
  const double t0 = std::asin(r / R);
  const int lat = std::max(4, static_cast<int>(std::ceil((pi - t0) * R / (2 * pi * R / segments))));
  for (int i = 1; i <= lat; ++i) {
    const double t = t0 + (pi - t0) * i / lat;
    rho.push_back(i == lat ? 0.0 : R * std::sin(t));
    z.push_back(R * std::cos(t));
  }
  return revolve(rho, z, segments);
}

TriMesh uv_sphere(double R, int segments) {
  segments = std::max(segments, 8);
  const double pi = std::acos(-1.0);
  const int rings = segments / 2;
  std::vector<double> rho, z;
  for (int i = 0; i <= rings; ++i) {
    const double t = pi * i / rings;
    rho.push_back(i == 0 || i == rings ? 0.0 : R * std::sin(t));
    z.push_back(R * std::cos(t));
  }
  return revolve(rho, z, segments);
}

TriMesh plate_with_hole_quarter(double W, double a, double t, double spacing) {
  const std::vector<Eigen::Vector2d> outer =
      sample_polyline({Eigen::Vector2d(W, 0), Eigen::Vector2d(W, W), Eigen::Vector2d(0, W)}, false, spacing);
  std::vector<Eigen::Vector2d> inner;
  for (const auto& p : outer) inner.push_back(a * p.normalized());
  return swept_prism(inner, outer, false, 0, t, pieces(W - a, spacing), pieces(t, spacing));
}

TriMesh l_bracket(double arm, double width, double t, double spacing) {
  // star-shaped about the centre of the corner square [0, width]^2
  const std::vector<Eigen::Vector2d> outer = sample_polyline(
      {Eigen::Vector2d(0, 0), Eigen::Vector2d(arm, 0), Eigen::Vector2d(arm, width), Eigen::Vector2d(width, width),
       Eigen::Vector2d(width, arm), Eigen::Vector2d(0, arm)},
      true, spacing);
  const std::vector<Eigen::Vector2d> inner(outer.size(), Eigen::Vector2d(width / 2, width / 2));
  return swept_prism(inner, outer, true, 0, t, pieces(arm, spacing), pieces(t, spacing));
}

TriMesh notched_beam(double L, double H, double T, double d, double w, double spacing) {
  // star-shaped about a point low under the notch
  const std::vector<Eigen::Vector2d> outer = sample_polyline(
      {Eigen::Vector2d(L / 2, 0), Eigen::Vector2d(L, 0), Eigen::Vector2d(L, H), Eigen::Vector2d(L / 2 + w, H),
       Eigen::Vector2d(L / 2, H - d), Eigen::Vector2d(L / 2 - w, H), Eigen::Vector2d(0, H), Eigen::Vector2d(0, 0)},
      true, spacing);
  const std::vector<Eigen::Vector2d> inner(outer.size(), Eigen::Vector2d(L / 2, 0.1 * (H - d)));
  return swept_prism(inner, outer, true, 0, T, pieces(L / 2, spacing), pieces(T, spacing));
}

std::map<std::string, double> shape_defaults(const std::string& name) {
  if (name == "plate_with_hole") return {{"W", 5}, {"a", 1}, {"t", 0.5}, {"spacing", 0.1}};
  if (name == "l_bracket") return {{"arm", 2}, {"width", 1}, {"t", 0.5}, {"spacing", 0.05}};
  if (name == "notched_beam") return {{"L", 10}, {"H", 1}, {"T", 1}, {"d", 0.3}, {"w", 0.1}, {"spacing", 0.1}};
  if (name == "sphere_with_cylinder") return {{"R", 1}, {"r", 0.3}, {"L", 1}, {"segments", 64}};
  return {};
}

Status make_shape(const std::string& name, const std::map<std::string, double>& given, TriMesh& out) {
  std::map<std::string, double> p = shape_defaults(name);
  if (p.empty())
    return Status::error("unknown shape '" + name + "' (plate_with_hole, l_bracket, notched_beam, sphere_with_cylinder)");
  for (const auto& [k, v] : given) {
    if (!p.count(k)) return Status::error("shape " + name + ": unknown parameter '" + k + "'");
    if (!std::isfinite(v) || v <= 0) return Status::error("shape " + name + ": parameter " + k + " must be positive");
    p[k] = v;
  }
  auto bad = [&](const std::string& why) { return Status::error("shape " + name + ": " + why); };
  // at most about 4 million triangles
  auto fine = [&](double extent, double spacing) { return extent / spacing <= 2000; };
  if (name == "plate_with_hole") {
    if (p["a"] >= p["W"]) return bad("the hole radius a must be smaller than the half-width W");
    if (!fine(p["W"], p["spacing"]) || !fine(p["t"], p["spacing"])) return bad("spacing too small");
    out = plate_with_hole_quarter(p["W"], p["a"], p["t"], p["spacing"]);
  } else if (name == "l_bracket") {
    if (p["width"] >= p["arm"]) return bad("the arm width must be smaller than the arm length");
    if (!fine(p["arm"], p["spacing"]) || !fine(p["t"], p["spacing"])) return bad("spacing too small");
    out = l_bracket(p["arm"], p["width"], p["t"], p["spacing"]);
  } else if (name == "notched_beam") {
    if (p["d"] >= 0.9 * p["H"] || 2 * p["w"] >= p["L"]) return bad("the notch must be shallower than 0.9 H and narrower than L");
    if (!fine(p["L"], p["spacing"]) || !fine(p["T"], p["spacing"])) return bad("spacing too small");
    out = notched_beam(p["L"], p["H"], p["T"], p["d"], p["w"], p["spacing"]);
  } else {
    if (p["r"] >= p["R"]) return bad("the cylinder radius r must be smaller than R");
    if (p["segments"] > 4000) return bad("too many segments");
    out = sphere_with_cylinder(p["R"], p["r"], p["L"], static_cast<int>(p["segments"]));
  }
  return {};
}

}  // namespace hexmag
