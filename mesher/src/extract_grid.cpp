#include "hexmag/extract_grid.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <unordered_map>

#include "hexmag/aabb.h"
#include "hexmag/features.h"
#include "hexmag/hex_topology.h"
#include "hexmag/map_back.h"
#include "hexmag/quality.h"
#include "hexmag/tetrahedralize.h"

namespace hexmag {
namespace {

// Cell (i, j, k) of an n[0] x n[1] x n[2] grid; vertex (i, j, k) of the (n + 1) lattice.
struct Grid {
  Eigen::Vector3d origin;
  Eigen::Matrix3d axes;  // columns
  double h = 0;
  std::array<int, 3> n{};
  long long cell(int i, int j, int k) const { return i + static_cast<long long>(n[0]) * (j + static_cast<long long>(n[1]) * k); }
  long long vertex(int i, int j, int k) const {
    return i + static_cast<long long>(n[0] + 1) * (j + static_cast<long long>(n[1] + 1) * k);
  }
  Eigen::Vector3d point(int i, int j, int k) const { return origin + axes * (h * Eigen::Vector3d(i, j, k)); }
  long long cells() const { return static_cast<long long>(n[0]) * n[1] * n[2]; }
};


// Pillowing by surface patch: the padding hexes whose boundary face lies on patch P are shrunk
// away from the rest, and a sheet of hexes fills the gap (one per face between them and the
// rest), patch after patch.  Every patch boundary then runs between two strips of new quads, so
// a staircase turning under an oblique crease no longer puts three crease vertices in one
// boundary quad (which no placement makes valid).  hex_patch: #H, the patch of each hex's
// boundary face (-1: none); extended for the new hexes.  @return the hexes added
long long pillow_by_patch(int patches, std::vector<Eigen::Vector3d>& pts, std::vector<std::array<int, 8>>& hexes,
                          std::vector<int>& hex_patch) {
  long long added = 0;
  for (int P = 0; P < patches; ++P) {
    const HexTopology topo = hex_topology(to_hex_mesh(pts, hexes));
    std::vector<char> in(hexes.size(), 0);
    bool any = false;
    for (size_t e = 0; e < hexes.size(); ++e) {
      in[e] = hex_patch[e] == P;
      any = any || in[e];
    }
    if (!any) continue;
    // the faces between the set and the rest, oriented outward from the set's hex
    std::vector<std::array<int, 4>> sheet;
    std::vector<int> sheet_hex;  // the set's hex on each sheet face
    for (size_t q = 0; q < topo.faces.size(); ++q) {
      const int a = topo.face_hex[q][0], b = topo.face_hex[q][1];
      if (b < 0 || in[a] == in[b]) continue;
      std::array<int, 4> f = topo.faces[q];  // outward from a
      if (!in[a]) std::reverse(f.begin() + 1, f.end());
      sheet.push_back(f);
      sheet_hex.push_back(in[a] ? a : b);
    }
    if (sheet.empty()) continue;
    // Copies of the sheet's nodes, moved into the set along the mean normal d of their sheet
    // faces, so far that each sheet face's hex rises by at most a third of the set hex above it
    // (its centre's height over the face): each sheet hex is a thin prism over its face.
    // Moving a third of the way to the set hexes' mean centre instead put the copies inside the
    // core at every convex core edge whose padding is thinner than the element, where the
    // columns' centres lie beside the edge rather than above it (1,675 of 4,124 sheet hexes
    // inverted on fandisk).  Where the sheet folds (some face with d . n < 0.2), the copy goes
    // a third of the way to the mean centre as before.
    std::map<int, int> copy;
    std::map<int, Eigen::Vector3d> dir, towards;
    std::map<int, int> uses;
    std::vector<Eigen::Vector3d> face_n(sheet.size());
    std::vector<double> face_depth(sheet.size());
    for (size_t i = 0; i < sheet.size(); ++i) {
      const auto& f = sheet[i];
      face_n[i] = (pts[f[3]] - pts[f[1]]).cross(pts[f[2]] - pts[f[0]]).normalized();  // into the set
      Eigen::Vector3d c = Eigen::Vector3d::Zero(), fc = Eigen::Vector3d::Zero();
      for (const int v : hexes[sheet_hex[i]]) c += pts[v] / 8;
      for (const int v : f) fc += pts[v] / 4;
      face_depth[i] = (c - fc).dot(face_n[i]);
      for (const int v : f) {
        copy[v] = -1;
        auto [it, fresh] = dir.emplace(v, Eigen::Vector3d::Zero());
        it->second += face_n[i];
      }
    }
    for (auto& [v, d] : dir) d.normalize();
    std::map<int, double> reach;  // how far the copy may go along d
    std::map<int, bool> folded;
    for (size_t i = 0; i < sheet.size(); ++i)
      for (const int v : sheet[i]) {
        const double c = dir[v].dot(face_n[i]);
        if (c < 0.2 || face_depth[i] <= 0) folded[v] = true;
        const double t = face_depth[i] / 3 / std::max(c, 0.2);
        auto [it, first] = reach.emplace(v, t);
        if (!first) it->second = std::min(it->second, t);
      }
    for (size_t e = 0; e < hexes.size(); ++e) {
      if (!in[e]) continue;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const int v : hexes[e]) c += pts[v] / 8;
      for (const int v : hexes[e])
        if (copy.count(v)) {
          auto [it, fresh] = towards.emplace(v, Eigen::Vector3d::Zero());
          it->second += c;
          ++uses[v];
        }
    }
    for (auto& [v, c] : copy) {
      c = static_cast<int>(pts.size());
      if (!folded[v]) {
        pts.push_back(pts[v] + reach[v] * dir[v]);
      } else {
        const Eigen::Vector3d target = towards[v] / std::max(1, uses[v]);
        pts.push_back(pts[v] + (target - pts[v]) / 3);
      }
    }
    for (size_t e = 0; e < hexes.size(); ++e)
      if (in[e])
        for (int& v : hexes[e])
          if (const auto it = copy.find(v); it != copy.end()) v = it->second;
    // the sheet: bottom the face seen from its side (reversed), top the copies
    for (const auto& f : sheet) {
      std::array<int, 8> h;
      const std::array<int, 4> b = {f[0], f[3], f[2], f[1]};
      for (int k = 0; k < 4; ++k) {
        h[k] = b[k];
        h[k + 4] = copy[b[k]];
      }
      hexes.push_back(h);
      hex_patch.push_back(-2);  // decided below: P where it reaches the boundary
      ++added;
    }
    const HexTopology t2 = hex_topology(to_hex_mesh(pts, hexes));
    for (const int q : t2.boundary_faces) {
      const int e = t2.face_hex[q][0];
      if (hex_patch[e] == -2) hex_patch[e] = P;
    }
    for (int& x : hex_patch)
      if (x == -2) x = -1;
  }
  return added;
}

// Makes every patch's region of boundary quads manifold at each vertex: around a boundary
// vertex, the quads of one patch must form one fan (connected through the edges at the vertex).
// A patch touching itself only at a vertex (a checkerboard P Q P Q around it) would be pillowed
// with one copy of the vertex for both of its fans, and the four sheet hexes there would share a
// face (the folds on fandisk).  The smaller fan takes the patch most of its neighbours in the
// fan carry; rounds until none is left.  hex_patch: per hex, the patch of its boundary face.
// @return the quads relabelled
long long manifold_labels(const HexTopology& t, std::vector<int>& hex_patch) {
  std::map<int, std::vector<int>> around;  // boundary vertex -> its boundary quads
  for (const int q : t.boundary_faces)
    for (const int v : t.faces[q]) around[v].push_back(q);
  auto label = [&](int q) { return hex_patch[t.face_hex[q][0]]; };
  // does quad q have the edge (v, w)
  auto has_edge = [&](int q, int v, int w) {
    const auto& f = t.faces[q];
    for (int k = 0; k < 4; ++k)
      if ((f[k] == v && f[(k + 1) % 4] == w) || (f[k] == w && f[(k + 1) % 4] == v)) return true;
    return false;
  };
  long long relabelled = 0;
  for (int round = 0; round < 20; ++round) {
    long long changed = 0;
    for (const auto& [v, quads] : around) {
      const int n = static_cast<int>(quads.size());
      // fan adjacency: two quads at v sharing an edge at v
      std::vector<std::vector<int>> adj(n);
      for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b) {
          const auto& f = t.faces[quads[a]];
          for (const int w : f)
            if (w != v && has_edge(quads[a], v, w) && has_edge(quads[b], v, w)) {
              adj[a].push_back(b);
              adj[b].push_back(a);
            }
        }
      // fans: components of same-label quads
      std::vector<int> fan(n, -1);
      std::vector<std::vector<int>> members;
      for (int a = 0; a < n; ++a) {
        if (fan[a] >= 0) continue;
        const int id = static_cast<int>(members.size());
        members.push_back({});
        std::vector<int> stack{a};
        fan[a] = id;
        while (!stack.empty()) {
          const int x = stack.back();
          stack.pop_back();
          members[id].push_back(x);
          for (const int y : adj[x])
            if (fan[y] < 0 && label(quads[y]) == label(quads[x])) {
              fan[y] = id;
              stack.push_back(y);
            }
        }
      }
      // a label with two fans or more: its smallest fan (first found on ties) is relabelled
      int worst = -1;
      for (size_t i = 0; i < members.size(); ++i)
        for (size_t j = 0; j < members.size(); ++j)
          if (i != j && label(quads[members[i][0]]) == label(quads[members[j][0]]) &&
              (members[i].size() < members[j].size() || (members[i].size() == members[j].size() && i < j)) &&
              (worst < 0 || members[i].size() < members[worst].size()))
            worst = static_cast<int>(i);
      if (worst < 0) continue;
      std::map<int, int> votes;
      for (const int x : members[worst])
        for (const int y : adj[x])
          if (fan[y] != worst) ++votes[label(quads[y])];
      int best = -1, most = 0;
      for (const auto& [P, c] : votes)
        if (c > most) {
          best = P;
          most = c;
        }
      if (best < 0) continue;
      for (const int x : members[worst]) hex_patch[t.face_hex[quads[x]][0]] = best;
      changed += static_cast<long long>(members[worst].size());
    }
    relabelled += changed;
    if (changed == 0) break;
  }
  return relabelled;
}

