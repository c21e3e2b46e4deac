#include "hexmag/quality.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "hexmag/aabb.h"
#include "hexmag/hex_topology.h"

namespace hexmag {
namespace {

using Corners = Eigen::Matrix<double, 8, 3>;

// det of the normalized triple, 0 when an edge has (numerically) zero length (Verdict).
double normalized_det(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double la = a.squaredNorm(), lb = b.squaredNorm(), lc = c.squaredNorm();
  if (la <= std::numeric_limits<double>::min() || lb <= std::numeric_limits<double>::min() ||
      lc <= std::numeric_limits<double>::min())
    return 0.0;
  return a.dot(b.cross(c)) / std::sqrt(la * lb * lc);
}

int find_root(std::vector<int>& p, int x) {
  while (p[x] != x) x = p[x] = p[p[x]];
  return x;
}

// Volume of a trilinear hexahedron: det J integrated with the 2x2x2 Gauss rule (exact, since
// det J has degree 2 in each reference coordinate).
double trilinear_volume(const Corners& X) {
  static const double g = 1.0 / std::sqrt(3.0);
  static const int sx[8] = {-1, 1, 1, -1, -1, 1, 1, -1}, sy[8] = {-1, -1, 1, 1, -1, -1, 1, 1},
                   sz[8] = {-1, -1, -1, -1, 1, 1, 1, 1};
  double vol = 0;
  for (int q = 0; q < 8; ++q) {
    const double x = g * sx[q], y = g * sy[q], z = g * sz[q];
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d d(sx[k] * (1 + sy[k] * y) * (1 + sz[k] * z),
                              sy[k] * (1 + sx[k] * x) * (1 + sz[k] * z),
                              sz[k] * (1 + sx[k] * x) * (1 + sy[k] * y));
      J += X.row(k).transpose() * d.transpose() / 8.0;
    }
    vol += J.determinant();  // weights 1, reference cube [-1,1]^3
  }
  return vol;
}

// Separatrix sheets and the base complex (Gao et al. 2015; the paper's #Com): every interior
// face at a singular edge starts a sheet, which continues across regular interior edges to the
// face opposite it; the components are the hex groups connected through faces on no sheet.
long long base_complex_components(const HexMesh& mesh, const HexTopology& t,
                                  const std::vector<char>& singular) {
  const int nq = static_cast<int>(t.faces.size());
  const int nh = static_cast<int>(mesh.H.rows());
  std::vector<char> sheet(nq, 0);
  std::vector<int> queue;
  // Two faces of hex h at unique edge e: its local edge's faces.
  auto local_edge = [&](int h, int e) {
    for (int k = 0; k < 12; ++k)
      if (t.hex_edges[h][k] == e) return k;
    return -1;
  };
  auto other_face_in_hex = [&](int h, int e, int q) {
    const int k = local_edge(h, e);
    const int a = t.hex_faces[h][kHexEdgeFaces[k][0]], b = t.hex_faces[h][kHexEdgeFaces[k][1]];
    return a == q ? b : a;
  };
  for (int h = 0; h < nh; ++h)
    for (int k = 0; k < 12; ++k) {
      const int e = t.hex_edges[h][k];
      if (!singular[e]) continue;
      for (int s = 0; s < 2; ++s) {
        const int q = t.hex_faces[h][kHexEdgeFaces[k][s]];
        if (t.face_hex[q][1] >= 0 && !sheet[q]) {
          sheet[q] = 1;
          queue.push_back(q);
        }
      }
    }
  while (!queue.empty()) {
    const int q = queue.back();
    queue.pop_back();
    for (int e : hex_face_edges(t, q)) {
      if (singular[e] || t.edge_on_boundary[e] || t.edge_valence[e] != 4) continue;
      // Around a regular interior edge: q -> (hex a) -> g -> (hex across g) -> opposite face.
      const int a = t.face_hex[q][0];
      const int g = other_face_in_hex(a, e, q);
      const int b = t.face_hex[g][0] == a ? t.face_hex[g][1] : t.face_hex[g][0];
      if (b < 0) continue;
      const int opp = other_face_in_hex(b, e, g);
      if (!sheet[opp]) {
        sheet[opp] = 1;
        queue.push_back(opp);
      }
    }
  }
  std::vector<int> parent(nh);
  std::iota(parent.begin(), parent.end(), 0);
  for (int q = 0; q < nq; ++q)
    if (!sheet[q] && t.face_hex[q][1] >= 0)
      parent[find_root(parent, t.face_hex[q][0])] = find_root(parent, t.face_hex[q][1]);
  long long n = 0;
  for (int h = 0; h < nh; ++h) n += find_root(parent, h) == h;
  return n;
}

// Singular curves: chains of singular edges, continued through a vertex only where exactly two
// singular edges meet there and both have the same valence and lie both inside or both on the
// boundary.  Closed loops count once.
long long singular_curves(const HexTopology& t, const std::vector<char>& singular, int nv) {
  std::vector<std::vector<int>> at(nv);
  std::vector<int> ids;
  for (int e = 0; e < static_cast<int>(t.edges.size()); ++e)
    if (singular[e]) {
      at[t.edges[e][0]].push_back(e);
      at[t.edges[e][1]].push_back(e);
      ids.push_back(e);
    }
  std::vector<int> parent(t.edges.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (int v = 0; v < nv; ++v) {
    if (at[v].size() != 2) continue;
    const int a = at[v][0], b = at[v][1];
    if (t.edge_valence[a] == t.edge_valence[b] && t.edge_on_boundary[a] == t.edge_on_boundary[b])
      parent[find_root(parent, a)] = find_root(parent, b);
  }
  long long n = 0;
  for (int e : ids) n += find_root(parent, e) == e;
  return n;
}

void sample_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                     double spacing, std::vector<Eigen::Vector3d>& out) {
  const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  const int n = std::clamp(static_cast<int>(std::ceil(longest / spacing)), 1, 64);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double u = static_cast<double>(i) / n, v = static_cast<double>(j) / n;
      out.push_back(a + u * (b - a) + v * (c - a));
    }
}

