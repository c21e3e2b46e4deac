#include "hexmag/segment.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "adapters/cgal_adapters.h"
#include "hexmag/aabb.h"
#include "hexmag/quality.h"
#include "hexmag/surface_check.h"

namespace hexmag {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Eigen::Vector3d face_centre(const TriMesh& m, Eigen::Index f) {
  return ((m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))) / 3).transpose();
}

int find_root(std::vector<int>& p, int x) {
  while (p[x] != x) x = p[x] = p[p[x]];
  return x;
}

// Skeleton parts of coherent thickness: skeleton edges are taken in increasing order of the
// radius ratio of their end nodes, and each joins its two clusters while their mean radii (weighted
// by the surface vertices each node carries) differ by less than max_ratio (Kruskal-style
// agglomeration along the skeleton).  Plain branch decomposition is not enough: a sphere with a
// cylinder has a skeleton without a junction, one path whose radius jumps from 1 to 0.15.
std::vector<int> skeleton_clusters(const cgal::SkeletonGraph& sk, const Eigen::VectorXd& node_sum,
                                   const Eigen::VectorXd& node_cnt, double max_ratio) {
  const int n = static_cast<int>(sk.points.rows());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<double> sum(node_sum.data(), node_sum.data() + n), cnt(node_cnt.data(), node_cnt.data() + n);
  auto mean = [&](int r) { return cnt[r] > 0 ? sum[r] / cnt[r] : -1.0; };
  auto ratio = [](double a, double b) {
    if (a < 0 || b < 0) return 1.0;  // a node that carries no vertex joins anything
    return std::max(a, b) / std::max(1e-300, std::min(a, b));
  };
  std::vector<std::pair<double, int>> order;
  for (size_t e = 0; e < sk.edges.size(); ++e) {
    const auto& ed = sk.edges[e];
    order.emplace_back(ratio(mean(ed[0]), mean(ed[1])), static_cast<int>(e));
  }
  std::sort(order.begin(), order.end());
  for (const auto& [r0, e] : order) {
    const int a = find_root(parent, sk.edges[e][0]), b = find_root(parent, sk.edges[e][1]);
    if (a == b || ratio(mean(a), mean(b)) >= max_ratio) continue;
    parent[a] = b;
    sum[b] += sum[a];
    cnt[b] += cnt[a];
  }
  std::vector<int> label(n);
  for (int i = 0; i < n; ++i) label[i] = find_root(parent, i);
  return label;
}

struct Region {
  double medial_sum = 0;  // sum of face medial sizes
  long long faces = 0;
  double area = 0;
  double size() const { return faces ? medial_sum / faces : 0.0; }
};

// Face adjacency across edges: (face, face) pairs, each edge once.
std::vector<std::array<int, 2>> face_pairs(const TriMesh& m) {
  std::map<std::pair<int, int>, int> first;
  std::vector<std::array<int, 2>> pairs;
  for (int f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      if (a > b) std::swap(a, b);
      auto [it, inserted] = first.emplace(std::make_pair(a, b), f);
      if (!inserted) pairs.push_back({it->second, f});
    }
  return pairs;
}

// Chains of boundary edges (directed as in the faces of segment a) between segments a and b.
std::vector<std::vector<int>> boundary_chains(const TriMesh& m, const Eigen::VectorXi& label, int a, int b,
                                              const std::vector<std::array<int, 2>>& pairs) {
  std::map<int, int> next;  // directed edge u -> v of a face of a
  for (const auto& p : pairs) {
    int f = p[0], g = p[1];
    if (label[f] == b && label[g] == a) std::swap(f, g);
    if (label[f] != a || label[g] != b) continue;
    for (int k = 0; k < 3; ++k) {
      const int u = m.F(f, k), v = m.F(f, (k + 1) % 3);
      for (int j = 0; j < 3; ++j)
        if (m.F(g, j) == v && m.F(g, (j + 1) % 3) == u) next[u] = v;
    }
  }
  std::set<int> has_prev;
  for (auto [u, v] : next) has_prev.insert(v);
  std::vector<std::vector<int>> chains;
  std::set<int> used;
  auto walk = [&](int s) {
    std::vector<int> c{s};
    used.insert(s);
    int u = s;
    while (next.count(u)) {
      const int v = next[u];
      if (v == s || used.count(v)) break;
      c.push_back(v);
      used.insert(v);
      u = v;
    }
    chains.push_back(c);
  };
  for (auto [u, v] : next)  // open chains first, from their starts
    if (!has_prev.count(u) && !used.count(u)) walk(u);
  for (auto [u, v] : next)
    if (!used.count(u)) walk(u);
  return chains;
}

