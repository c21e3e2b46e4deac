#include "hexmag/surface_check.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <queue>

#include "adapters/cgal_adapters.h"
#include "hexmag/aabb.h"
#include "hexmag/io.h"

namespace hexmag {
namespace {

struct HalfEdge {
  uint64_t key;  // undirected edge (min << 32 | max)
  int face;
  int corner;    // the edge runs F(face, corner) -> F(face, corner + 1)
  bool forward;  // F(face, corner) < F(face, corner + 1)
};

uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

int find_root(std::vector<int>& p, int x) {
  while (p[x] != x) x = p[x] = p[p[x]];
  return x;
}

std::string plural(long long n, const char* what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

}  // namespace

Status check_surface(const std::string& name, TriMesh& surf, const SurfaceCheckParams& params,
                     SurfaceReport* report_out, StageStats* stats) {
  SurfaceReport r;
  r.vertices = surf.V.rows();
  r.faces = surf.F.rows();
  if (r.vertices == 0 || r.faces == 0) return Status::error(name + ": empty surface");
  const int nv = static_cast<int>(surf.V.rows());
  for (Eigen::Index f = 0; f < surf.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (surf.F(f, k) < 0 || surf.F(f, k) >= nv)
        return Status::error(name + ": face " + std::to_string(f) + " has a vertex index out of range");

  // Unreferenced vertices: removed, since every surface vertex must become a mesh vertex.
  std::vector<int> remap(nv, -1);
  for (Eigen::Index f = 0; f < surf.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) remap[surf.F(f, k)] = 0;
  int used = 0;
  for (int& m : remap)
    if (m == 0) m = used++;
  r.unreferenced_vertices = nv - used;
  if (used < nv) {
    Eigen::MatrixX3d V(used, 3);
    for (int i = 0; i < nv; ++i)
      if (remap[i] >= 0) V.row(remap[i]) = surf.V.row(i);
    surf.V = std::move(V);
    for (Eigen::Index f = 0; f < surf.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) surf.F(f, k) = remap[surf.F(f, k)];
    if (stats) stats->warn(name + ": removed " + plural(r.unreferenced_vertices, "unreferenced vertex"));
  }

  std::vector<std::string> problems;
  for (Eigen::Index i = 0; i < surf.V.rows(); ++i)
    if (!surf.V.row(i).allFinite()) ++r.nonfinite_vertices;
  if (r.nonfinite_vertices > 0) {
    if (report_out) *report_out = r;
    return Status::error(name + ": " + plural(r.nonfinite_vertices, "vertex") +
                         " with NaN or infinite coordinates");
  }
  r.bbox_diag = (surf.V.colwise().maxCoeff() - surf.V.colwise().minCoeff()).norm();
  const double min_area = params.degenerate_area_rel * r.bbox_diag * r.bbox_diag;
  for (Eigen::Index f = 0; f < surf.F.rows(); ++f) {
    const int a = surf.F(f, 0), b = surf.F(f, 1), c = surf.F(f, 2);
    const Eigen::Vector3d n =
        (surf.V.row(b) - surf.V.row(a)).cross(surf.V.row(c) - surf.V.row(a)).transpose();
    const double area = 0.5 * n.norm();
    r.area += area;
    if (a == b || b == c || a == c || !(area > min_area)) ++r.degenerate_faces;
  }
  if (r.bbox_diag <= 0) problems.push_back("all vertices coincide");
  if (r.degenerate_faces > 0)
    problems.push_back(plural(r.degenerate_faces, "degenerate face") +
                       " (repeated corner or zero area)");

  // Edge incidences.
  const int nf = static_cast<int>(surf.F.rows());
  std::vector<HalfEdge> he;
  he.reserve(3 * static_cast<size_t>(nf));
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = surf.F(f, k), b = surf.F(f, (k + 1) % 3);
      he.push_back({edge_key(a, b), f, k, a < b});
    }
  std::sort(he.begin(), he.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.key != y.key ? x.key < y.key : x.face < y.face;
  });
  // Pairs of faces across manifold edges, with whether they agree in orientation.
  struct Adj {
    int f, g;
    bool consistent;
  };
  std::vector<Adj> adj;
  for (size_t i = 0; i < he.size();) {
    size_t j = i;
    while (j < he.size() && he[j].key == he[i].key) ++j;
    const size_t n = j - i;
    if (n == 1) ++r.border_edges;
    if (n > 2) ++r.nonmanifold_edges;
    if (n == 2) adj.push_back({he[i].face, he[i + 1].face, he[i].forward != he[i + 1].forward});
    i = j;
  }
  if (r.border_edges > 0)
    problems.push_back("not closed: " + plural(r.border_edges, "border edge"));
  if (r.nonmanifold_edges > 0)
    problems.push_back(plural(r.nonmanifold_edges, "non-manifold edge") + " (more than 2 faces)");