// Largest distance from the samples of `from` to `to`, and the sample where it is attained.
double one_sided(const TriMesh& from, const TriangleTree& to, double spacing, Eigen::Vector3d* at,
                 std::vector<double>* per_triangle = nullptr) {
  // each triangle's farthest sample in parallel (the first of equals), then the farthest of
  // those in triangle order: the point the serial scan over the samples would keep
  const Eigen::Index nf = from.F.rows();
  std::vector<double> far(static_cast<size_t>(nf), 0);
  std::vector<Eigen::Vector3d> far_at(static_cast<size_t>(nf));
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, nf, 256), [&](const tbb::blocked_range<Eigen::Index>& r) {
    std::vector<Eigen::Vector3d> pts;
    for (Eigen::Index f = r.begin(); f < r.end(); ++f) {
      pts.clear();
      sample_triangle(from.V.row(from.F(f, 0)), from.V.row(from.F(f, 1)), from.V.row(from.F(f, 2)), spacing, pts);
      for (const auto& p : pts) {
        const double d = to.squared_distance(p);
        if (d > far[f]) {
          far[f] = d;
          far_at[f] = p;
        }
      }
    }
  });
  double worst = 0;
  Eigen::Vector3d where = from.V.rows() ? Eigen::Vector3d(from.V.row(0).transpose()) : Eigen::Vector3d::Zero();
  for (Eigen::Index f = 0; f < nf; ++f)
    if (far[f] > worst) {
      worst = far[f];
      where = far_at[f];
    }
  if (at) *at = where;
  if (per_triangle) {
    per_triangle->resize(far.size());
    for (size_t f = 0; f < far.size(); ++f) (*per_triangle)[f] = std::sqrt(far[f]);
  }
  return std::sqrt(worst);
}

}  // namespace

Corners hex_points(const HexMesh& m, Eigen::Index h) {
  Corners X;
  for (int k = 0; k < 8; ++k) X.row(k) = m.V.row(m.H(h, k));
  return X;
}

double hex_scaled_jacobian(const Corners& X) { return hex_scaled_jacobian_of(X, 0x1ff); }