// Raises by one the level of every input face within `edge` of a face whose farthest sample
// is over `tol` from the working surface (far: per face), up to max_level.
// @return whether any level rose
bool refine_levels(const TriMesh& surf, const std::vector<double>& far, double tol, double edge, int max_level,
                   std::vector<int>& level) {
  std::vector<Eigen::Vector3d> centre(surf.F.rows());
  for (Eigen::Index f = 0; f < surf.F.rows(); ++f)
    centre[f] = (surf.V.row(surf.F(f, 0)) + surf.V.row(surf.F(f, 1)) + surf.V.row(surf.F(f, 2))).transpose() / 3;
  // the missed faces' centres hashed in cells of size `edge`
  auto key = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d c = (x / edge).array().floor();
    return std::array<long long, 3>{static_cast<long long>(c[0]), static_cast<long long>(c[1]), static_cast<long long>(c[2])};
  };
  std::map<std::array<long long, 3>, std::vector<int>> cells;
  for (Eigen::Index f = 0; f < surf.F.rows(); ++f)
    if (far[f] > tol) cells[key(centre[f])].push_back(static_cast<int>(f));
  if (cells.empty()) return false;
  std::vector<int> next = level;
  bool rose = false;
  for (Eigen::Index f = 0; f < surf.F.rows(); ++f) {
    if (level[f] >= max_level) continue;
    const auto k = key(centre[f]);
    bool near = false;
    for (long long a = -1; a <= 1 && !near; ++a)
      for (long long b = -1; b <= 1 && !near; ++b)
        for (long long c = -1; c <= 1 && !near; ++c) {
          const auto it = cells.find({k[0] + a, k[1] + b, k[2] + c});
          if (it == cells.end()) continue;
          for (const int g : it->second)
            if ((centre[g] - centre[f]).norm() <= edge) {
              near = true;
              break;
            }
        }
    if (near) {
      next[f] = level[f] + 1;
      rose = true;
    }
  }
  level = std::move(next);
  return rose;
}

}  // namespace

