#include "hexmag/fem/boundary.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <map>

#include "hexmag/fem/hex8.h"
#include "hexmag/hex_topology.h"

namespace hexmag::fem {

std::vector<int> nodes_on_plane(const HexMesh& mesh, int axis, double value, double tol) {
  std::vector<int> n;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    if (std::abs(mesh.V(v, axis) - value) <= tol) n.push_back(static_cast<int>(v));
  return n;
}

std::vector<int> nodes_in_box(const HexMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::vector<int> n;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    const Eigen::Vector3d p = mesh.V.row(v);
    if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) n.push_back(static_cast<int>(v));
  }
  return n;
}

std::vector<std::array<int, 4>> boundary_faces(const HexMesh& mesh) {
  const HexTopology t = hex_topology(mesh);
  std::vector<std::array<int, 4>> f;
  for (int q : t.boundary_faces) f.push_back(t.faces[q]);
  return f;
}

std::vector<std::array<int, 4>> boundary_faces_on_plane(const HexMesh& mesh, int axis, double value, double tol) {
  std::vector<std::array<int, 4>> out;
  for (const auto& f : boundary_faces(mesh))
    if (std::all_of(f.begin(), f.end(), [&](int v) { return std::abs(mesh.V(v, axis) - value) <= tol; }))
      out.push_back(f);
  return out;
}

void Dirichlet::fix(const std::vector<int>& nodes, int mask, double value) {
  for (int v : nodes)
    for (int i = 0; i < 3; ++i)
      if (mask & (1 << i)) {
        dofs.push_back(3 * v + i);
        values.push_back(value);
      }
}

namespace {

// Bilinear face map: x(s, t) with s, t in [-1, 1]; returns the point and the area element.
template <class F>
void integrate_face(const HexMesh& mesh, const std::array<int, 4>& f, int quadrature, F&& body) {
  const GaussRule g = gauss_legendre(quadrature);
  Eigen::Matrix<double, 4, 3> X;
  for (int k = 0; k < 4; ++k) X.row(k) = mesh.V.row(f[k]);
  for (size_t i = 0; i < g.points.size(); ++i)
    for (size_t j = 0; j < g.points.size(); ++j) {
      const double s = g.points[i], t = g.points[j];
      Eigen::Vector4d N(0.25 * (1 - s) * (1 - t), 0.25 * (1 + s) * (1 - t), 0.25 * (1 + s) * (1 + t),
                        0.25 * (1 - s) * (1 + t));
      Eigen::Vector4d Ns(-0.25 * (1 - t), 0.25 * (1 - t), 0.25 * (1 + t), -0.25 * (1 + t));
      Eigen::Vector4d Nt(-0.25 * (1 - s), -0.25 * (1 + s), 0.25 * (1 + s), 0.25 * (1 - s));
      const Eigen::Vector3d xs = X.transpose() * Ns, xt = X.transpose() * Nt;
      body(N, g.weights[i] * g.weights[j] * xs.cross(xt).norm());
    }
}

}  // namespace

double faces_area(const HexMesh& mesh, const std::vector<std::array<int, 4>>& faces) {
  double a = 0;
  for (const auto& f : faces) integrate_face(mesh, f, 2, [&](const Eigen::Vector4d&, double w) { a += w; });
  return a;
}

void add_traction(const HexMesh& mesh, const std::vector<std::array<int, 4>>& faces,
                  const Eigen::Vector3d& t, int quadrature, Eigen::VectorXd& f) {
  for (const auto& q : faces)
    integrate_face(mesh, q, quadrature, [&](const Eigen::Vector4d& N, double w) {
      for (int k = 0; k < 4; ++k) f.segment<3>(3 * q[k]) += N[k] * w * t;
    });
}

void add_body_force(const HexMesh& mesh, const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& b,
                    int quadrature, Eigen::VectorXd& f) {
  const Hex8Quadrature quad = hex8_quadrature(quadrature);
  Corners X;
  for (Eigen::Index h = 0; h < mesh.H.rows(); ++h) {
    for (int k = 0; k < 8; ++k) X.row(k) = mesh.V.row(mesh.H(h, k));
    for (size_t p = 0; p < quad.weights.size(); ++p) {
      const double det = (X.transpose() * quad.dN[p]).determinant();
      const Eigen::Vector3d x = X.transpose() * quad.N[p];
      const Eigen::Vector3d bx = b(x);
      for (int a = 0; a < 8; ++a) f.segment<3>(3 * mesh.H(h, a)) += quad.weights[p] * det * quad.N[p][a] * bx;
    }
  }
}

}  // namespace hexmag::fem