unsigned hex_determinants_moved_by(int k) {
  const auto& n = kHexCornerNeighbors[k];  // a hex's edges join neighbours both ways
  return 1u << k | 1u << n[0] | 1u << n[1] | 1u << n[2] | 1u << 8;
}

double hex_scaled_jacobian_of(const Corners& X, unsigned which) {
  double sj = std::numeric_limits<double>::max();
  for (int c = 0; c < 8; ++c) {
    if (!(which >> c & 1u)) continue;
    const auto& n = kHexCornerNeighbors[c];
    const Eigen::Vector3d o = X.row(c);
    sj = std::min(sj, normalized_det(X.row(n[0]).transpose() - o, X.row(n[1]).transpose() - o,
                                     X.row(n[2]).transpose() - o));
  }
  if (!(which >> 8 & 1u)) return sj;
  // Principal axes at the centre (Verdict's calc_hex_efg 1, 2, 3).
  const Eigen::Vector3d ex = (X.row(1) + X.row(2) + X.row(5) + X.row(6) - X.row(0) - X.row(3) -
                              X.row(4) - X.row(7)).transpose();
  const Eigen::Vector3d ey = (X.row(2) + X.row(3) + X.row(6) + X.row(7) - X.row(0) - X.row(1) -
                              X.row(4) - X.row(5)).transpose();
  const Eigen::Vector3d ez = (X.row(4) + X.row(5) + X.row(6) + X.row(7) - X.row(0) - X.row(1) -
                              X.row(2) - X.row(3)).transpose();
  sj = std::min(sj, normalized_det(ex, ey, ez));
  return sj;
}

Eigen::VectorXd scaled_jacobian(const HexMesh& mesh) {
  Eigen::VectorXd sj(mesh.H.rows());
  for (Eigen::Index h = 0; h < mesh.H.rows(); ++h) sj[h] = hex_scaled_jacobian(hex_points(mesh, h));
  return sj;
}

namespace {

// hex_boundary_surface on a topology already built: triangles 4 i .. 4 i + 3 are those of the
// boundary quad t.boundary_faces[i]
TriMesh boundary_triangles(const HexMesh& mesh, const HexTopology& t) {
  const Eigen::Index nv = mesh.V.rows(), nq = static_cast<Eigen::Index>(t.boundary_faces.size());
  TriMesh s;
  s.V.resize(nv + nq, 3);
  s.V.topRows(nv) = mesh.V;
  s.F.resize(4 * nq, 3);
  for (Eigen::Index i = 0; i < nq; ++i) {
    const auto& f = t.faces[t.boundary_faces[i]];
    s.V.row(nv + i) = (mesh.V.row(f[0]) + mesh.V.row(f[1]) + mesh.V.row(f[2]) + mesh.V.row(f[3])) / 4.0;
    for (int k = 0; k < 4; ++k) s.F.row(4 * i + k) << f[k], f[(k + 1) % 4], static_cast<int>(nv + i);
  }
  return s;
}

}  // namespace

TriMesh hex_boundary_surface(const HexMesh& mesh) { return boundary_triangles(mesh, hex_topology(mesh)); }

std::pair<double, double> hausdorff_distance(const TriMesh& a, const TriMesh& b, double spacing,
                                             std::array<Eigen::Vector3d, 2>* where, std::vector<double>* a_far) {
  const TriangleTree ta(a.V, a.F), tb(b.V, b.F);
  std::array<Eigen::Vector3d, 2> at;
  const std::pair<double, double> d{one_sided(a, tb, spacing, &at[0], a_far), one_sided(b, ta, spacing, &at[1])};
  if (where) *where = at;
  return d;
}