Status segment_surface(const TriMesh& surf, const SegmentParams& p, Segmentation& out, StageStats* stats) {
  if (surf.F.rows() == 0) return Status::error("segmentation: empty surface");
  if (p.target_faces < 0 || p.merge_ratio < 1 || p.min_scale < 1 || p.max_scale < 1)
    return Status::error("segmentation: bad parameters (target_faces >= 0, ratios >= 1)");
  out = Segmentation{};
  auto t0 = std::chrono::steady_clock::now();
  // 1. Working resolution.
  double remesh_miss_before = 0, remesh_miss = 0;  // input -> working surface, of the diagonal
  int remesh_passes = 0, remesh_level = 0;
  double edge = 0;         // of the working surface
  bool remeshed = false;   // the working surface is not the input
  if (p.target_faces > 0) {
    double area = 0;
    for (Eigen::Index f = 0; f < surf.F.rows(); ++f)
      area += 0.5 * (surf.V.row(surf.F(f, 1)) - surf.V.row(surf.F(f, 0)))
                        .cross(surf.V.row(surf.F(f, 2)) - surf.V.row(surf.F(f, 0)))
                        .norm();
    edge = std::sqrt(4 * area / (std::sqrt(3.0) * p.target_faces));
    Status s = cgal::isotropic_remesh(surf, edge, p.feature_angle_deg, p.remesh_iterations, out.surface);
    if (!s) return s;
    remeshed = true;
    SurfaceCheckParams cp;
    cp.self_intersections = false;
    s = check_surface("remeshed surface", out.surface, cp);
    if (!s) return Status::error("segmentation: remeshing broke the surface: " + s.message());
    const long long crossing = cgal::self_intersecting_pairs(out.surface, 1000);
    if (crossing > 0) {
      const std::string what = "remeshing to " + std::to_string(p.target_faces) + " faces made the surface intersect itself (" +
                               std::to_string(crossing) + " face pairs, where parts lie closer than an edge)";
      if (surf.F.rows() > p.keep_input_faces)
        return Status::error("segmentation: " + what + "; the input's " + std::to_string(surf.F.rows()) +
                             " faces are too many to keep: try another --faces, or --faces 0");
      if (stats) stats->warn(what + ": the input's " + std::to_string(surf.F.rows()) + " faces are the working surface");
      out.surface = surf;
      remeshed = false;
    }
  } else {
    out.surface = surf;
  }
  // The fitting surface: the input remeshed again with finer edges where the working surface
  // misses it.  The segmentation stays on the working surface (its skeleton and ROIs change
  // with the resolution: bunny00 uniform at 32,000 faces has no ROI).
  if (remeshed && p.remesh_tolerance_rel > 0 && p.remesh_max_level > 0) {
    const double diag = (surf.V.colwise().maxCoeff() - surf.V.colwise().minCoeff()).norm();
    const double spacing = std::min(0.25 * edge, 2e-3 * diag), tol = p.remesh_tolerance_rel * diag;
    std::vector<int> level(surf.F.rows(), 0);
    const TriMesh* current = &out.surface;
    // each pass measures the surface made last, then refines where it misses
    for (int pass = 0;; ++pass) {
      std::vector<double> far;
      const double miss = hausdorff_distance(surf, *current, spacing, nullptr, &far).first;
      if (pass == 0) remesh_miss_before = miss / diag;
      remesh_miss = miss / diag;
      if (pass == p.remesh_max_level || miss <= tol || !refine_levels(surf, far, tol, edge, p.remesh_max_level, level))
        break;
      Status s = cgal::isotropic_remesh(surf, edge, p.feature_angle_deg, p.remesh_iterations, out.fit_surface, level);
      if (!s) return Status::error("segmentation: the fitting surface: " + s.message());
      current = &out.fit_surface;
      ++remesh_passes;
      remesh_level = *std::max_element(level.begin(), level.end());
    }
    // no closer (the miss on a crease, which the levels do not move): no fitting surface
    if (remesh_passes > 0 && remesh_miss >= remesh_miss_before) {
      out.fit_surface = TriMesh{};
      remesh_passes = 0;
    }
  }
  const double t_remesh = seconds_since(t0);
  // 2. Skeleton and medial sizes.
  t0 = std::chrono::steady_clock::now();
  cgal::SkeletonGraph sk;
  Status s = cgal::mcf_skeleton(out.surface, p.medially_centered, sk);
  if (!s) return Status::error("segmentation: " + s.message());
  const double t_skel = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  const TriMesh& m = out.surface;
  const int nv = static_cast<int>(m.V.rows()), nf = static_cast<int>(m.F.rows());
  out.vertex_medial.resize(nv);
  Eigen::VectorXd node_sum = Eigen::VectorXd::Zero(sk.points.rows()), node_cnt = node_sum;
  for (int v = 0; v < nv; ++v) {
    const int n = sk.vertex_node[v];
    out.vertex_medial[v] = (m.V.row(v) - sk.points.row(n)).norm();
    node_sum[n] += out.vertex_medial[v];
    node_cnt[n] += 1;
  }
  out.face_medial.resize(nf);
  for (int f = 0; f < nf; ++f)
    out.face_medial[f] = (out.vertex_medial[m.F(f, 0)] + out.vertex_medial[m.F(f, 1)] + out.vertex_medial[m.F(f, 2)]) / 3;
  // 3. Skeleton clusters carried to the faces (majority of the corners; ties to the first corner).
  const std::vector<int> branch = skeleton_clusters(sk, node_sum, node_cnt, p.merge_ratio);
  std::vector<int> face_branch(nf);
  for (int f = 0; f < nf; ++f) {
    const int a = branch[sk.vertex_node[m.F(f, 0)]], b = branch[sk.vertex_node[m.F(f, 1)]],
              c = branch[sk.vertex_node[m.F(f, 2)]];
    face_branch[f] = (b == c && a != b) ? b : a;
  }
  // 4. Regions: edge-connected faces of one branch; then merge similar or tiny neighbours.
  const auto pairs = face_pairs(m);
  std::vector<int> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& pr : pairs)
    if (face_branch[pr[0]] == face_branch[pr[1]]) parent[find_root(parent, pr[0])] = find_root(parent, pr[1]);
  std::vector<double> farea(nf);
  double total_area = 0;
  for (int f = 0; f < nf; ++f) {
    farea[f] = 0.5 * (m.V.row(m.F(f, 1)) - m.V.row(m.F(f, 0))).cross(m.V.row(m.F(f, 2)) - m.V.row(m.F(f, 0))).norm();
    total_area += farea[f];
  }
  std::map<int, Region> regions;
  auto rebuild = [&]() {
    regions.clear();
    for (int f = 0; f < nf; ++f) {
      Region& r = regions[find_root(parent, f)];
      r.medial_sum += out.face_medial[f];
      r.faces += 1;
      r.area += farea[f];
    }
  };
  rebuild();
  auto merge_regions = [&]() {
    for (bool merged = true; merged;) {
      merged = false;
      // shared boundary length per adjacent region pair
      std::map<std::pair<int, int>, double> shared;
      for (const auto& pr : pairs) {
        int a = find_root(parent, pr[0]), b = find_root(parent, pr[1]);
        if (a == b) continue;
        if (a > b) std::swap(a, b);
        shared[{a, b}] += 1.0;
      }
      // tiny regions first: into the neighbour with the longest shared boundary
      for (const auto& [id, r] : regions) {
        if (r.area >= p.min_area_fraction * total_area) continue;
        int best = -1;
        double best_len = -1;
        for (const auto& [ab, len] : shared)
          if ((ab.first == id || ab.second == id) && len > best_len) {
            best_len = len;
            best = ab.first == id ? ab.second : ab.first;
          }
        if (best >= 0) {
          parent[find_root(parent, id)] = find_root(parent, best);
          merged = true;
          break;
        }
      }
      // transition bands: a small region whose size lies between a thinner and a thicker
      // neighbour is the blend between them, not a feature; it joins the nearer in size (a sphere
      // with a cylinder left such a ring, 1% of the area, between sizes 0.16 and 0.98)
      for (const auto& [id, r] : regions) {
        if (merged || r.area >= p.transition_area_fraction * total_area) continue;
        double lo = 0, hi = 0;
        int best = -1;
        double best_gap = 1e300;
        for (const auto& [ab, len] : shared) {
          if (ab.first != id && ab.second != id) continue;
          const int o = ab.first == id ? ab.second : ab.first;
          const double so = regions[o].size();
          if (so < r.size()) lo = 1;
          if (so > r.size()) hi = 1;
          const double gap = std::abs(std::log(so / std::max(1e-300, r.size())));
          if (gap < best_gap) {
            best_gap = gap;
            best = o;
          }
        }
        if (lo > 0 && hi > 0 && best >= 0) {
          parent[find_root(parent, id)] = find_root(parent, best);
          merged = true;
        }
      }
      if (!merged) {
        double best_ratio = p.merge_ratio;
        std::pair<int, int> best{-1, -1};
        for (const auto& [ab, len] : shared) {
          const double sa = regions[ab.first].size(), sb = regions[ab.second].size();
          const double ratio = std::max(sa, sb) / std::max(1e-300, std::min(sa, sb));
          if (ratio < best_ratio) {
            best_ratio = ratio;
            best = ab;
          }
        }
        if (best.first >= 0) {
          parent[find_root(parent, best.first)] = find_root(parent, best.second);
          merged = true;
        }
      }
      if (merged) rebuild();
    }
  };
  merge_regions();
  // 4b. Smooth the boundaries the skeleton correspondence leaves ragged: an alpha-expansion graph
  // cut over the faces, each free to take its region's label or a neighbouring region's, with
  // data cost |log(medial / region size)| and a cut cost per edge of smoothing x (edge length /
  // mean length), lowered along concave creases, where a segment boundary belongs.
  if (p.smoothing > 0 && regions.size() > 1) {
    std::map<int, int> index;
    std::vector<double> size;
    for (const auto& [root, r] : regions) {
      index[root] = static_cast<int>(size.size());
      size.push_back(r.size());
    }
    const int nr = static_cast<int>(size.size());
    std::vector<std::set<int>> region_nb(nr);
    std::vector<std::size_t> labels(nf);
    for (int f = 0; f < nf; ++f) labels[f] = static_cast<std::size_t>(index[find_root(parent, f)]);
    for (const auto& pr : pairs) {
      const int a = static_cast<int>(labels[pr[0]]), b = static_cast<int>(labels[pr[1]]);
      if (a != b) {
        region_nb[a].insert(b);
        region_nb[b].insert(a);
      }
    }
    std::vector<std::vector<double>> cost(nr, std::vector<double>(nf, 1e6));
    for (int f = 0; f < nf; ++f) {
      const int own = static_cast<int>(labels[f]);
      const double mf = std::max(out.face_medial[f], 1e-300);
      cost[own][f] = std::abs(std::log(mf / std::max(size[own], 1e-300)));
      // leaving its region costs a face a fixed penalty too: the cut smooths boundaries, it does
      // not re-cluster by thickness (without it a box's tapering corners grew into ROIs)
      for (int o : region_nb[own]) cost[o][f] = p.relabel_cost + std::abs(std::log(mf / std::max(size[o], 1e-300)));
    }
    std::vector<std::pair<std::size_t, std::size_t>> edges;
    std::vector<double> ecost;
    double mean_len = 0;
    std::vector<double> lens;
    auto normal = [&](int f) { return triangle_normal(m.V, m.F, f); };
    for (const auto& pr : pairs) {
      int shared_v[2], k = 0;
      for (int i = 0; i < 3 && k < 2; ++i)
        for (int j = 0; j < 3; ++j)
          if (m.F(pr[0], i) == m.F(pr[1], j) && k < 2) shared_v[k++] = m.F(pr[0], i);
      lens.push_back((m.V.row(shared_v[0]) - m.V.row(shared_v[1])).norm());
      mean_len += lens.back();
    }
    mean_len /= std::max<size_t>(1, lens.size());
    for (size_t e = 0; e < pairs.size(); ++e) {
      const int f = pairs[e][0], g = pairs[e][1];
      const Eigen::Vector3d nf_ = normal(f), ng = normal(g);
      const bool concave = (face_centre(m, g) - face_centre(m, f)).dot(nf_) > 0;
      const double w = concave ? 0.5 * (1 + nf_.dot(ng)) : 1.0;
      edges.emplace_back(static_cast<std::size_t>(f), static_cast<std::size_t>(g));
      ecost.push_back(p.smoothing * lens[e] / mean_len * std::max(w, 0.05));
    }
    cgal::alpha_expansion(edges, ecost, cost, labels);
    std::iota(parent.begin(), parent.end(), 0);
    for (const auto& pr : pairs)
      if (labels[pr[0]] == labels[pr[1]]) parent[find_root(parent, pr[0])] = find_root(parent, pr[1]);
    rebuild();
    merge_regions();
  }
  // 5. Segments numbered by their first face.
  std::map<int, int> seg_of_root;
  out.face_segment.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const int r = find_root(parent, f);
    auto it = seg_of_root.find(r);
    if (it == seg_of_root.end()) it = seg_of_root.emplace(r, static_cast<int>(seg_of_root.size())).first;
    out.face_segment[f] = it->second;
  }
  s = segments_from_labels(out);
  if (!s) return s;
  if (p.ray_cast_sdf) {
    s = cgal::shape_diameter(m, out.face_sdf);
    if (!s) return Status::error("segmentation: " + s.message());
    for (int f = 0; f < nf; ++f) out.segments[out.face_segment[f]].sdf_radius += 0.5 * out.face_sdf[f];
    for (auto& g : out.segments) g.sdf_radius /= static_cast<double>(g.faces);
  }
  out.skeleton_points = sk.points;
  out.skeleton_edges = sk.edges;
  s = select_rois("auto", {}, p, out);
  if (!s) return s;
  if (stats) {
    stats->seconds = t_remesh + t_skel + seconds_since(t0);
    stats->add("faces", nf);
    stats->add("skeleton_nodes", static_cast<double>(sk.points.rows()));
    stats->add("segments", static_cast<double>(out.segments.size()));
    stats->add("rois", static_cast<double>(std::count_if(out.segments.begin(), out.segments.end(), [](const Segment& g) { return g.roi; })));
    stats->add("remesh_s", t_remesh);
    if (remesh_miss_before > 0) stats->add("working_miss_permille", 1000 * remesh_miss_before);
    if (remesh_passes > 0) {
      stats->add("fit_faces", static_cast<double>(out.fit_surface.F.rows()));
      stats->add("fit_miss_permille", 1000 * remesh_miss);
      stats->add("fit_finest_level", remesh_level);
    }
    stats->add("skeleton_s", t_skel);
    stats->add("segment_s", seconds_since(t0));
  }
  return {};
}

