#include "hexmag/extract_polycube.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "hexmag/aabb.h"
#include "hexmag/hex_topology.h"
#include "hexmag/map_back.h"
#include "hexmag/tetrahedralize.h"
#include "hexmag/untangle.h"

namespace hexmag {
namespace {

// The charts of the boundary triangles of the tets that are inverted in X, as "+X chart 3, ...".
std::string charts_at_inverted(const PolycubeMap& pm, const Eigen::MatrixX3d& X, const PolycubeLabeling& lab) {
  const Eigen::VectorXd vol = tet_volumes(TetMesh{X, pm.volume.T});
  const std::vector<int> tet_of = face_tets(pm.volume, pm.faces);
  std::set<int> charts;
  for (Eigen::Index f = 0; f < pm.faces.rows(); ++f)
    if (tet_of[f] >= 0 && !(vol[tet_of[f]] > 0)) charts.insert(pm.face_chart[f]);
  static const char* kName[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  std::string s;
  int listed = 0;
  for (const int c : charts) {
    if (listed++ == 8) {
      s += ", ...";
      break;
    }
    s += (s.empty() ? "" : ", ") + std::string(kName[lab.chart_label[c]]) + " chart " + std::to_string(c);
  }
  return s.empty() ? "inside the volume, not at the surface" : "at " + s;
}

// The lattice spacing giving about n hexes: volume / h^3 lattice cells plus, with padding, one
// padding hex per boundary quad (area / h^2).  f(h) falls with h: bisection on log h.
double spacing_for(double volume, double area, long long n) {
  const double target = static_cast<double>(std::max<long long>(n, 1));
  double lo = std::cbrt(volume / target), hi = 2 * std::max(lo, std::sqrt(area / target));
  for (int it = 0; it < 60; ++it) {
    const double h = std::sqrt(lo * hi);
    (volume / (h * h * h) + area / (h * h) > target ? lo : hi) = h;
  }
  return std::sqrt(lo * hi);
}

// Integer plane positions: each plane's offset / h rounded, distinct planes of one axis at
// least one step apart in their order (an opposite pair never collapses, nor a chart between
// two planes).  @return per plane its integer
std::vector<long long> quantize_planes(const PolycubeMap& pm, double h) {
  const size_t np = pm.plane_offset.size();
  std::vector<long long> q(np, 0);
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<int> order;
    for (size_t g = 0; g < np; ++g)
      if (pm.plane_axis[g] == axis) order.push_back(static_cast<int>(g));
    std::sort(order.begin(), order.end(), [&](int a, int b) { return pm.plane_offset[a] < pm.plane_offset[b]; });
    for (size_t i = 0; i < order.size(); ++i) {
      q[order[i]] = std::llround(pm.plane_offset[order[i]] / h);
      if (i > 0) q[order[i]] = std::max(q[order[i]], q[order[i - 1]] + 1);
    }
    // the forward pass only pushes upwards; centre the run on the offsets again
    if (!order.empty()) {
      double shift = 0;
      for (const int g : order) shift += pm.plane_offset[g] / h - static_cast<double>(q[g]);
      const long long s = std::llround(shift / static_cast<double>(order.size()));
      for (const int g : order) q[g] += s;
    }
  }
  return q;
}

// The charts to pad: all but those whose boundary runs along creases of the surface (dihedral
// angle over crease_deg) for at least `fraction` of its length.
std::vector<char> charts_to_pad(const TriMesh& surface, const PolycubeLabeling& lab, double fraction, double crease_deg) {
  const size_t nc = lab.chart_label.size();
  std::vector<double> boundary(nc, 0), sharp(nc, 0);
  const double cos_crease = std::cos(crease_deg * M_PI / 180);
  for (const auto& [e, fs] : edge_faces_of(surface.F)) {
    if (fs.size() != 2 || lab.chart[fs[0]] == lab.chart[fs[1]]) continue;
    const double len = (surface.V.row(e.first) - surface.V.row(e.second)).norm();
    const bool crease = triangle_normal(surface.V, surface.F, fs[0]).dot(triangle_normal(surface.V, surface.F, fs[1])) < cos_crease;
    for (const int f : fs) {
      boundary[lab.chart[f]] += len;
      if (crease) sharp[lab.chart[f]] += len;
    }
  }
  std::vector<char> pad(nc, 1);
  for (size_t c = 0; c < nc; ++c) pad[c] = !(boundary[c] > 0 && sharp[c] >= fraction * boundary[c]);
  return pad;
}

// A polycube edge on a smooth part of the surface is no crease, and the optimizer would pull its
// vertices onto any crease within half an element (the magnified bear: 27 vertices moved up to
// that far onto creases across the polycube's edges, folding 9 hexes).  The flag of a vertex on a
// polycube edge (1) stays only where the boundary quads round it bend by the crease angle and a
// crease of the surface lies within a quarter of their mean edge, running along one of the
// vertex's boundary edges to other flagged vertices (within 37 degrees); a polycube corner's (2)
// where a corner of the surface lies that near, and otherwise, if corners_on_creases, it is
// treated as an edge's.
void unflag_smooth_polycube_edges(const HexMesh& m, const TriMesh& surface, double crease_deg, bool corners_on_creases,
                                  std::vector<char>& feature, StageStats* stats) {
  const HexTopology bt = hex_topology(m);
  const size_t nv = feature.size();
  std::vector<std::vector<Eigen::Vector3d>> normals(nv);
  std::vector<double> edge(nv, 0);
  std::vector<std::vector<int>> along(nv);  // boundary neighbours that are flagged too
  for (const int q : bt.boundary_faces) {
    const auto& f = bt.faces[q];
    const Eigen::Vector3d n = (m.V.row(f[2]) - m.V.row(f[0])).cross(m.V.row(f[3]) - m.V.row(f[1])).transpose();
    for (int k = 0; k < 4; ++k) {
      const int v = f[k], w = f[(k + 1) % 4];
      if (!feature[v] || !(n.norm() > 0)) continue;
      normals[v].push_back(n.normalized());
      edge[v] += (m.V.row(v) - m.V.row(w)).norm();
      if (feature[w]) {
        along[v].push_back(w);
        along[w].push_back(v);
      }
    }
  }
  const FeatureEdges creases(surface, crease_deg);
  const double bend = std::cos(crease_deg * std::acos(-1.0) / 180);
  long long flat = 0, far = 0;
  std::vector<char> kept(feature);
  for (size_t v = 0; v < nv; ++v) {
    if (!feature[v]) continue;
    double least = 1;
    for (size_t a = 0; a < normals[v].size(); ++a)
      for (size_t b = a + 1; b < normals[v].size(); ++b) least = std::min(least, normals[v][a].dot(normals[v][b]));
    const Eigen::Vector3d x = m.V.row(static_cast<Eigen::Index>(v)).transpose();
    const double reach = 0.25 * edge[v] / static_cast<double>(std::max<size_t>(1, normals[v].size()));
    Eigen::Vector3d cp, dir;
    if (feature[v] == 2 && !(creases.closest_corner(x) <= reach)) kept[v] = corners_on_creases ? 1 : 0;
    bool ok = kept[v] == 2 || creases.closest(x, &cp, &dir) <= reach;
    if (ok && kept[v] == 1) {
      bool aligned = false;
      for (const int w : along[v]) {
        const Eigen::Vector3d d = m.V.row(w).transpose() - x;
        aligned = aligned || (d.norm() > 0 && std::abs(d.normalized().dot(dir)) >= 0.8);
      }
      ok = aligned;
    }
    flat += least > bend;
    far += least <= bend && !ok;
    if (least > bend || !ok) kept[v] = 0;
  }
  feature = kept;
  if (stats) {
    stats->add("feature_vertices", static_cast<double>(std::count_if(feature.begin(), feature.end(), [](char f) { return f != 0; })));
    stats->add("unflagged_flat", static_cast<double>(flat));
    stats->add("unflagged_off_crease", static_cast<double>(far));
  }
}

// Points of the polycube sent back to the volume where parts of the polycube lie over one
// another (the paper's section 3.4: the knot's rings pass through each other).  A point can lie
// in tets of several parts; the tets holding it, grouped by shared vertices, are its places,
// each sent to the volume through its own tets, and the place nearest a known volume position
// (that of a neighbouring point of the same part) is taken.
class SheetLocator {
 public:
  SheetLocator(const TetMesh& polycube, const TetMesh& volume) : pc_(polycube), volume_(volume), locator_(polycube) {}
  struct Place {
    int id;             ///< the least tet of the group: the same for every point of the group
    Eigen::Vector3d x;  ///< in the volume
    bool inside;        ///< false: no tet holds the point, the one it is least outside of is taken
  };
  /// The places of p (tets holding it within tol of their barycentric range), least tet first;
  /// none when no tet holds it, unless `outside`: then the tet it is least outside of.
  std::vector<Place> places(const Eigen::Vector3d& p, double tol, bool outside) const {
    std::vector<int> tets;
    std::vector<Eigen::Vector4d> bary;
    locator_.holding(p, 1e-9 * (1 + p.norm()), tol, tets, bary);
    const bool inside = !tets.empty();
    if (!inside && !outside) return {};
    if (!inside) {  // a hair outside: the tet it is least outside of
      int t = -1;
      Eigen::Vector4d b;
      locator_.locate(p, t, b);
      tets.push_back(t);
      bary.push_back(b);
    }
    // group the tets by shared vertices
    std::vector<int> parent(tets.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](int i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    for (size_t a = 0; a < tets.size(); ++a)
      for (size_t b = a + 1; b < tets.size(); ++b) {
        bool shared = false;
        for (int i = 0; i < 4 && !shared; ++i)
          for (int j = 0; j < 4 && !shared; ++j) shared = pc_.T(tets[a], i) == pc_.T(tets[b], j);
        if (shared) parent[root(static_cast<int>(a))] = root(static_cast<int>(b));
      }
    std::map<int, Place> by_root;
    for (size_t a = 0; a < tets.size(); ++a) {
      const int r = root(static_cast<int>(a));
      auto it = by_root.find(r);
      if (it == by_root.end()) {
        Eigen::Vector3d x = Eigen::Vector3d::Zero();
        for (int k = 0; k < 4; ++k) x += bary[a][k] * volume_.V.row(volume_.T(tets[a], k)).transpose();
        by_root.emplace(r, Place{tets[a], x, inside});
      } else {
        it->second.id = std::min(it->second.id, tets[a]);
      }
    }
    std::vector<Place> out;
    for (const auto& [r, pl] : by_root) out.push_back(pl);
    std::sort(out.begin(), out.end(), [](const Place& a, const Place& b) { return a.id < b.id; });
    return out;
  }
  /// The place of p nearest the volume position `near`.
  Place nearest(const Eigen::Vector3d& p, const Eigen::Vector3d& near) const {
    const std::vector<Place> pl = places(p, 1e-7, true);
    size_t best = 0;
    for (size_t i = 1; i < pl.size(); ++i)
      if ((pl[i].x - near).squaredNorm() < (pl[best].x - near).squaredNorm()) best = i;
    return pl[best];
  }

 private:
  const TetMesh& pc_;
  const TetMesh& volume_;
  TetLocator locator_;
};

}  // namespace

Status extract_polycube(const TetMesh& tets, const TriMesh& surface, const PolycubeParams& p, PolycubeExtraction& out,
                        StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  out = PolycubeExtraction{};
  auto finish = [&](Status s) {
    if (stats) {
      stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      stats->add("charts", static_cast<double>(out.labeling.chart_label.size()));
      stats->add("planes", static_cast<double>(out.map.plane_offset.size()));
      stats->add("tets", static_cast<double>(out.map.volume.T.rows()));
      stats->add("h", out.h);
      stats->add("lattice_hexes", static_cast<double>(out.lattice_hexes));
      stats->add("padding_hexes", static_cast<double>(out.padding_hexes));
      stats->add("unpadded_charts", static_cast<double>(std::count(out.chart_padded.begin(), out.chart_padded.end(), 0)));
    }
    return s;
  };
  if (surface.V.rows() > tets.V.rows()) return finish(Status::error("polycube extractor: the surface is not the tets' boundary"));
  if (!(p.padding >= 0 && p.padding < 0.5)) return finish(Status::error("polycube extractor: padding must lie in [0, 0.5)"));
  // 1. labelling and deformation
  const Eigen::Matrix3d frame = p.principal_axes ? volume_principal_axes(surface) : Eigen::Matrix3d::Identity();
  const bool align = p.align.rounds > 0;
  Eigen::MatrixX3d aligned;
  if (align) {
    StageStats al("align");
    const Status a = align_to_axes(tets, surface.F, frame, p.align, aligned, &al);
    if (stats)
      for (const auto& [key, value] : al.figures) stats->add("align_" + key, value);
    if (!a) return finish(Status::error("polycube extractor: " + a.message()));
  }
  const TriMesh aligned_surface = align ? TriMesh{aligned.topRows(surface.V.rows()), surface.F} : TriMesh{};
  Status s = label_polycube(align ? aligned_surface : surface, frame, p.label, out.labeling);
  if (!s) return finish(Status::error("polycube extractor: " + s.message()));
  StageStats def("deform");
  s = deform_to_polycube(tets, surface.F, out.labeling, p.deform, out.map, &def, align ? &aligned : nullptr);
  if (stats)
    for (const auto& [key, value] : def.figures) stats->add("deform_" + key, value);
  // the tets a polycube may keep inverted (a few local folds, untangled in the hex mesh)
  const long long tolerated = static_cast<long long>(p.max_inverted_fraction * static_cast<double>(out.map.volume.T.rows()));
  const bool folds_only = out.map.polycube.V.rows() > 0 && out.map.inverted_tets > 0 && out.map.inverted_tets <= tolerated;
  if (!s && !folds_only) {
    if (out.map.polycube.V.rows() > 0)
      return finish(Status::error("polycube extractor: " + s.message() + ", " +
                                  charts_at_inverted(out.map, out.map.polycube.V, out.labeling)));
    return finish(Status::error("polycube extractor: " + s.message()));
  }
  // 2. quantization: the planes to multiples of h, held there (a corner holds its three
  // planes: every chart has four) while the tets are untangled against their original shape
  const TetMesh reference{out.map.volume.V * frame, out.map.volume.T};
  Eigen::MatrixX3d X = out.map.polycube.V;
  const double volume = tet_volumes(out.map.polycube).sum();
  out.chart_padded = p.padding > 0 ? charts_to_pad(surface, out.labeling, p.unpadded_sharp_fraction, p.crease_angle_deg)
                                   : std::vector<char>(out.labeling.chart_label.size(), 0);
  double area = 0;  // of the padded charts
  for (Eigen::Index f = 0; f < out.map.faces.rows(); ++f)
    if (out.chart_padded[out.map.face_chart[f]]) area += triangle_area(X, out.map.faces, f);
  // Rounding the planes moves each by up to h / 2, and that can fold tets where planes come
  // close (the sphere with cylinder at 5,000 hexes: 5 tets at its -X chart).  When h comes from
  // the target count, a few spacings around it are tried in turn.
  const double h0 = p.h > 0 ? p.h : spacing_for(volume, area, p.target_hexes);
  const std::vector<double> factors = p.h > 0 ? std::vector<double>{1.0} : std::vector<double>{1.0, 0.96, 1.04, 0.92, 1.08};
  // The first spacing that leaves no more tets inverted than tolerated is taken (each try
  // costs about 15 s on the magnified bunny00, whose first leaves 17 and the other four no
  // fewer); when none does, the one that leaves the fewest, for the error.
  std::vector<double> offset;
  long long inverted = -1;
  int attempts = 0;
  for (const double factor : factors) {
    ++attempts;
    const std::vector<long long> q = quantize_planes(out.map, h0 * factor);
    std::vector<double> o(q.size());
    for (size_t g = 0; g < q.size(); ++g) o[g] = static_cast<double>(q[g]) * h0 * factor;
    Eigen::MatrixX3d Y = out.map.polycube.V;
    const long long inv = snap_to_polycube(out.map, reference.V, o, p.deform.untangle, true, Y);
    if (inverted < 0 || inv < inverted) {
      inverted = inv;
      out.h = h0 * factor;
      offset = std::move(o);
      X = std::move(Y);
    }
    if (inverted <= tolerated) break;
  }
  const double h = out.h;
  if (stats) stats->add("quantize_attempts", attempts);
  out.map.plane_offset = offset;
  for (size_t c = 0; c < out.map.chart_offset.size(); ++c) out.map.chart_offset[c] = out.map.plane_offset[out.map.chart_plane[c]];
  out.map.polycube.V = X;
  out.map.inverted_tets = inverted;
  if (stats) stats->add("quantized_inverted_tets", static_cast<double>(inverted));
  if (inverted > tolerated)
    return finish(Status::error("polycube extractor: " + std::to_string(inverted) +
                                " tets stay inverted after the planes were moved to multiples of h = " + std::to_string(h) +
                                (attempts > 1 ? " (the best of " + std::to_string(attempts) + " spacings tried)" : std::string()) + ", " +
                                charts_at_inverted(out.map, X, out.labeling)));
  if (inverted > 0 && stats)
    stats->warn(std::to_string(inverted) + " of " + std::to_string(out.map.volume.T.rows()) + " tets stay inverted in the polycube, " +
                charts_at_inverted(out.map, X, out.labeling) +
                ": within the fraction tolerated, the hexes through them are untangled in the magnified space");
  // 3. the lattice cells inside the polycube (its boundary lies on lattice planes, so a cell is
  // inside or outside as a whole: its centre decides)
  std::array<long long, 3> lo{}, n{};
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::llround(X.col(k).minCoeff() / h);
    n[k] = std::llround(X.col(k).maxCoeff() / h) - lo[k];
    if (n[k] < 1) return finish(Status::error("polycube extractor: the polycube is thinner than h along an axis"));
  }
  if (n[0] * n[1] * n[2] > 200'000'000LL) return finish(Status::error("polycube extractor: more than 2e8 lattice cells"));
  const TetMesh& pc = out.map.polycube;
  // A cell is in the polycube once per place of its centre: where two parts of the polycube lie
  // over one another (section 3.4; the knot's rings pass through each other), once in each, and
  // its corners are the lattice points of its own part (the places nearest its centre's), so the
  // two parts' hexes share no vertex.  This is the paper's split of the overlap by clusters of
  // the volume, with the clusters the parts' tets themselves.
  const SheetLocator sheets(pc, out.map.volume);
  struct Cell {
    long long i, j, k;
    Eigen::Vector3d x;  // its centre in the volume
  };
  std::vector<Cell> cells;
  long long overlap_cells = 0;
  for (long long k = 0; k < n[2]; ++k)
    for (long long j = 0; j < n[1]; ++j)
      for (long long i = 0; i < n[0]; ++i) {
        const Eigen::Vector3d c = h * Eigen::Vector3d(static_cast<double>(lo[0] + i) + 0.5, static_cast<double>(lo[1] + j) + 0.5,
                                                      static_cast<double>(lo[2] + k) + 0.5);
        const auto places = sheets.places(c, 1e-9, false);
        overlap_cells += places.size() > 1;
        for (const auto& pl : places) cells.push_back({i, j, k, pl.x});
      }
  if (stats) stats->add("overlap_cells", static_cast<double>(overlap_cells));
  const double covered = static_cast<double>(cells.size()) * h * h * h;
  const double volume_q = tet_volumes(pc).sum();
  if (std::abs(covered - volume_q) > 1e-3 * volume_q)
    return finish(Status::error("polycube extractor: the lattice cells hold " + std::to_string(covered / volume_q) +
                                " of the polycube's volume"));
  // 4. the hexes in polycube coordinates, and each vertex's place in the volume
  std::map<std::pair<long long, int>, int> vertex_of;  // (lattice point, place) -> vertex
  std::vector<Eigen::Vector3d> pts, where;
  std::vector<std::array<int, 8>> hexes;
  hexes.reserve(cells.size());
  long long outside = 0;
  for (const Cell& cell : cells) {
    std::array<int, 8> e{};
    for (int c = 0; c < 8; ++c) {
      const long long a = cell.i + kLatticeCorner[c][0], b = cell.j + kLatticeCorner[c][1], d = cell.k + kLatticeCorner[c][2];
      const Eigen::Vector3d x = h * Eigen::Vector3d(static_cast<double>(lo[0] + a), static_cast<double>(lo[1] + b),
                                                    static_cast<double>(lo[2] + d));
      const SheetLocator::Place pl = sheets.nearest(x, cell.x);
      auto [it, added] = vertex_of.emplace(std::make_pair(a + (n[0] + 1) * (b + (n[1] + 1) * d), pl.id), static_cast<int>(pts.size()));
      if (added) {
        pts.push_back(x);
        where.push_back(pl.x);
        outside += !pl.inside;
      }
      e[c] = it->second;
    }
    hexes.push_back(e);
  }
  // Parts that touch (in one place) leave a lattice vertex non-manifold: the cells round each
  // vertex, as a 2 x 2 x 2 block (bit b: the cell at (b & 1, b >> 1 & 1, b >> 2 & 1) - 1 from it).
  {
    std::vector<int> block(pts.size(), 0);
    for (const auto& e : hexes)
      for (int c = 0; c < 8; ++c)
        block[e[c]] |= 1 << ((1 - kLatticeCorner[c][0]) + 2 * (1 - kLatticeCorner[c][1]) + 4 * (1 - kLatticeCorner[c][2]));
    const long long touching = std::count_if(block.begin(), block.end(), [](int b) { return !manifold_vertex_block(b); });
    if (touching > 0)
      return finish(Status::error("polycube extractor: the quantized polycube touches itself at " + std::to_string(touching) +
                                  " lattice vertices"));
  }
  out.lattice_hexes = static_cast<long long>(hexes.size());
  HexMesh m = to_hex_mesh(pts, hexes);
  std::vector<char> on_surface(pts.size(), 0);
  const HexTopology topo = hex_topology(m);
  // Each boundary quad's label (its outward axis direction) and chart (that of the polycube
  // triangle under its centre).
  const size_t nb = topo.boundary_faces.size();
  std::vector<int> quad_label(nb), quad_chart(nb);
  std::vector<Eigen::Vector3d> quad_normal(nb), quad_centre(nb);
  const TriangleTree cube_tree(pc.V, out.map.faces);
  for (size_t i = 0; i < nb; ++i) {
    const auto& q4 = topo.faces[topo.boundary_faces[i]];  // outward from its hex
    const Eigen::Vector3d nrm = (m.V.row(q4[1]) - m.V.row(q4[0])).cross(m.V.row(q4[3]) - m.V.row(q4[0])).transpose();
    Eigen::Index axis = 0;
    nrm.cwiseAbs().maxCoeff(&axis);
    quad_label[i] = 2 * static_cast<int>(axis) + (nrm[axis] > 0 ? 0 : 1);
    quad_normal[i] = nrm.normalized();
    quad_centre[i] = Eigen::Vector3d::Zero();
    for (const int v : q4) quad_centre[i] += m.V.row(v).transpose() / 4;
    int f = -1;
    cube_tree.squared_distance(quad_centre[i], nullptr, &f);
    quad_chart[i] = out.map.face_chart[f];
  }
  // Selective padding needs the unpadded charts to meet the padded ones at convex polycube
  // edges only (at a concave one the pushed vertex would leave the unpadded chart's quads over
  // the padding), and a vertex's unpadded and padded quads on different axis directions: the
  // charts breaking either are padded too, until none does.
  std::vector<char>& padded = out.chart_padded;
  std::map<std::pair<int, int>, std::vector<int>> quads_at_edge;
  for (size_t i = 0; i < nb; ++i) {
    const auto& q4 = topo.faces[topo.boundary_faces[i]];
    for (int c = 0; c < 4; ++c) quads_at_edge[{std::min(q4[c], q4[(c + 1) % 4]), std::max(q4[c], q4[(c + 1) % 4])}].push_back(static_cast<int>(i));
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto& [e, qs] : quads_at_edge) {
      if (qs.size() != 2) continue;
      const int a = qs[0], b = qs[1];
      if (padded[quad_chart[a]] == padded[quad_chart[b]]) continue;
      const int unpadded = padded[quad_chart[a]] ? b : a, other = unpadded == a ? b : a;
      const bool convex = (quad_centre[other] - quad_centre[unpadded]).dot(quad_normal[unpadded]) < 0;
      if (!convex || quad_label[a] == quad_label[b]) {
        padded[quad_chart[unpadded]] = 1;
        changed = true;
      }
    }
  }
  std::vector<int> dirs(static_cast<size_t>(m.V.rows()), 0);   // bit l: a boundary quad of label l
  std::vector<int> pdirs(static_cast<size_t>(m.V.rows()), 0);  // the same, padded quads only
  for (size_t i = 0; i < nb; ++i)
    for (const int v : topo.faces[topo.boundary_faces[i]]) {
      dirs[v] |= 1 << quad_label[i];
      if (padded[quad_chart[i]]) pdirs[v] |= 1 << quad_label[i];
    }
  if (std::any_of(pdirs.begin(), pdirs.end(), [](int d) { return d != 0; })) {
    // 5. padding: each vertex of a padded quad gets a copy at its place; the vertex itself moves
    // inwards along the sum of its padded quads' inward normals (one per axis direction), which
    // keeps it in the planes of its unpadded quads
    const Eigen::Index nv = m.V.rows();
    std::vector<int> copy(static_cast<size_t>(nv), -1);
    Eigen::MatrixX3d V(nv + static_cast<Eigen::Index>(std::count_if(pdirs.begin(), pdirs.end(), [](int d) { return d != 0; })), 3);
    V.topRows(nv) = m.V;
    Eigen::Index next = nv;
    on_surface.assign(static_cast<size_t>(V.rows()), 0);
    std::vector<int> new_dirs(static_cast<size_t>(V.rows()), 0);
    for (Eigen::Index v = 0; v < nv; ++v) {
      // a vertex keeps the unpadded quads' directions; its copy, on the surface, all of them
      new_dirs[v] = dirs[v] & ~pdirs[v];
      on_surface[v] = new_dirs[v] != 0;
      if (!pdirs[v]) continue;
      Eigen::Vector3d inward = Eigen::Vector3d::Zero();
      for (int l = 0; l < 6; ++l)
        if (pdirs[v] >> l & 1) inward -= label_direction(Eigen::Matrix3d::Identity(), l);
      copy[v] = static_cast<int>(next);
      on_surface[next] = 1;
      new_dirs[next] = dirs[v];
      V.row(next++) = m.V.row(v);
      V.row(v) += p.padding * h * inward.transpose();
      if (overlap_cells > 0) {  // (otherwise the map back below places every vertex)
        where.push_back(where[v]);
        const SheetLocator::Place pl = sheets.nearest(V.row(v).transpose(), where[v]);
        where[v] = pl.x;
        outside += !pl.inside;
      }
    }
    const Eigen::Index nh = m.H.rows();
    std::vector<std::array<int, 8>> pillows;
    for (size_t i = 0; i < nb; ++i) {
      if (!padded[quad_chart[i]]) continue;
      const auto& q4 = topo.faces[topo.boundary_faces[i]];  // outward from its hex: the new hex's bottom
      std::array<int, 8> e{};
      for (int c = 0; c < 4; ++c) {
        e[c] = q4[c];
        e[c + 4] = copy[q4[c]];
      }
      pillows.push_back(e);
    }
    Eigen::Matrix<int, Eigen::Dynamic, 8, Eigen::RowMajor> H(nh + static_cast<Eigen::Index>(pillows.size()), 8);
    H.topRows(nh) = m.H;
    for (size_t i = 0; i < pillows.size(); ++i)
      for (int c = 0; c < 8; ++c) H(nh + static_cast<Eigen::Index>(i), c) = pillows[i][c];
    m.V = V;
    m.H = H;
    dirs = new_dirs;
    out.padding_hexes = static_cast<long long>(pillows.size());
  } else {
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) on_surface[v] = topo.vertex_on_boundary[v];
  }
  // A surface vertex on an edge of the polycube (faces along two axes) may sit on a crease of
  // the surface, one at a corner (three axes) on a corner: the optimizer keeps it there when the
  // surface has such a feature within half an element, and treats it as any other otherwise.
  std::vector<char> feature(on_surface.size(), 0);
  for (size_t v = 0; v < dirs.size(); ++v) {
    if (!on_surface[v]) continue;
    int axes = 0;
    for (int k = 0; k < 3; ++k) axes += (dirs[v] >> (2 * k) & 3) != 0;
    if (axes >= 2) feature[v] = static_cast<char>(axes - 1);
  }
  // 6. back through the polycube map to the volume
  // Where parts overlap, each vertex went to the volume through the tets of its own part
  // (above); elsewhere by the map back, which gives the same points to rounding (the meshes of
  // the other polycubes stay as they were: the magnified bear's, which hinges on rounding, had
  // 10 hexes left inverted when its vertices took the parts' way)
  GridHexMesh& g = out.hex;
  g.mesh.H = m.H;
  if (overlap_cells > 0) {
    g.mesh.V.resize(static_cast<Eigen::Index>(where.size()), 3);
    for (size_t v = 0; v < where.size(); ++v) g.mesh.V.row(static_cast<Eigen::Index>(v)) = where[v].transpose();
  } else {
    MapBackReport mbr;
    if (!(s = map_back(pc, out.map.volume, m.V, g.mesh.V, &mbr))) return finish(Status::error("polycube extractor: " + s.message()));
    outside = mbr.outside;
  }
  if (stats) stats->add("outside", static_cast<double>(outside));
  // The map is piecewise linear on tets about the hexes' size, so it can fold a hex where the
  // polycube squeezes the volume (near its corners: 12 of 10,640 on the sphere with cylinder),
  // and it flattens the lattice cell at a corner of the polycube that lies on a smooth surface
  // (the sphere's: scaled Jacobian 0.004): the interior is untangled and smoothed with the
  // boundary held, where the surface keeps it.
  const UntangleReport ur = untangle(hex_corners(g.mesh, hex_mean_edge_lengths(g.mesh)), on_surface, p.interior, g.mesh.V);
  if (stats) {
    stats->add("folded_corners", static_cast<double>(ur.inverted_before));
    stats->add("folded_corners_after", static_cast<double>(ur.inverted_after));
  }
  // A polycube corner where no surface corner is goes on a crease only where some chart runs
  // along creases (charts_to_pad left it unpadded: the cap of a cylinder, whose polycube corners
  // lie on its rim).  With every chart padded they stay free: the magnified bear's min scaled
  // Jacobian is 0.049 with its polycube corners on the creases of its magnification, 0.326
  // without (and 0.137 with no vertex kept on a crease at all).
  const bool sharp_charts = std::count(out.chart_padded.begin(), out.chart_padded.end(), 0) > 0;
  unflag_smooth_polycube_edges(g.mesh, surface, p.crease_angle_deg, sharp_charts, feature, stats);
  g.on_surface = on_surface;
  g.feature = feature;
  g.core_hexes = out.lattice_hexes;
  g.padding_hexes = out.padding_hexes;
  g.h = std::cbrt(tet_volumes(tets).sum() / static_cast<double>(std::max<Eigen::Index>(1, g.mesh.H.rows())));
  return finish({});
}

}  // namespace hexmag