Status quality_report(const HexMesh& mesh, const TriMesh* reference, const QualityParams& params,
                      QualityReport& r) {
  r = QualityReport{};
  const int nv = static_cast<int>(mesh.V.rows());
  if (mesh.H.rows() == 0) return Status::error("quality: the mesh has no hexahedra");
  if ((mesh.H.array() < 0).any() || (mesh.H.array() >= nv).any())
    return Status::error("quality: a hexahedron refers to a vertex out of range");
  r.hex_count = mesh.H.rows();
  r.vertex_count = nv;
  r.bbox_diag = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();

  const Eigen::VectorXd sj = scaled_jacobian(mesh);
  Eigen::Index worst = 0;
  r.min_scaled_jacobian = sj.minCoeff(&worst);
  r.worst_hex = worst;
  r.worst_hex_at = hex_points(mesh, worst).colwise().mean().transpose();
  r.avg_scaled_jacobian = sj.mean();
  r.inverted_count = (sj.array() <= 0).count();
  const int bins = std::max(1, params.histogram_bins);
  r.sj_histogram.assign(bins, 0);
  for (Eigen::Index h = 0; h < sj.size(); ++h) {
    const int b = std::clamp(static_cast<int>(std::floor((sj[h] + 1.0) / 2.0 * bins)), 0, bins - 1);
    ++r.sj_histogram[b];
  }
  for (Eigen::Index h = 0; h < mesh.H.rows(); ++h) r.volume += trilinear_volume(hex_points(mesh, h));

  const HexTopology t = hex_topology(mesh);
  r.nonmanifold_faces = static_cast<long long>(t.nonmanifold_faces.size());
  std::vector<char> singular(t.edges.size(), 0);
  double sum = 0;
  r.edge_min = std::numeric_limits<double>::infinity();
  for (size_t e = 0; e < t.edges.size(); ++e) {
    const double len = (mesh.V.row(t.edges[e][0]) - mesh.V.row(t.edges[e][1])).norm();
    r.edge_min = std::min(r.edge_min, len);
    r.edge_max = std::max(r.edge_max, len);
    sum += len;
    const int val = t.edge_valence[e];
    if (t.edge_on_boundary[e] ? val == 2 : val == 4) continue;
    singular[e] = 1;
    if (t.edge_on_boundary[e]) {
      ++r.singular_edges_boundary;
      ++r.boundary_valence[val];
    } else {
      ++r.singular_edges_interior;
      ++r.interior_valence[val];
    }
  }
  r.edge_avg = sum / static_cast<double>(t.edges.size());
  r.singular_curves = singular_curves(t, singular, nv);
  r.base_complex_components = base_complex_components(mesh, t, singular);

  // (splitting each quad round its centre leaves V - E + F as it is)
  const TriMesh boundary = boundary_triangles(mesh, t);
  r.boundary_genus = surface_genus(boundary.F);
  if (reference) {
    if (reference->F.rows() == 0) return Status::error("quality: the reference surface is empty");
    const double diag =
        (reference->V.colwise().maxCoeff() - reference->V.colwise().minCoeff()).norm();
    std::array<Eigen::Vector3d, 2> at;
    std::vector<double> far;
    const auto [m2r, r2m] = hausdorff_distance(boundary, *reference, params.hausdorff_spacing_rel * diag, &at, &far);
    // 4 triangles of each boundary quad, in t.boundary_faces' order
    r.surface_distance = Eigen::VectorXd::Zero(mesh.H.rows());
    for (size_t i = 0; i < t.boundary_faces.size(); ++i) {
      const int hex = t.face_hex[t.boundary_faces[i]][0];
      for (int k = 0; k < 4; ++k)
        r.surface_distance[hex] = std::max(r.surface_distance[hex], 1000.0 * far[4 * i + k] / diag);
    }
    r.hexes_off_surface = (r.surface_distance.array() > 3.0).count();
    r.hausdorff_mesh_to_ref_at = at[0];
    r.hausdorff_ref_to_mesh_at = at[1];
    r.has_hausdorff = true;
    r.hausdorff_mesh_to_ref = 1000.0 * m2r / diag;
    r.hausdorff_ref_to_mesh = 1000.0 * r2m / diag;
    r.hausdorff_permille = std::max(r.hausdorff_mesh_to_ref, r.hausdorff_ref_to_mesh);
    r.reference_volume = std::abs(enclosed_volume(reference->V, reference->F));  // either orientation
    r.volume_ratio = r.reference_volume > 0 ? r.volume / r.reference_volume : 0;
    r.reference_genus = surface_genus(reference->F);
  }
  return {};
}