double roi_aspect(const Segment& g) {
  const double pi = std::acos(-1.0);
  return g.area / (2 * pi * g.feature_size * g.feature_size);
}

Status segments_from_labels(Segmentation& seg) {
  const TriMesh& m = seg.surface;
  const int nf = static_cast<int>(m.F.rows());
  if (seg.face_segment.size() != nf || seg.face_medial.size() != nf)
    return Status::error("segmentation: face labels or medial sizes do not match the surface");
  const int ns = nf ? seg.face_segment.maxCoeff() + 1 : 0;
  if (nf == 0 || seg.face_segment.minCoeff() < 0) return Status::error("segmentation: bad face labels");
  const auto pairs = face_pairs(m);
  seg.segments.assign(ns, Segment{});
  double medial_total = 0;
  for (int f = 0; f < nf; ++f) {
    Segment& sg = seg.segments[seg.face_segment[f]];
    sg.faces += 1;
    sg.area += triangle_area(m.V, m.F, f);
    sg.feature_size += seg.face_medial[f];
    medial_total += seg.face_medial[f];
  }
  seg.mean_feature_size = medial_total / nf;
  std::vector<std::set<int>> nb(ns);
  for (const auto& pr : pairs) {
    const int a = seg.face_segment[pr[0]], b = seg.face_segment[pr[1]];
    if (a != b) {
      nb[a].insert(b);
      nb[b].insert(a);
    }
  }
  for (int i = 0; i < ns; ++i) {
    Segment& sg = seg.segments[i];
    if (sg.faces == 0) return Status::error("segmentation: label " + std::to_string(i) + " has no face");
    sg.id = i;
    sg.feature_size /= static_cast<double>(sg.faces);
    sg.neighbors.assign(nb[i].begin(), nb[i].end());
    for (int j : sg.neighbors) sg.boundary_loops.push_back(boundary_chains(m, seg.face_segment, i, j, pairs));
  }
  // bulge: sum a_f n_f.(c_f - c) / sum a_f |c_f - c| about the segment's area centroid c
  std::vector<Eigen::Vector3d> centre(ns, Eigen::Vector3d::Zero());
  std::vector<double> area(nf);
  for (int f = 0; f < nf; ++f) {
    area[f] = triangle_area(m.V, m.F, f);
    centre[seg.face_segment[f]] += area[f] * face_centre(m, f);
  }
  for (int i = 0; i < ns; ++i) centre[i] /= std::max(1e-300, seg.segments[i].area);
  std::vector<double> along(ns, 0), away(ns, 0);
  for (int f = 0; f < nf; ++f) {
    const int i = seg.face_segment[f];
    const Eigen::Vector3d d = face_centre(m, f) - centre[i];
    along[i] += area[f] * triangle_normal(m.V, m.F, f).dot(d);
    away[i] += area[f] * d.norm();
  }
  for (int i = 0; i < ns; ++i) seg.segments[i].bulge = away[i] > 0 ? along[i] / away[i] : 0;
  return {};
}

