#include "hexmag/shapes.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace hexmag {
namespace {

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
  TriMesh m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (size_t i = 0; i < V.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F[i].transpose();
  return m;
}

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

}  // namespace hexmag