std::string genus_change(const QualityReport& r) {
  if (r.reference_genus < 0 || r.boundary_genus < 0 || r.boundary_genus == r.reference_genus) return {};
  const long long lost = r.reference_genus - r.boundary_genus, n = std::abs(lost);
  const std::string handles = std::to_string(n) + (n == 1 ? " handle" : " handles");
  return "the hex boundary has genus " + std::to_string(r.boundary_genus) + ", the input " + std::to_string(r.reference_genus) +
         ": " +
         (lost > 0 ? handles + " thinner than the elements closed or cut (ask for more hexes, or magnify them)"
                   : handles + " more, where parts of the input lie closer than an element");
}

std::string format_quality_table(const QualityReport& r) {
  std::string out;
  char buf[256];
  auto line = [&](const char* key, const std::string& val) {
    std::snprintf(buf, sizeof buf, "  %-34s %s\n", key, val.c_str());
    out += buf;
  };
  auto num = [&](double v, const char* fmt = "%.4f") {
    char b[64];
    std::snprintf(b, sizeof b, fmt, v);
    return std::string(b);
  };
  auto valences = [](const std::map<int, long long>& m) {
    std::string s;
    for (auto [v, n] : m) s += (s.empty() ? "" : ", ") + std::string("val ") + std::to_string(v) + ": " + std::to_string(n);
    return s.empty() ? std::string() : " (" + s + ")";
  };
  line("hexahedra", std::to_string(r.hex_count));
  line("vertices", std::to_string(r.vertex_count));
  auto point = [&](const Eigen::Vector3d& x) {
    return "(" + num(x[0], "%.4g") + ", " + num(x[1], "%.4g") + ", " + num(x[2], "%.4g") + ")";
  };
  line("scaled Jacobian min / avg", num(r.min_scaled_jacobian) + " / " + num(r.avg_scaled_jacobian));
  line("  least at hex", std::to_string(r.worst_hex) + ", centre " + point(r.worst_hex_at));
  line("inverted (SJ <= 0)", std::to_string(r.inverted_count));
  std::string hist;
  for (size_t b = 0; b < r.sj_histogram.size(); ++b) hist += (b ? " " : "") + std::to_string(r.sj_histogram[b]);
  line("SJ histogram over [-1, 1]", hist);
  line("singular edges, interior", std::to_string(r.singular_edges_interior) + valences(r.interior_valence));
  line("singular edges, boundary", std::to_string(r.singular_edges_boundary) + valences(r.boundary_valence));
  line("singular curves", std::to_string(r.singular_curves));
  line("base-complex components", std::to_string(r.base_complex_components));
  if (r.nonmanifold_faces > 0) line("non-manifold faces", std::to_string(r.nonmanifold_faces));
  line("volume", num(r.volume, "%.6g") + (r.has_hausdorff && r.reference_volume > 0
                                               ? "  (" + num(r.volume_ratio, "%.4f") + " of the reference's " +
                                                     num(r.reference_volume, "%.6g") + ")"
                                               : std::string()));
  auto genus = [](long long g) { return g < 0 ? std::string("not closed") : std::to_string(g); };
  line("genus of the boundary", genus(r.boundary_genus) + (r.has_hausdorff ? "  (the reference's " + genus(r.reference_genus) + ")"
                                                                           : std::string()));
  line("edge length min / avg / max",
       num(r.edge_min, "%.4g") + " / " + num(r.edge_avg, "%.4g") + " / " + num(r.edge_max, "%.4g"));
  if (r.has_hausdorff)
    line("Hausdorff (per mille of ref diag)",
         num(r.hausdorff_permille, "%.3f") + "  (mesh->ref " + num(r.hausdorff_mesh_to_ref, "%.3f") +
             ", ref->mesh " + num(r.hausdorff_ref_to_mesh, "%.3f") + ")");
  if (r.has_hausdorff) {
    line("  largest mesh->ref at", point(r.hausdorff_mesh_to_ref_at));
    line("  largest ref->mesh at", point(r.hausdorff_ref_to_mesh_at));
    line("  hexes over 3 per mille off", num(static_cast<double>(r.hexes_off_surface), "%.0f") +
                                             "  (cell data surface_distance)");
  }
  return out;
}

double hex_volume(const Eigen::Matrix<double, 8, 3>& X) { return trilinear_volume(X); }

}  // namespace hexmag