FaceClusters refinement_clusters(const TriMesh& m, const Eigen::VectorXd& factor, const std::function<bool(int)>& member,
                                 double min_factor, double min_area_fraction, int max_clusters) {
  FaceClusters out;
  const int nf = static_cast<int>(m.F.rows());
  Eigen::VectorXd area(nf);
  for (int f = 0; f < nf; ++f) area[f] = triangle_area(m.V, m.F, f);
  out.surface_area = area.sum();
  int count = 0;
  out.cluster = face_components(
      m.F, [&](int f) { return member(f) && factor[f] >= min_factor; }, [](int, int) { return true; }, &count);
  out.area.assign(count, 0);
  out.mean_factor.assign(count, 0);
  for (int f = 0; f < nf; ++f)
    if (out.cluster[f] >= 0) {
      out.area[out.cluster[f]] += area[f];
      out.mean_factor[out.cluster[f]] += area[f] * factor[f];
    }
  for (int c = 0; c < count; ++c) {
    out.mean_factor[c] /= out.area[c];
    if (out.area[c] >= min_area_fraction * out.surface_area) out.kept.push_back(c);
  }
  std::stable_sort(out.kept.begin(), out.kept.end(), [&](int a, int b) { return out.area[a] > out.area[b]; });
  if (static_cast<int>(out.kept.size()) > max_clusters) out.kept.resize(max_clusters);
  return out;
}