  if (r.border_edges == 0 && r.nonmanifold_edges == 0) {
    // Non-manifold vertices: the faces around a vertex must form one fan.  Count, per vertex, the
    // fans by union-find over face pairs that share an edge through the vertex.
    std::vector<int> parent(nf);
    std::iota(parent.begin(), parent.end(), 0);
    std::vector<std::vector<int>> vfaces(surf.V.rows());
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) vfaces[surf.F(f, k)].push_back(f);
    std::vector<std::vector<std::pair<int, int>>> vadj(surf.V.rows());
    for (const Adj& a : adj)
      for (int k = 0; k < 3; ++k) {
        const int v = surf.F(a.f, k);
        for (int m = 0; m < 3; ++m)
          if (surf.F(a.g, m) == v) vadj[v].push_back({a.f, a.g});
      }
    for (Eigen::Index v = 0; v < surf.V.rows(); ++v) {
      for (int f : vfaces[v]) parent[f] = f;
      for (auto [f, g] : vadj[v]) parent[find_root(parent, f)] = find_root(parent, g);
      int fans = 0;
      for (int f : vfaces[v]) fans += find_root(parent, f) == f;
      if (fans > 1) ++r.nonmanifold_vertices;
    }
    if (r.nonmanifold_vertices > 0)
      problems.push_back(plural(r.nonmanifold_vertices, "non-manifold vertex") +
                         " (faces around it form several fans)");
  }

  // Components and orientation: breadth-first over manifold edges, flipping faces that disagree.
  std::vector<std::vector<std::pair<int, bool>>> nb(nf);
  for (const Adj& a : adj) {
    nb[a.f].push_back({a.g, a.consistent});
    nb[a.g].push_back({a.f, a.consistent});
  }
  std::vector<int> comp(nf, -1);
  std::vector<char> flip(nf, 0);
  bool orientable = true;
  for (int s = 0; s < nf; ++s) {
    if (comp[s] >= 0) continue;
    const int c = static_cast<int>(r.components++);
    std::queue<int> q;
    q.push(s);
    comp[s] = c;
    while (!q.empty()) {
      const int f = q.front();
      q.pop();
      for (auto [g, consistent] : nb[f]) {
        const char want = consistent ? flip[f] : !flip[f];
        if (comp[g] < 0) {
          comp[g] = c;
          flip[g] = want;
          q.push(g);
        } else if (flip[g] != want) {
          orientable = false;
        }
      }
    }
  }
  if (r.components > 1 && !params.allow_components)
    problems.push_back(std::to_string(r.components) + " components (one solid expected)");
  if (!orientable) problems.push_back("not orientable");

  if (!problems.empty()) {
    std::string msg = name + ": ";
    for (size_t i = 0; i < problems.size(); ++i) msg += (i ? "; " : "") + problems[i];
    if (report_out) *report_out = r;
    return Status::error(msg);
  }

  r.genus = surface_genus(surf.F);
  // Make each component outward: consistent first, then by the sign of its enclosed volume.
  std::vector<double> comp_volume(r.components, 0.0);
  for (int f = 0; f < nf; ++f) {
    if (flip[f]) std::swap(surf.F(f, 1), surf.F(f, 2));
    const Eigen::Vector3d a = surf.V.row(surf.F(f, 0)), b = surf.V.row(surf.F(f, 1)),
                          c = surf.V.row(surf.F(f, 2));
    comp_volume[comp[f]] += a.dot(b.cross(c)) / 6.0;
  }
  long long flipped = std::count(flip.begin(), flip.end(), 1);
  for (int f = 0; f < nf; ++f)
    if (comp_volume[comp[f]] < 0) {
      std::swap(surf.F(f, 1), surf.F(f, 2));
      flipped += flip[f] ? -1 : 1;
    }
  r.flipped_faces = flipped;
  for (double v : comp_volume) r.volume += std::abs(v);
  if (flipped > 0) {
    if (!params.fix_orientation) {
      if (report_out) *report_out = r;
      return Status::error(name + ": " + plural(flipped, "face") + " oriented inward");
    }
    if (stats) stats->warn(name + ": re-oriented " + plural(flipped, "face") + " to face outward");
  }

  if (params.self_intersections) {
    r.self_intersecting_pairs = cgal::self_intersecting_pairs(surf, 1000);
    if (r.self_intersecting_pairs > 0) {
      if (report_out) *report_out = r;
      return Status::error(name + ": self-intersecting: " +
                           (r.self_intersecting_pairs >= 1000
                                ? std::string("at least 1000 face pairs")
                                : plural(r.self_intersecting_pairs, "face pair")) +
                           " intersect");
    }
  }
  if (report_out) *report_out = r;
  return {};
}

Status load_surface(const std::string& path, TriMesh& surf, const SurfaceCheckParams& params,
                    SurfaceReport* report, StageStats* stats) {
  Status s = read_surface(path, surf, stats);
  if (!s) return s;
  return check_surface(path, surf, params, report, stats);
}

}  // namespace hexmag