// Pillowing by surface patch of the padding (GridParams::pillow_patches): the padding hexes
// take the patch nearest their outer face, are pillowed patch by patch, and the boundary
// vertices between two patches go on their crease, among three on their corner (within an
// element h).  Sets out.mesh, on_surface, feature, feature_vertices and pillow_hexes.
void pillow_padding(const TriMesh& surface, const TriangleTree& tree, const std::vector<int>& patch, int patches,
                    long long core_hexes, double h, std::vector<Eigen::Vector3d>& pts,
                    std::vector<std::array<int, 8>>& hexes, GridHexMesh& out) {
  const PatchSurface parts(surface, patch, patches);
  // each padding hex takes the patch of the surface triangle nearest its outer face's centre
  std::vector<int> hex_patch(hexes.size(), -1);
  for (size_t e = static_cast<size_t>(core_hexes); e < hexes.size(); ++e) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 4; k < 8; ++k) c += pts[hexes[e][k]] / 4;
    int face = -1;
    tree.squared_distance(c, nullptr, &face);
    hex_patch[e] = face >= 0 ? patch[face] : -1;
  }
  // labels smoothed over the boundary quads: a quad whose edge neighbours mostly (3 of 4) carry
  // another patch takes it, so the patch boundaries do not zigzag by a single quad
  {
    const HexTopology t0 = hex_topology(to_hex_mesh(pts, hexes));
    std::map<std::pair<int, int>, std::vector<int>> edge_hexes;
    for (const int q : t0.boundary_faces) {
      const auto& f = t0.faces[q];
      for (int k = 0; k < 4; ++k)
        edge_hexes[{std::min(f[k], f[(k + 1) % 4]), std::max(f[k], f[(k + 1) % 4])}].push_back(t0.face_hex[q][0]);
    }
    for (int sweep = 0; sweep < 3; ++sweep) {
      bool changed = false;
      for (const int q : t0.boundary_faces) {
        const int e = t0.face_hex[q][0];
        const auto& f = t0.faces[q];
        std::map<int, int> votes;
        for (int k = 0; k < 4; ++k)
          for (const int o : edge_hexes[{std::min(f[k], f[(k + 1) % 4]), std::max(f[k], f[(k + 1) % 4])}])
            if (o != e) ++votes[hex_patch[o]];
        for (const auto& [P, n] : votes)
          if (n >= 3 && P != hex_patch[e] && P >= 0) {
            hex_patch[e] = P;
            changed = true;
          }
      }
      if (!changed) break;
    }
    out.relabelled_quads = manifold_labels(t0, hex_patch);
  }
  // The boundary vertices between two patches (by their boundary quads' labels) go on the crease
  // of that pair, among three or more on their corner, when it is within an element h.  This
  // runs before the pillowing, so its thin sheet hexes are built on the moved vertices: moving
  // them afterwards (by up to h, across sheets a sixth of that thick) folded the sheets (plate
  // at 4,500 hexes: 35 inverted, against none unmoved).  After it, the same vertices carry the
  // same labels: they are tagged, and every boundary vertex keeps its labels for the optimizer.
  auto snap = [&](const HexTopology& t, bool move, GridHexMesh* tag) {
    std::vector<std::vector<int>> around(pts.size());
    for (const int q : t.boundary_faces)
      for (const int v : t.faces[q]) {
        auto& l = around[v];
        const int P = hex_patch[t.face_hex[q][0]];
        if (P >= 0 && std::find(l.begin(), l.end(), P) == l.end()) l.push_back(P);
      }
    long long n = 0;
    for (size_t v = 0; v < pts.size(); ++v) {
      if (!t.vertex_on_boundary[v]) continue;
      auto& L = around[v];
      std::sort(L.begin(), L.end());
      Eigen::Vector3d cp = pts[v];
      const char kind = L.size() >= 3 ? 2 : L.size() == 2 ? 1 : 0;
      const double dist = kind == 2   ? parts.closest_corner(L, pts[v], &cp)
                          : kind == 1 ? parts.closest_on_crease(L[0], L[1], pts[v], &cp)
                                      : std::numeric_limits<double>::infinity();
      if (tag) tag->labels.vertex_patches[v] = L;
      if (dist > h) continue;
      if (move) pts[v] = cp;
      if (tag) tag->feature[v] = kind;
      ++n;
    }
    return n;
  };
  {
    const HexTopology t0 = hex_topology(to_hex_mesh(pts, hexes));
    snap(t0, true, nullptr);
  }
  out.pillow_hexes = pillow_by_patch(patches, pts, hexes, hex_patch);
  out.mesh = to_hex_mesh(pts, hexes);
  const HexTopology t = hex_topology(out.mesh);
  out.on_surface.assign(pts.size(), 0);
  for (size_t v = 0; v < pts.size(); ++v) out.on_surface[v] = t.vertex_on_boundary[v];
  out.feature.assign(pts.size(), 0);
  out.labels.face_patch = patch;
  out.labels.count = patches;
  out.labels.vertex_patches.assign(pts.size(), {});
  out.feature_vertices = snap(t, false, &out);
}

}  // namespace