Status add_thin_rois(Segmentation& seg, const ThinRoiParams& p, int* added) {
  if (added) *added = 0;
  const TriMesh& m = seg.surface;
  const int nf = static_cast<int>(m.F.rows());
  if (nf == 0 || seg.face_segment.size() != nf) return Status::error("thin ROIs: no segmented surface");
  if (seg.face_sdf.size() != nf) {
    const Status s = cgal::shape_diameter(m, seg.face_sdf);
    if (!s) return Status::error("thin ROIs: " + s.message());
  }
  // volume (divergence theorem) and the magnified volume the segmentation's ROIs will add
  double magnified = std::abs(enclosed_volume(m.V, m.F));
  for (const auto& g : seg.segments)
    if (g.roi) magnified += (g.scale[0] * g.scale[1] * g.scale[2] - 1) * g.area * g.feature_size / 2;
  const double h = std::cbrt(magnified / static_cast<double>(std::max<long long>(p.target_hexes, 1)));
  Eigen::VectorXd factor(nf);
  for (int f = 0; f < nf; ++f) {
    const double t = seg.face_sdf[f];
    factor[f] = t > 0 ? std::min(p.elements_across * h / t, p.max_scale) : 1.0;
  }
  const FaceClusters fc = refinement_clusters(
      m, factor, [&](int f) { return !seg.segments[seg.face_segment[f]].roi; }, p.min_factor, p.min_area_fraction,
      p.max_rois);
  const std::vector<int>& order = fc.kept;
  const std::vector<int>& cluster = fc.cluster;
  const int clusters = static_cast<int>(fc.area.size());
  if (order.empty()) return {};
  // new labels: the old segments that keep a face, in their order, then the clusters
  const int old_count = static_cast<int>(seg.segments.size());
  std::vector<int> new_id(clusters, -1);
  for (size_t k = 0; k < order.size(); ++k) new_id[order[k]] = old_count + static_cast<int>(k);
  Eigen::VectorXi label = seg.face_segment;
  for (int f = 0; f < nf; ++f)
    if (cluster[f] >= 0 && new_id[cluster[f]] >= 0) label[f] = new_id[cluster[f]];
  std::vector<int> compact(old_count + order.size(), -1);
  int next = 0;
  std::vector<char> used(compact.size(), 0);
  for (int f = 0; f < nf; ++f) used[label[f]] = 1;
  for (size_t i = 0; i < compact.size(); ++i)
    if (used[i]) compact[i] = next++;
  std::vector<Segment> before = seg.segments;
  for (int f = 0; f < nf; ++f) seg.face_segment[f] = compact[label[f]];
  Status s = segments_from_labels(seg);
  if (!s) return s;
  for (int i = 0; i < old_count; ++i)
    if (compact[i] >= 0) {
      Segment& g = seg.segments[compact[i]];
      g.roi = before[i].roi;
      g.scale = before[i].scale;
      g.sdf_radius = before[i].sdf_radius;
    }
  for (size_t k = 0; k < order.size(); ++k) {
    Segment& g = seg.segments[compact[old_count + k]];
    const double f = fc.mean_factor[order[k]];
    g.roi = true;
    g.scale = {f, f, f};
  }
  if (added) *added = static_cast<int>(order.size());
  return {};
}

Status select_rois(const std::string& roi, const std::vector<std::string>& scales, const SegmentParams& p,
                   Segmentation& seg) {
  const int ns = static_cast<int>(seg.segments.size());
  for (auto& g : seg.segments) {
    g.roi = false;
    g.scale = {1, 1, 1};
  }
  auto parse_id = [&](const std::string& t, int& id) {
    char* end = nullptr;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (t.empty() || *end != '\0' || v < 0 || v >= ns) return false;
    id = static_cast<int>(v);
    return true;
  };
  if (roi == "auto") {
    for (auto& g : seg.segments) {
      const double ratio = seg.mean_feature_size / std::max(1e-300, g.feature_size);
      if (ratio >= p.min_scale && roi_aspect(g) >= p.min_roi_aspect &&
          (p.min_roi_bulge <= -1 || g.bulge > p.min_roi_bulge)) {
        g.roi = true;
        const double f = std::min(ratio, p.max_scale);
        g.scale = {f, f, f};
      }
    }
  } else if (roi != "none") {
    std::stringstream ss(roi);
    std::string t;
    while (std::getline(ss, t, ',')) {
      int id;
      if (!parse_id(t, id))
        return Status::error("--roi: '" + t + "' is not a segment id (0.." + std::to_string(ns - 1) + ")");
      Segment& g = seg.segments[id];
      g.roi = true;
      const double f = std::clamp(seg.mean_feature_size / std::max(1e-300, g.feature_size), 1.0, p.max_scale);
      g.scale = {f, f, f};
    }
  }
  for (const auto& spec : scales) {
    const size_t eq = spec.find('=');
    int id;
    if (eq == std::string::npos || !parse_id(spec.substr(0, eq), id))
      return Status::error("--scale: '" + spec + "' must be ID=FACTOR or ID=AxBxC with a valid segment id");
    std::array<double, 3> f;
    std::stringstream vs(spec.substr(eq + 1));
    std::string part;
    int k = 0;
    while (std::getline(vs, part, 'x')) {
      char* end = nullptr;
      const double v = std::strtod(part.c_str(), &end);
      if (k >= 3 || part.empty() || *end != '\0' || !std::isfinite(v) || v < 0.1 || v > 100)
        return Status::error("--scale: '" + spec + "': factors must be numbers in [0.1, 100]");
      f[k++] = v;
    }
    if (k == 1) f[1] = f[2] = f[0];
    else if (k != 3) return Status::error("--scale: '" + spec + "': give one factor or three (AxBxC)");
    seg.segments[id].roi = true;
    seg.segments[id].scale = f;
  }
  return {};
}