static Status extract_once(const TetMesh& tets, const TriMesh& surface, const GridParams& p, GridHexMesh& out,
                           StageStats* stats);

HexMesh to_hex_mesh(const std::vector<Eigen::Vector3d>& pts, const std::vector<std::array<int, 8>>& hexes) {
  HexMesh m;
  m.V.resize(static_cast<Eigen::Index>(pts.size()), 3);
  for (size_t i = 0; i < pts.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  m.H.resize(static_cast<Eigen::Index>(hexes.size()), 8);
  for (size_t e = 0; e < hexes.size(); ++e)
    for (int k = 0; k < 8; ++k) m.H(static_cast<Eigen::Index>(e), k) = hexes[e][k];
  return m;
}

bool manifold_vertex_block(int mask) {
  auto connected = [](int set) {
    if (set == 0) return true;
    int seen = set & -set, grow = seen;
    while (grow) {
      int next = 0;
      for (int b = 0; b < 8; ++b)
        if (grow >> b & 1)
          for (int axis = 0; axis < 3; ++axis) {
            const int nb = b ^ (1 << axis);
            if ((set >> nb & 1) && !(seen >> nb & 1)) next |= 1 << nb;
          }
      seen |= next;
      grow = next;
    }
    return seen == set;
  };
  return connected(mask) && connected(~mask & 0xff);
}

namespace {

// GridParams::split: every hex of out split into k^3.  A new vertex is on the surface when it
// lies on the boundary; one inside a boundary edge whose ends are on creases or corners is put on
// a crease (the optimizer drops the flag where no crease is near); with patch labels, a new
// boundary vertex takes the patches its coarse vertices share.
void split_grid_mesh(int k, GridHexMesh& out) {
  HexSplit split = split_hexes(out.mesh, k);
  const HexTopology topo = hex_topology(split.mesh);
  const size_t nv = static_cast<size_t>(split.mesh.V.rows()), coarse = out.on_surface.size();
  std::vector<char> on_surface(nv, 0), feature(nv, 0);
  std::vector<std::vector<int>> patches(out.labels.empty() ? 0 : nv);
  long long features = 0;
  for (size_t v = 0; v < nv; ++v) {
    const std::vector<int>& from = split.support[v];
    if (v < coarse) {
      on_surface[v] = out.on_surface[v];
      feature[v] = out.feature.empty() ? 0 : out.feature[v];
      if (!patches.empty()) patches[v] = out.labels.vertex_patches[v];
    } else if (topo.vertex_on_boundary[v]) {
      on_surface[v] = 1;
      if (!patches.empty()) {
        std::vector<int> shared = out.labels.vertex_patches[from[0]];
        for (size_t i = 1; i < from.size(); ++i) {
          const std::vector<int>& other = out.labels.vertex_patches[from[i]];
          std::vector<int> both;
          std::set_intersection(shared.begin(), shared.end(), other.begin(), other.end(), std::back_inserter(both));
          if (!both.empty()) shared = std::move(both);
        }
        patches[v] = std::move(shared);
        if (from.size() == 2 && patches[v].size() >= 2) feature[v] = 1;
      } else if (from.size() == 2 && !out.feature.empty() && out.feature[from[0]] > 0 && out.feature[from[1]] > 0) {
        feature[v] = 1;
      }
    }
    features += feature[v] > 0;
  }
  const long long cube = static_cast<long long>(k) * k * k;
  out.mesh = std::move(split.mesh);
  out.on_surface = std::move(on_surface);
  out.feature = std::move(feature);
  if (!patches.empty()) out.labels.vertex_patches = std::move(patches);
  out.core_hexes *= cube;
  out.padding_hexes *= cube;
  out.pillow_hexes *= cube;
  out.feature_vertices = features;
  out.h /= k;
}

}  // namespace

Status extract_grid(const TetMesh& tets, const TriMesh& surface, const GridParams& p, GridHexMesh& out,
                    StageStats* stats) {
  if (p.split < 1 || p.split > 8) return Status::error("grid extraction: split must be 1 to 8, not " + std::to_string(p.split));
  if (p.split > 1) {
    const double k = p.split;
    GridParams q = p;
    q.split = 1;
    // a coarse lattice's count moves in larger steps (whole shells of cells), and its
    // extractions are cheap
    q.count_corrections = std::max(p.count_corrections, 4);
    q.h = p.h * k;
    q.h_start = p.h_start * k;
    q.target_hexes = std::max<long long>(1, std::llround(static_cast<double>(p.target_hexes) / (k * k * k)));
    const Status s = extract_grid(tets, surface, q, out, stats);
    if (!s) return s;
    split_grid_mesh(p.split, out);
    if (stats) {
      const auto set = [&](const char* key, double value) {
        for (auto& [name, figure] : stats->figures)
          if (name == key) figure = value;
      };
      const Eigen::VectorXd sj = scaled_jacobian(out.mesh);
      set("min_sj", sj.minCoeff());
      set("inverted", static_cast<double>((sj.array() <= 0).count()));
      set("h", out.h);
      set("core_hexes", static_cast<double>(out.core_hexes));
      set("padding_hexes", static_cast<double>(out.padding_hexes));
      set("feature_vertices", static_cast<double>(out.feature_vertices));
      stats->add("split", k);
      stats->add("lattice_h", out.h * k);
    }
    return s;
  }
  const auto t0 = std::chrono::steady_clock::now();
  Status s = extract_once(tets, surface, p, out, stats);
  int corrections = 0;
  // h = (volume / N)^(1/3) fills the volume with N cells, but the padding adds a layer of hexes
  // over the core (bunny00 at 10,000: 11,681 hexes; the pillowing adds about another).  With a
  // count asked, the element size is corrected by (count / N)^(1/3) until the count is within
  // tol_hexes of N, count_corrections at most.  A correction that fails (a coarser core falling
  // apart: the knot at 10,500 asked) is tried once more at half its step, in the logarithm;
  // when that fails too, the last mesh that did not is kept.
  bool halved = false;
  for (int k = 0; k < p.count_corrections && s && p.h == 0; ++k) {
    const double ratio = static_cast<double>(out.mesh.H.rows()) / static_cast<double>(std::max<long long>(p.target_hexes, 1));
    if (std::abs(ratio - 1) <= p.tol_hexes) break;
    GridParams q = p;
    q.h = out.h * std::cbrt(ratio);
    GridHexMesh next;
    StageStats next_stats(stats ? stats->name : "");
    Status c = extract_once(tets, surface, q, next, stats ? &next_stats : nullptr);
    if (!c && !halved) {
      halved = true;
      q.h = out.h * std::pow(ratio, 1.0 / 6.0);
      next_stats = StageStats(next_stats.name);
      c = extract_once(tets, surface, q, next, stats ? &next_stats : nullptr);
    }
    if (!c) {
      if (stats) stats->warn("the hex count is left at " + std::to_string(out.mesh.H.rows()) + ": " + c.message());
      break;
    }
    out = std::move(next);
    if (stats) *stats = std::move(next_stats);
    ++corrections;
  }
  if (stats && s) {
    stats->add("h_corrections", corrections);
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return s;
}

static Status extract_once(const TetMesh& tets, const TriMesh& surface, const GridParams& p, GridHexMesh& out,
                           StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  out = GridHexMesh{};
  if (tets.T.rows() == 0 || surface.F.rows() == 0) return Status::error("grid extraction: empty volume");
  // principal axes of the volume (tet centroids weighted by volume)
  const Eigen::VectorXd vol = tet_volumes(tets);
  const double total = vol.sum();
  if (!(total > 0)) return Status::error("grid extraction: the volume is not positive");
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> cent(tets.T.rows());
  for (Eigen::Index t = 0; t < tets.T.rows(); ++t) {
    cent[t] = tet_centroid(tets, t);
    c += vol[t] * cent[t];
  }
  c /= total;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (Eigen::Index t = 0; t < tets.T.rows(); ++t) cov += vol[t] * (cent[t] - c) * (cent[t] - c).transpose();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (p.principal_axes) {
    R = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().rowwise().reverse();
    if (R.determinant() < 0) R.col(2) = -R.col(2);
  }
  Grid g;
  g.axes = R;
  // element size: the core plus padding holds about target_hexes elements of volume h^3
  g.h = p.h > 0         ? p.h
        : p.h_start > 0 ? p.h_start
                        : std::cbrt(total / static_cast<double>(std::max<long long>(p.target_hexes, 1)));
  const Eigen::MatrixX3d local = (tets.V.rowwise() - c.transpose()) * R;
  const Eigen::Vector3d lo = local.colwise().minCoeff().transpose(), hi = local.colwise().maxCoeff().transpose();
  for (int a = 0; a < 3; ++a) {
    g.n[a] = static_cast<int>(std::ceil((hi[a] - lo[a]) / g.h)) + 2;
    if (g.n[a] > 4000) return Status::error("grid extraction: element size too small for the volume");
  }
  const Eigen::Vector3d centre_local = 0.5 * (lo + hi) - 0.5 * g.h * Eigen::Vector3d(g.n[0], g.n[1], g.n[2]) +
                                       p.shift * g.h * Eigen::Vector3d::Ones();
  g.origin = c + R * centre_local;
  if (g.cells() > 50'000'000) return Status::error("grid extraction: more than 5e7 grid cells");
  // signed distance at each lattice vertex: + inside, in units of h
  const TetLocator locator(tets);
  const TriangleTree tree(surface.V, surface.F);
  const long long nlat = static_cast<long long>(g.n[0] + 1) * (g.n[1] + 1) * (g.n[2] + 1);
  std::vector<float> sd(nlat);
  for (int k = 0; k <= g.n[2]; ++k)
    for (int j = 0; j <= g.n[1]; ++j)
      for (int i = 0; i <= g.n[0]; ++i) {
        const Eigen::Vector3d x = g.point(i, j, k);
        const bool inside = locator.contains(x);
        const double d = std::sqrt(tree.squared_distance(x)) / g.h;
        sd[g.vertex(i, j, k)] = static_cast<float>(inside ? d : -d);
      }
  // the core: cells whose corners are all at least core_offset inside
  std::vector<char> core(g.cells(), 0);
  auto cell_depth = [&](int i, int j, int k) {
    float m = 1e30f;
    for (const auto& o : kLatticeCorner) m = std::min(m, sd[g.vertex(i + o[0], j + o[1], k + o[2])]);
    return m;
  };
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) core[g.cell(i, j, k)] = cell_depth(i, j, k) >= p.core_offset;
  // A cell whose corners all lie inside can still straddle a thin gap of the outside (the wedge
  // between the bunny's paw and chin, two tubes of the knot passing within an element): then a
  // segment between two of its corners (an edge, a face or body diagonal) crosses the surface.
  // Such a cell is cut: it is not core, and the manifold repair takes it only when no other cell
  // of the block will do.  Only cells with a corner within sqrt(3) h of the surface can be cut.
  // whether a segment between two corners of cell (i, j, k) whose signed distances both exceed
  // `above` crosses the surface
  const auto crosses_surface = [&](int i, int j, int k, float above) {
    for (int a = 0; a < 8; ++a)
      for (int b = a + 1; b < 8; ++b) {
        const auto& ca = kLatticeCorner[a];
        const auto& cb = kLatticeCorner[b];
        if (sd[g.vertex(i + ca[0], j + ca[1], k + ca[2])] <= above || sd[g.vertex(i + cb[0], j + cb[1], k + cb[2])] <= above) continue;
        const Eigen::Vector3d xa = g.point(i + ca[0], j + ca[1], k + ca[2]);
        const Eigen::Vector3d d = g.point(i + cb[0], j + cb[1], k + cb[2]) - xa;
        if (tree.ray_hit(xa, d.normalized(), d.norm()) > 0) return true;
      }
    return false;
  };
  std::vector<char> cut(g.cells(), 0);
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const long long c0 = g.cell(i, j, k);
        const float depth = cell_depth(i, j, k);
        if (depth < 0 || depth > 1.74f) continue;
        cut[c0] = crosses_surface(i, j, k, -std::numeric_limits<float>::infinity());
        if (cut[c0] && core[c0]) {
          core[c0] = 0;
          ++out.cut_cells;
        }
      }
  // Closing the core's concave steps (GridParams::fill_outside).  Each round looks at the core
  // as the round before left it, so the order of the cells does not matter.
  if (p.fill_outside >= 0) {
    for (int round = 0; round < 3; ++round) {
      std::vector<char> next = core;
      long long added = 0;
      for (int k = 1; k + 1 < g.n[2]; ++k)
        for (int j = 1; j + 1 < g.n[1]; ++j)
          for (int i = 1; i + 1 < g.n[0]; ++i) {
            const long long c0 = g.cell(i, j, k);
            if (core[c0] || cell_depth(i, j, k) < -p.fill_outside) continue;
            const int neighbours = core[g.cell(i - 1, j, k)] + core[g.cell(i + 1, j, k)] + core[g.cell(i, j - 1, k)] +
                                   core[g.cell(i, j + 1, k)] + core[g.cell(i, j, k - 1)] + core[g.cell(i, j, k + 1)];
            if (neighbours < 3 || crosses_surface(i, j, k, 0.f)) continue;  // a gap between inside corners
            next[c0] = 1;
            ++added;
          }
      core.swap(next);
      out.filled_cells += added;
      if (added == 0) break;
    }
  }
  // manifold repair: at every lattice vertex whose 2x2x2 block is non-manifold, add the missing
  // cell of that block lying deepest inside; repeat until no vertex needs it
  for (int round = 0;; ++round) {
    long long changed = 0;
    for (int k = 1; k < g.n[2]; ++k)
      for (int j = 1; j < g.n[1]; ++j)
        for (int i = 1; i < g.n[0]; ++i) {
          int mask = 0;
          for (int b = 0; b < 8; ++b)
            if (core[g.cell(i - 1 + (b & 1), j - 1 + (b >> 1 & 1), k - 1 + (b >> 2 & 1))]) mask |= 1 << b;
          if (manifold_vertex_block(mask)) continue;
          int best = -1;
          float depth = -1e30f;
          for (int b = 0; b < 8; ++b) {
            if (mask >> b & 1) continue;
            const long long cb = g.cell(i - 1 + (b & 1), j - 1 + (b >> 1 & 1), k - 1 + (b >> 2 & 1));
            const float d = cell_depth(i - 1 + (b & 1), j - 1 + (b >> 1 & 1), k - 1 + (b >> 2 & 1)) - (cut[cb] ? 1e6f : 0.f);
            if (d > depth) {
              depth = d;
              best = b;
            }
          }
          core[g.cell(i - 1 + (best & 1), j - 1 + (best >> 1 & 1), k - 1 + (best >> 2 & 1))] = 1;
          ++changed;
        }
    out.repaired_cells += changed;
    if (changed == 0) break;
    if (round + 1 >= p.max_repair_rounds)
      return Status::error("grid extraction: the core could not be made manifold in " + std::to_string(p.max_repair_rounds) + " rounds");
  }
  // Only the largest face-connected part of the core is kept: a thin part (a tusk, a tail) can
  // leave a few cells cut off from the rest, which padding turns into a floating blob (elephant
  // at 5,600 hexes: blocks of 51 and 7 hexes, each adding six rigid modes to the free body).
  {
    std::vector<int> comp(g.cells(), -1);
    std::vector<long long> size;
    for (long long c0 = 0; c0 < g.cells(); ++c0) {
      if (!core[c0] || comp[c0] >= 0) continue;
      const int id = static_cast<int>(size.size());
      size.push_back(0);
      std::vector<long long> stack{c0};
      comp[c0] = id;
      while (!stack.empty()) {
        const long long c = stack.back();
        stack.pop_back();
        ++size[id];
        const int i = static_cast<int>(c % g.n[0]), j = static_cast<int>(c / g.n[0] % g.n[1]),
                  k = static_cast<int>(c / (static_cast<long long>(g.n[0]) * g.n[1]));
        const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
        for (const auto& q : nb) {
          if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= g.n[0] || q[1] >= g.n[1] || q[2] >= g.n[2]) continue;
          const long long d = g.cell(q[0], q[1], q[2]);
          if (core[d] && comp[d] < 0) {
            comp[d] = id;
            stack.push_back(d);
          }
        }
      }
    }
    if (size.size() > 1) {
      const int keep = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
      // Dropping more than a tenth of the core would be a silently wrong mesh, not a repair
      // (knot.off at 10,000 hexes unmagnified: 4,690 of 6,254 cells lay apart, 388 per mille).
      long long total = 0;
      for (const long long n : size) total += n;
      if (size[keep] < 0.9 * total) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "grid extraction: at h = %.4g the core falls into %zu parts, the largest holding %.0f%% of its "
                      "cells: parts of the volume are thinner than about two elements (ask for more hexes, or "
                      "magnify them)",
                      g.h, size.size(), 100.0 * size[keep] / total);
        return Status::error(buf);
      }
      for (long long c = 0; c < g.cells(); ++c)
        if (core[c] && comp[c] != keep) {
          core[c] = 0;
          ++out.detached_cells;
        }
    }
  }
  // core hexes on the lattice vertices they use
  std::unordered_map<long long, int> vid;
  std::vector<Eigen::Vector3d> pts;
  std::vector<std::array<int, 8>> hexes;
  std::vector<float> depth;  // sd of each point
  auto lattice = [&](int i, int j, int k) {
    const long long key = g.vertex(i, j, k);
    auto [it, fresh] = vid.emplace(key, static_cast<int>(pts.size()));
    if (fresh) {
      pts.push_back(g.point(i, j, k));
      depth.push_back(sd[key]);
    }
    return it->second;
  };
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        if (!core[g.cell(i, j, k)]) continue;
        std::array<int, 8> h;
        for (int c8 = 0; c8 < 8; ++c8) h[c8] = lattice(i + kLatticeCorner[c8][0], j + kLatticeCorner[c8][1], k + kLatticeCorner[c8][2]);
        hexes.push_back(h);
      }
  if (hexes.empty()) return Status::error("grid extraction: no grid cell lies inside the volume (element size too large)");
  out.core_hexes = static_cast<long long>(hexes.size());
  // padding: each boundary quad of the core and its projection on the surface make one hex
  const HexTopology topo = hex_topology(to_hex_mesh(pts, hexes));
  // Outer vertex of each core boundary vertex: where the ray along the core surface's normal
  // there (mean of its boundary quads' normals, smoothed once over the boundary) meets the
  // surface.  Closest points instead piled several core vertices onto one surface point in thin
  // and curved parts (276 of 10,752 hexes inverted on bunny00).
  std::map<int, Eigen::Vector3d> normal;
  std::map<int, std::vector<int>> ring;
  std::map<int, int> dirs;  // bit 2 axis + (sign > 0): the lattice directions of its boundary quads
  for (size_t q = 0; q < topo.faces.size(); ++q) {
    if (topo.face_hex[q][1] >= 0) continue;
    const auto& f = topo.faces[q];
    const Eigen::Vector3d nq = (pts[f[2]] - pts[f[0]]).cross(pts[f[3]] - pts[f[1]]);
    const Eigen::Vector3d nl = R.transpose() * nq;
    int axis = 0;
    nl.cwiseAbs().maxCoeff(&axis);
    for (int k = 0; k < 4; ++k) {
      auto [it, fresh] = normal.emplace(f[k], Eigen::Vector3d::Zero());
      it->second += nq;
      ring[f[k]].push_back(f[(k + 1) % 4]);
      dirs[f[k]] |= 1 << (2 * axis + (nl[axis] > 0));
    }
  }
  std::map<int, Eigen::Vector3d> smooth;
  for (const auto& [v, n] : normal) {
    Eigen::Vector3d s = n.normalized();
    for (int w : ring[v]) s += normal[w].normalized();
    smooth[v] = s.normalized();
  }
  // after the closing, no padding hex thinner than core_offset where a filled cell reaches out
  if (p.fill_outside >= 0)
    for (const auto& [v, n] : smooth)
      if (depth[v] < p.core_offset) {
        pts[v] -= (p.core_offset - depth[v]) * g.h * n;
        ++out.pulled_in;
      }
  const FeatureEdges creases(surface);
  std::map<int, int> projected;  // core boundary vertex -> its outer vertex
  std::map<int, char> feature_of;  // outer vertex -> 1 crease, 2 corner
  long long by_ray = 0;
  for (const auto& [v, n] : smooth) {
    projected[v] = static_cast<int>(pts.size());
    // an edge or corner of the core: the parallelogram (box) of its rays along the quad normals
    const int m = dirs[v];
    const int count = __builtin_popcount(static_cast<unsigned>(m));
    const bool opposite = (m & (m >> 1) & 0x15) != 0;
    if (count >= 2 && !opposite) {
      // each ray must meet a face looking back along it (within 37 degrees: a box-like side, not
      // a curved or far part), and the completed point must lie within h/4 of a crease
      // (corner) of the surface, where it goes
      Eigen::Vector3d x = pts[v];
      bool hit = true;
      for (int b = 0; b < 6 && hit; ++b) {
        if (!(m >> b & 1)) continue;
        const Eigen::Vector3d d = (b & 1 ? 1.0 : -1.0) * R.col(b / 2);
        int face = -1;
        const double t = tree.ray_hit(pts[v], d, 4 * g.h, &face);
        hit = t > 0 && triangle_normal(surface.V, surface.F, face).dot(d) > 0.8;
        x += t * d;
      }
      Eigen::Vector3d cp;
      const double near = count == 2 ? creases.closest(x, &cp) : creases.closest_corner(x, &cp);
      if (hit && near <= 0.25 * g.h) {
        pts.push_back(cp);
        feature_of[projected[v]] = count == 2 ? 1 : 2;
        continue;
      }
    }
    const double t = tree.ray_hit(pts[v], n, 4 * g.h);
    Eigen::Vector3d x;
    if (t > 0) {
      x = pts[v] + t * n;
      ++by_ray;
    } else {
      tree.squared_distance(pts[v], &x);
    }
    pts.push_back(x);
  }
  for (size_t q = 0; q < topo.faces.size(); ++q) {
    if (topo.face_hex[q][1] >= 0) continue;
    std::array<int, 8> h;
    const auto& f = topo.faces[q];  // outward from the core
    for (int k = 0; k < 4; ++k) {
      h[k] = f[k];
      h[k + 4] = projected[f[k]];
    }
    hexes.push_back(h);
  }
  out.padding_hexes = static_cast<long long>(hexes.size()) - out.core_hexes;
  int patches = 0;
  const std::vector<int> patch = p.pillow_patches ? surface_patches(surface, kCreaseAngleDeg, patches) : std::vector<int>{};
  if (patches > 1) {
    pillow_padding(surface, tree, patch, patches, out.core_hexes, g.h, pts, hexes, out);
  } else {
    out.mesh = to_hex_mesh(pts, hexes);
    out.on_surface.assign(pts.size(), 0);
    for (const auto& [core_v, proj] : projected) out.on_surface[proj] = 1;
    out.feature.assign(pts.size(), 0);
    for (const auto& [v, kind] : feature_of) out.feature[v] = kind;
    out.feature_vertices = static_cast<long long>(feature_of.size());
  }
  out.h = g.h;
  if (stats) {
    const Eigen::VectorXd sj = scaled_jacobian(out.mesh);
    stats->add("min_sj", sj.minCoeff());
    stats->add("inverted", static_cast<double>((sj.array() <= 0).count()));
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->add("h", g.h);
    stats->add("grid_cells", static_cast<double>(g.cells()));
    stats->add("core_hexes", static_cast<double>(out.core_hexes));
    stats->add("padding_hexes", static_cast<double>(out.padding_hexes));
    stats->add("repaired_cells", static_cast<double>(out.repaired_cells));
    stats->add("outer_by_ray", static_cast<double>(by_ray));
    stats->add("detached_cells", static_cast<double>(out.detached_cells));
    stats->add("cut_cells", static_cast<double>(out.cut_cells));
    stats->add("feature_vertices", static_cast<double>(out.feature_vertices));
    stats->add("pillow_hexes", static_cast<double>(out.pillow_hexes));
    if (p.pillow_patches) stats->add("relabelled_quads", static_cast<double>(out.relabelled_quads));
    if (p.fill_outside >= 0) {
      stats->add("filled_cells", static_cast<double>(out.filled_cells));
      stats->add("pulled_in", static_cast<double>(out.pulled_in));
    }
  }
  return {};
}

}  // namespace hexmag