Eigen::MatrixX3i segment_colors(const Segmentation& seg) {
  const int ns = static_cast<int>(seg.segments.size());
  std::vector<Eigen::Vector3i> col(ns);
  for (int i = 0; i < ns; ++i) {
    const double h = std::fmod(0.11 + 0.618033988749895 * i, 1.0) * 6.0;
    const double sat = seg.segments[i].roi ? 0.9 : 0.25, val = seg.segments[i].roi ? 0.95 : 0.9;
    const int k = static_cast<int>(h) % 6;
    const double fr = h - std::floor(h);
    const double pp = val * (1 - sat), q = val * (1 - sat * fr), t = val * (1 - sat * (1 - fr));
    double r = 0, g = 0, b = 0;
    switch (k) {
      case 0: r = val, g = t, b = pp; break;
      case 1: r = q, g = val, b = pp; break;
      case 2: r = pp, g = val, b = t; break;
      case 3: r = pp, g = q, b = val; break;
      case 4: r = t, g = pp, b = val; break;
      default: r = val, g = pp, b = q;
    }
    col[i] = Eigen::Vector3i(static_cast<int>(255 * r), static_cast<int>(255 * g), static_cast<int>(255 * b));
  }
  Eigen::MatrixX3i C(seg.face_segment.size(), 3);
  for (Eigen::Index f = 0; f < C.rows(); ++f) C.row(f) = col[seg.face_segment[f]].transpose();
  return C;
}

}  // namespace hexmag
