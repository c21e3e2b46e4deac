#include "hexmag/optimize.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <numeric>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "hexmag/aabb.h"
#include "hexmag/features.h"
#include "hexmag/hex_topology.h"
#include "hexmag/quality.h"

namespace hexmag {
namespace {

// Undo what made hexes worse: every hex now under `floor` and under its quality sj had at the
// start gets its eight vertices back from `before`, until no such hex is left.  Each pass
// restores at least one vertex (a hex whose eight are all restored has its old quality), so it
// ends, at worst with `before` itself.  sj is then the quality of the mesh as left.
// @return the vertices restored
long long revert_worsened(const Eigen::MatrixX3d& before, double floor, HexMesh& mesh, Eigen::VectorXd& sj) {
  const Eigen::VectorXd sj_before = sj;
  std::vector<char> restored(mesh.V.rows(), 0);
  long long n = 0;
  for (;;) {
    sj = scaled_jacobian(mesh);
    bool any = false;
    for (Eigen::Index e = 0; e < mesh.H.rows(); ++e) {
      if (!(sj[e] < std::min(floor, sj_before[e]))) continue;
      for (int k = 0; k < 8; ++k) {
        const int v = mesh.H(e, k);
        if (restored[v]) continue;
        restored[v] = 1;
        mesh.V.row(v) = before.row(v);
        ++n;
        any = true;
      }
    }
    if (!any) return n;
  }
}

// The directions vertex v may move in: an orthonormal basis of what its slide normals leave
// free, with the sums and differences of each pair (2 directions on a crease, 8 on a surface,
// 18 inside).
std::vector<Eigen::Vector3d> free_directions(const Slide& slide, Eigen::Index v) {
  std::vector<Eigen::Vector3d> spanned, basis, dirs;  // spanned: the normals, then the basis
  for (const Eigen::MatrixX3d* n : {&slide.n1, &slide.n2})
    if (n->rows() > v && n->row(v).squaredNorm() > 0) spanned.push_back(n->row(v).transpose().normalized());
  for (int k = 0; k < 3 && spanned.size() < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Unit(k);
    for (const auto& u : spanned) d -= d.dot(u) * u;
    if (d.norm() > 0.3) {
      spanned.push_back(d.normalized());
      basis.push_back(d.normalized());
    }
  }
  for (size_t i = 0; i < basis.size(); ++i) {
    dirs.push_back(basis[i]);
    dirs.push_back(-basis[i]);
    for (size_t j = i + 1; j < basis.size(); ++j)
      for (const double sa : {1.0, -1.0})
        for (const double sb : {1.0, -1.0}) dirs.push_back((sa * basis[i] + sb * basis[j]).normalized());
  }
  return dirs;
}

}  // namespace

long long raise_worst_hexes(HexMesh& mesh, const std::vector<char>& held, const Eigen::VectorXd& size,
                            const std::function<Eigen::Vector3d(Eigen::Index, const Eigen::Vector3d&)>& place,
                            const Slide& slide, const WorstParams& p, Eigen::VectorXd& sj) {
  std::vector<std::vector<int>> hexes_at(static_cast<size_t>(mesh.V.rows()));
  for (Eigen::Index e = 0; e < mesh.H.rows(); ++e)
    for (int k = 0; k < 8; ++k) hexes_at[mesh.H(e, k)].push_back(static_cast<int>(e));
  auto hex_sj = [&](int e) { return hex_scaled_jacobian(hex_points(mesh, e)); };
  // While v moves, each of its hexes keeps the four corner determinants v is not part of
  // (`fixed`, set by `hold`) and recomputes the other five: the same minimum, in 5/9 the time.
  // `worst_first` lists them from the least scaled Jacobian at v's start.
  std::vector<unsigned> moved;
  std::vector<double> fixed;
  std::vector<size_t> worst_first;
  auto hold = [&](Eigen::Index v) {
    moved.clear();
    fixed.clear();
    std::vector<double> start;
    for (const int e : hexes_at[v]) {
      int k = -1, count = 0;
      for (int j = 0; j < 8; ++j)
        if (mesh.H(e, j) == v) {
          k = j;
          ++count;
        }
      moved.push_back(count == 1 ? hex_determinants_moved_by(k) : 0x1ffu);  // a degenerate hex: all
      fixed.push_back(hex_scaled_jacobian_of(hex_points(mesh, e), 0x1ffu & ~moved.back()));
      start.push_back(sj[e]);  // current: sj is updated after every vertex
    }
    worst_first.resize(start.size());
    std::iota(worst_first.begin(), worst_first.end(), size_t{0});
    std::stable_sort(worst_first.begin(), worst_first.end(), [&](size_t a, size_t b) { return start[a] < start[b]; });
  };
  auto hex_q = [&](Eigen::Index v, size_t i) {
    return std::min(fixed[i], hex_scaled_jacobian_of(hex_points(mesh, hexes_at[v][i]), moved[i]));
  };
  // the least scaled Jacobian of v's hexes, and their mean (after hold(v))
  auto local = [&](Eigen::Index v, double& mean) {
    double m = std::numeric_limits<double>::infinity(), sum = 0;
    for (size_t i = 0; i < hexes_at[v].size(); ++i) {
      const double q = hex_q(v, i);
      m = std::min(m, q);
      sum += q;
    }
    mean = sum / static_cast<double>(std::max<size_t>(1, hexes_at[v].size()));
    return m;
  };
  // the least alone, or any value <= cutoff once one hex is there (the move is refused then):
  // the hexes that were worst go first, so a refused move costs one or two of them
  auto least_over = [&](Eigen::Index v, double cutoff) {
    double m = std::numeric_limits<double>::infinity();
    for (const size_t i : worst_first) {
      m = std::min(m, hex_q(v, i));
      if (m <= cutoff) break;
    }
    return m;
  };
  sj = scaled_jacobian(mesh);
  long long kept = 0;
  if (p.sweeps <= 0) return kept;
  std::vector<int> visited(static_cast<size_t>(mesh.V.rows()), -1);
  int pass = 0;
  for (int phase = 0; phase < 2; ++phase) {
    // phase 0 raises each vertex's least, phase 1 its mean with the least kept over min(it, keep)
    const double below = phase == 0 ? p.below : p.mean_below;
    const double keep = std::max(p.below, sj.minCoeff());
    for (int sweep = 0; sweep < (phase == 0 ? p.sweeps : p.mean_sweeps); ++sweep, ++pass) {
      std::vector<int> order;
      for (Eigen::Index e = 0; e < mesh.H.rows(); ++e)
        if (sj[e] < below) order.push_back(static_cast<int>(e));
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return sj[a] < sj[b]; });
      long long moves = 0;
      for (const int e : order)
        for (int k = 0; k < 8; ++k) {
          const int v = mesh.H(e, k);
          if ((!held.empty() && held[v]) || visited[v] == pass) continue;
          visited[v] = pass;
          // compass search: the best of the free directions at step s, else half the step
          Eigen::Vector3d x = mesh.V.row(v).transpose();
          double mean = 0;
          hold(v);
          const double least = local(v, mean);
          const double floor = phase == 0 ? least : std::min(least, keep);
          double f = phase == 0 ? least : mean;
          std::vector<Eigen::Vector3d> dirs = free_directions(slide, v);
          int steps = 0;
          for (double s = 0.25 * size[v]; s > 0.01 * size[v] && steps < 40; ++steps) {
            double best = f;
            Eigen::Vector3d bx = x;
            for (const auto& d : dirs) {
              const Eigen::Vector3d y = place(v, x + s * d);
              mesh.V.row(v) = y.transpose();
              const double m = phase == 0 ? least_over(v, best + 1e-5) : local(v, mean), g = phase == 0 ? m : mean;
              if (m >= floor && g > best + 1e-5) {
                best = g;
                bx = y;
              }
            }
            mesh.V.row(v) = x.transpose();
            if (best > f) {
              x = bx;
              f = best;
              ++moves;
              (void)place(v, x);  // its slide directions where it now is
              dirs = free_directions(slide, v);
            } else {
              s *= 0.5;
            }
          }
          mesh.V.row(v) = x.transpose();
          for (const int h : hexes_at[v]) sj[h] = hex_sj(h);
        }
      kept += moves;
      if (moves == 0) break;
    }
  }
  return kept;
}

Status optimize_hex(const TriMesh& surface, const std::vector<char>& on_surface, const std::vector<char>& feature,
                    const SurfaceLabels& labels, const OptimizeParams& p,
                    HexMesh& mesh, OptimizeReport* report, StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  if (static_cast<Eigen::Index>(on_surface.size()) != mesh.V.rows() ||
      (!feature.empty() && static_cast<Eigen::Index>(feature.size()) != mesh.V.rows()) ||
      (!labels.empty() && (static_cast<Eigen::Index>(labels.vertex_patches.size()) != mesh.V.rows() ||
                           static_cast<Eigen::Index>(labels.face_patch.size()) != surface.F.rows())))
    return Status::error("optimize: one surface flag per vertex expected");
  OptimizeReport r;
  // the hexes that count as inverted: flat ones too
  const auto inverted = [&](const Eigen::VectorXd& q) { return static_cast<long long>((q.array() <= p.flat).count()); };
  Eigen::VectorXd sj = scaled_jacobian(mesh);
  r.inverted_before = inverted(sj);
  r.min_sj_before = sj.minCoeff();
  r.avg_sj_before = sj.mean();
  // reference cube per element: its mean edge length (defined even for inverted elements)
  const Eigen::VectorXd h = hex_mean_edge_lengths(mesh);
  const CornerMesh cm = hex_corners(mesh, h);
  const Eigen::MatrixX3d start = mesh.V;
  const TriangleTree tree(surface.V, surface.F);
  // per-vertex element size (mean over its hexes): the scale of the fitting penalty and of the
  // distances to creases
  Eigen::VectorXd hv = Eigen::VectorXd::Zero(mesh.V.rows()), nv = Eigen::VectorXd::Zero(mesh.V.rows());
  for (Eigen::Index e = 0; e < mesh.H.rows(); ++e)
    for (int k = 0; k < 8; ++k) {
      hv[mesh.H(e, k)] += h[e];
      nv[mesh.H(e, k)] += 1;
    }
  hv = hv.cwiseQuotient(nv.cwiseMax(1.0));
  // Fitting data, built only when the fitting is on: the hex boundary as triangles (two per
  // quad), and the surface samples it should reach (the surface vertices and triangle centroids,
  // with their area-weighted normals).
  Eigen::MatrixX3i bnd;
  Eigen::MatrixX3d samples, sample_normals;
  if (p.fit_weight > 0) {
    const HexTopology topo = hex_topology(mesh);
    bnd.resize(2 * static_cast<Eigen::Index>(topo.boundary_faces.size()), 3);
    for (size_t i = 0; i < topo.boundary_faces.size(); ++i) {
      const auto& q = topo.faces[topo.boundary_faces[i]];
      bnd.row(2 * i) << q[0], q[1], q[2];
      bnd.row(2 * i + 1) << q[0], q[2], q[3];
    }
    const Eigen::Index nsv = surface.V.rows();
    samples.resize(nsv + surface.F.rows(), 3);
    sample_normals = Eigen::MatrixX3d::Zero(samples.rows(), 3);
    samples.topRows(nsv) = surface.V;
    for (Eigen::Index f = 0; f < surface.F.rows(); ++f) {
      const Eigen::Vector3d a = surface.V.row(surface.F(f, 0)), b = surface.V.row(surface.F(f, 1)), c = surface.V.row(surface.F(f, 2));
      const Eigen::Vector3d n = (b - a).cross(c - a);
      samples.row(nsv + f) = ((a + b + c) / 3).transpose();
      sample_normals.row(nsv + f) = n.normalized().transpose();
      for (int k = 0; k < 3; ++k) sample_normals.row(surface.F(f, k)) += n.transpose();
    }
    sample_normals.topRows(nsv).rowwise().normalize();
  }
  // Rounds: every vertex moves, the surface ones in the tangent plane of their closest surface
  // point and pulled towards their fitting targets; then those are projected back onto the surface.
  // Feature vertices: a crease vertex slides along its crease, a corner vertex is held; one too
  // far from any crease or corner (more than half its element size) is an ordinary one.
  const FeatureEdges creases(surface, p.crease_angle_deg);
  // With patch labels, a vertex stays on its own patches: on the crease of its two, at the
  // corner of its three, or on the nearest of its patches otherwise.
  std::unique_ptr<PatchSurface> parts;
  if (!labels.empty()) parts = std::make_unique<PatchSurface>(surface, labels.face_patch, labels.count);
  auto own = [&](Eigen::Index v) -> const std::vector<int>* {
    return parts && !labels.vertex_patches[v].empty() ? &labels.vertex_patches[v] : nullptr;
  };
  std::vector<char> kind(mesh.V.rows(), 0), held(mesh.V.rows(), 0);
  if (!feature.empty() && (!creases.empty() || parts))
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
      const Eigen::Vector3d x = mesh.V.row(v).transpose();
      const std::vector<int>* L = own(v);
      const double to_corner = L ? parts->closest_corner(*L, x) : creases.closest_corner(x);
      const double to_crease = L ? (L->size() == 2 ? parts->closest_on_crease((*L)[0], (*L)[1], x)
                                                   : std::numeric_limits<double>::infinity())
                                 : creases.closest(x);
      if (feature[v] == 2 && to_corner <= 0.5 * hv[v]) kind[v] = held[v] = 2;
      else if (feature[v] >= 1 && to_crease <= 0.5 * hv[v]) kind[v] = 1;
    }
  // One vertex per corner: the nearest of those flagged for it holds it, the others slide on its
  // creases, a quarter of an element off it.  Held together on one point they gave hexes two
  // vertices there (anchor with --min-bulge 0: three vertices on one corner, four hexes of scaled
  // Jacobian exactly 0 that no later step could open).
  std::vector<Eigen::Vector3d> held_corners;
  {
    std::vector<Eigen::Index> holder;
    std::vector<double> holder_distance;
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
      if (kind[v] != 2) continue;
      const Eigen::Vector3d x = mesh.V.row(v).transpose();
      Eigen::Vector3d c;
      const std::vector<int>* L = own(v);
      const double d = L ? parts->closest_corner(*L, x, &c) : creases.closest_corner(x, &c);
      size_t i = 0;
      while (i < held_corners.size() && (held_corners[i] - c).norm() > 1e-12 * (1 + c.norm())) ++i;
      if (i == held_corners.size()) {
        held_corners.push_back(c);
        holder.push_back(v);
        holder_distance.push_back(d);
        continue;
      }
      const Eigen::Index demoted = d < holder_distance[i] ? holder[i] : v;
      if (demoted == holder[i]) {
        holder[i] = v;
        holder_distance[i] = d;
      }
      kind[demoted] = 1;
      held[demoted] = 0;
    }
  }
  // the patch each demoted crease vertex keeps to (-1: none), and the patches (demote_in_line)
  std::unique_ptr<PatchSurface> demoted_parts;
  std::vector<int> face_patch, pinned(mesh.V.rows(), -1);
  Slide slide{Eigen::MatrixX3d::Zero(mesh.V.rows(), 3), Eigen::MatrixX3d::Zero(mesh.V.rows(), 3), {}};
  auto closest = [&](const Eigen::Vector3d& x, Eigen::Vector3d& cp) {
    int f = -1;
    tree.squared_distance(x, &cp, &f);
    return triangle_normal(surface.V, surface.F, f);
  };
  // The place of surface vertex v for position x: its closest point on its corner, crease or
  // surface (patches); the slide directions there are set on the way.
  auto project_vertex = [&](Eigen::Index v, const Eigen::Vector3d& x) -> Eigen::Vector3d {
    Eigen::Vector3d cp, dir;
    const std::vector<int>* L = own(v);
    // only a crease vertex moves along a line (a demoted one must not keep its crease's n2)
    if (kind[v] != 1) slide.n2.row(v).setZero();
    if (kind[v] == 2) {
      if (L) parts->closest_corner(*L, x, &cp);
      else creases.closest_corner(x, &cp);
    } else if (kind[v] == 1) {
      auto on_crease = [&](const Eigen::Vector3d& y, Eigen::Vector3d* q, Eigen::Vector3d* d) {
        return L ? parts->closest_on_crease((*L)[0], (*L)[1], y, q, d) : creases.closest(y, q, d);
      };
      on_crease(x, &cp, &dir);
      // a quarter of an element off a held corner, on the crease it ends
      const double off = 0.25 * hv[v];
      for (const Eigen::Vector3d& c : held_corners) {
        if ((cp - c).norm() >= off) continue;
        Eigen::Vector3d best_cp = cp, best_dir = dir, q, d;
        double best = std::numeric_limits<double>::infinity();
        for (const double sign : {1.0, -1.0}) {
          const Eigen::Vector3d y = c + sign * off * dir;
          const double miss = on_crease(y, &q, &d);
          if (miss < best && (q - c).norm() > 0.5 * off) {
            best = miss;
            best_cp = q;
            best_dir = d;
          }
        }
        cp = best_cp;
        dir = best_dir;
        break;
      }
      // the two normals of the crease line
      const Eigen::Vector3d a = std::abs(dir.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
      const Eigen::Vector3d n1 = dir.cross(a).normalized();
      slide.n1.row(v) = n1.transpose();
      slide.n2.row(v) = dir.cross(n1).normalized().transpose();
    } else if (pinned[v] >= 0) {
      Eigen::Vector3d n;
      demoted_parts->closest_on_patch(pinned[v], x, &cp, &n);
      slide.n1.row(v) = n.transpose();
    } else if (L) {
      double best = std::numeric_limits<double>::infinity();
      for (const int P : *L) {
        Eigen::Vector3d y, n;
        const double d = parts->closest_on_patch(P, x, &y, &n);
        if (d < best) {
          best = d;
          cp = y;
          slide.n1.row(v) = n.transpose();
        }
      }
    } else {
      slide.n1.row(v) = closest(x, cp).transpose();
    }
    return cp;
  };
  // every vertex on its own (its row of V and of the slide), so in parallel
  auto project = [&]() {
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, mesh.V.rows(), 512), [&](const tbb::blocked_range<Eigen::Index>& r) {
      for (Eigen::Index v = r.begin(); v < r.end(); ++v)
        if (on_surface[v]) mesh.V.row(v) = project_vertex(v, mesh.V.row(v).transpose()).transpose();
    });
  };
  // fitting targets: the mean of the vertex (on the surface) and the samples it should reach,
  // projected onto the surface
  Anchors anchors;
  auto fit_targets = [&]() {
    anchors.target = mesh.V;
    anchors.weight = Eigen::VectorXd::Zero(mesh.V.rows());
    if (bnd.rows() == 0) return;
    Eigen::MatrixX3d sum = Eigen::MatrixX3d::Zero(mesh.V.rows(), 3);
    Eigen::VectorXd count = Eigen::VectorXd::Zero(mesh.V.rows());
    const TriangleTree btree(mesh.V, bnd);
    r.fit_samples = 0;
    for (Eigen::Index s = 0; s < samples.rows(); ++s) {
      Eigen::Vector3d cp;
      int f = -1;
      const Eigen::Vector3d x = samples.row(s).transpose();
      const double d = std::sqrt(btree.squared_distance(x, &cp, &f));
      // a boundary facing the other way is another part of the volume (across a thin gap)
      if (triangle_normal(mesh.V, bnd, f).dot(sample_normals.row(s).transpose()) < 0.5) continue;
      int best = bnd(f, 0);
      for (int k = 1; k < 3; ++k)
        if ((mesh.V.row(bnd(f, k)).transpose() - cp).squaredNorm() < (mesh.V.row(best).transpose() - cp).squaredNorm()) best = bnd(f, k);
      if (!on_surface[best] || kind[best] || d <= p.fit_reach * hv[best]) continue;
      sum.row(best) += x.transpose();
      count[best] += 1;
      ++r.fit_samples;
    }
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
      if (!on_surface[v]) continue;
      if (count[v] == 0) continue;
      anchors.weight[v] = p.fit_weight * hv[v];
      Eigen::Vector3d cp;
      closest((sum.row(v) / count[v]).transpose(), cp);
      anchors.target.row(v) = cp.transpose();
    }
  };
  // No boundary quad with three consecutive corners in a line on creases: its angle at the
  // middle one would be 180 or 0 degrees and its hex flat (anchor with holes out at 10,000
  // hexes, core offsets 0.1 and 0.35: one hex each, scaled Jacobian -0.001 and 0, that nothing
  // opened).  Of the three, the crease vertex farthest from its place on the crease becomes an
  // ordinary surface vertex.  Checked before the rounds and after each: a crease vertex goes to
  // the nearest crease, so three can come into a line as they slide (anchor's first attempt,
  // two vertices on the crease beside a held corner after the rounds).
  // @return the vertices demoted
  std::unique_ptr<HexTopology> topo;
  std::vector<std::vector<int>> boundary_next;  // neighbours along boundary quad edges
  auto demote_in_line = [&]() -> long long {
    if (std::count(kind.begin(), kind.end(), 1) == 0) return 0;
    if (!topo) {
      topo = std::make_unique<HexTopology>(hex_topology(mesh));
      boundary_next.assign(mesh.V.rows(), {});
      for (const int q : topo->boundary_faces)
        for (int i = 0; i < 4; ++i) {
          boundary_next[topo->faces[q][i]].push_back(topo->faces[q][(i + 1) % 4]);
          boundary_next[topo->faces[q][(i + 1) % 4]].push_back(topo->faces[q][i]);
        }
    }
    std::vector<int> demoted;
    const double straight = std::cos(20.0 * M_PI / 180);
    for (const int q : topo->boundary_faces) {
      const auto& f = topo->faces[q];
      for (int i = 0; i < 4; ++i) {
        const int a = f[(i + 3) % 4], b = f[i], c = f[(i + 1) % 4];
        if (!kind[a] || !kind[b] || !kind[c]) continue;
        const std::array<int, 3> abc{a, b, c};
        std::array<Eigen::Vector3d, 3> at;
        for (int j = 0; j < 3; ++j) at[j] = project_vertex(abc[j], mesh.V.row(abc[j]).transpose());
        const Eigen::Vector3d u = at[0] - at[1], w = at[2] - at[1];
        const double tiny = 1e-3 * hv[b];
        if (u.norm() > tiny && w.norm() > tiny && std::abs(u.dot(w)) < straight * u.norm() * w.norm()) continue;
        // the crease vertex farthest from its place on the crease (the least on it)
        int d = -1;
        double far = -1;
        for (int j : {1, 0, 2})
          if (kind[abc[j]] == 1) {
            const double off = (mesh.V.row(abc[j]).transpose() - at[j]).norm();
            if (off > far + 1e-12 * hv[b]) {
              far = off;
              d = abc[j];
            }
          }
        if (d < 0) continue;
        kind[d] = 0;
        demoted.push_back(d);
      }
    }
    // Each demoted vertex keeps to the patch, of those that touch its place on the crease, where
    // most of its ordinary neighbours on the boundary lie (none: it stays free).  Free on the
    // whole surface, one just inside a convex crease projects back onto it and its quad stays
    // flat (anchor's first attempt at 10,000 hexes: one hex at -0.024 in the magnified space).
    if (!demoted.empty() && !parts) {
      if (!demoted_parts) {
        int count = 0;
        face_patch = surface_patches(surface, p.crease_angle_deg, count);
        demoted_parts = std::make_unique<PatchSurface>(surface, face_patch, count);
      }
      for (const int d : demoted) {
        Eigen::Vector3d on_crease;
        creases.closest(mesh.V.row(d).transpose(), &on_crease);
        std::map<int, int> votes;
        for (const int u : boundary_next[d]) {
          if (kind[u] != 0 || pinned[u] >= 0) continue;
          Eigen::Vector3d cp;
          int f = -1;
          tree.squared_distance(mesh.V.row(u).transpose(), &cp, &f);
          if (f < 0) continue;
          const int P = face_patch[f];
          if (demoted_parts->closest_on_patch(P, on_crease) <= 1e-6 * hv[d]) ++votes[P];
        }
        int best = -1, most = 0;
        for (const auto& [P, n] : votes)
          if (n > most) {
            best = P;
            most = n;
          }
        pinned[d] = best;
      }
    }
    r.crease_demoted += static_cast<long long>(demoted.size());
    return static_cast<long long>(demoted.size());
  };
  demote_in_line();
  project();
  for (int round = 0; round < p.slide_rounds; ++round) {
    if (p.fit_weight > 0) fit_targets();
    untangle(cm, held, p.untangle, mesh.V, &slide, p.fit_weight > 0 ? &anchors : nullptr);
    project();
    if (demote_in_line() > 0) project();
    ++r.slide_rounds;
    if (round <= 1 && p.give_up_fraction > 0 && r.inverted_before >= 20) {
      const Eigen::VectorXd sj1 = scaled_jacobian(mesh);
      const long long inv = inverted(sj1);
      const long long before = round == 0 ? r.inverted_before : r.inverted_after_first_round;
      (round == 0 ? r.inverted_after_first_round : r.inverted_after_second_round) = inv;
      const bool stalled = static_cast<double>(inv) > p.give_up_fraction * static_cast<double>(before) &&
                           (round == 0 || inv > 2 * p.rescue_max_inverted);
      if (stalled) {
        r.inverted_after = inv;
        r.min_sj_after = sj1.minCoeff();
        if (report) *report = r;
        if (stats) {
          stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          stats->add("inverted_before", static_cast<double>(r.inverted_before));
          stats->add("inverted_after_first_round", static_cast<double>(r.inverted_after_first_round));
          if (round == 1) stats->add("inverted_after_second_round", static_cast<double>(inv));
        }
        return Status::error("optimize: " + std::to_string(inv) + " of " + std::to_string(before) + " inverted hexes left after the " +
                             (round == 0 ? "first" : "second") + " round: given up");
      }
    }
  }
  // The vertex search of raise_worst_hexes, its surface vertices projected after each move.
  // Crease vertices stay: sliding one at a time they bunch along a curved rim, and the longer
  // boundary edges then cut it (the plate with a hole, pillowed at 2,250 hexes: 4.05 per mille,
  // 2.03 with them held).
  const auto search = [&](const WorstParams& params) {
    const auto place = [&](Eigen::Index v, const Eigen::Vector3d& x) { return on_surface[v] ? project_vertex(v, x) : x; };
    std::vector<char> stay(kind.size());
    for (size_t v = 0; v < kind.size(); ++v) stay[v] = kind[v] != 0;
    return raise_worst_hexes(mesh, stay, hv, place, slide, params, sj);
  };
  // last: the interior settles with the surface where it is
  untangle(cm, on_surface, p.untangle, mesh.V);
  sj = scaled_jacobian(mesh);
  // Hexes still inverted: the projections onto the surface fold them (bunny00 at core offset
  // 0.35: one hex, min SJ -0.04, through every round).  One more untangling lets the surface
  // vertices slide in their tangent planes without the projection that follows, trading a
  // little of the fit for a valid mesh.
  if (inverted(sj) > 0) {
    const Eigen::MatrixX3d folded = mesh.V;
    const Eigen::VectorXd folded_sj = sj;
    const Slide folded_slide = slide;
    UntangleOptions fix = p.untangle;
    fix.stop_when_untangled = true;
    untangle(cm, held, fix, mesh.V, &slide);
    sj = scaled_jacobian(mesh);
    ++r.unprojected_rounds;
    // Where that leaves some inverted, the same from the rescue search's result: the vertices
    // of the inverted hexes moved one at a time, the surface ones kept on the surface.  The
    // magnified bear's polycube mesh kept 4 hexes inverted by the untangling alone, none so;
    // the search first where the untangling alone does it made an L bracket's worst hex 0.002
    // instead of 0.298, so it is no first choice.
    // Rounds of search and untangling follow while each leaves fewer hexes inverted: on
    // bunny00's polycube mesh (--roi none) the untangling leaves 5, the first round 1, the
    // second none.  Only a few inverted hexes are worth it: anchor's first grid attempt keeps 19
    // and about 20 through each round, at 33 s a round, where the next attempt is there.
    const long long left = inverted(sj);
    r.unprojected_inverted = left;
    if (left > 0 && left <= p.rescue_max_inverted && p.rescue.sweeps > 0) {
      const Eigen::MatrixX3d plain = mesh.V;
      const Eigen::VectorXd plain_sj = sj;
      const Slide plain_slide = slide;
      mesh.V = folded;
      sj = folded_sj;
      slide = folded_slide;
      r.rescue_moves = 0;
      long long rescued = left;
      for (int round = 0; round < p.rescue_rounds; ++round) {
        // a later round that leaves no fewer inverted than the one before gives way to it
        const Eigen::MatrixX3d before = mesh.V;
        const Eigen::VectorXd before_sj = sj;
        const Slide before_slide = slide;
        const long long moves = search(p.rescue);
        if (inverted(sj) > 0) untangle(cm, held, fix, mesh.V, &slide);
        sj = scaled_jacobian(mesh);
        const long long now = inverted(sj);
        ++r.rescue_rounds;
        if (round > 0 && now >= rescued) {
          mesh.V = before;
          sj = before_sj;
          slide = before_slide;
          break;
        }
        r.rescue_moves += moves;
        if (now == 0 || now >= rescued) break;
        rescued = now;
      }
      rescued = inverted(sj);
      if (rescued > left || (rescued == left && sj.minCoeff() <= plain_sj.minCoeff())) {
        mesh.V = plain;
        sj = plain_sj;
        slide = plain_slide;
        r.rescue_moves = 0;
      }
    }
  }
  // Polishing a valid mesh: short sliding rounds, each projection guarded.  The surface
  // vertices move little in a round, so the projection keeps close to the shapes the round made,
  // and what it folds anyway is undone.
  if (p.polish_rounds > 0 && inverted(sj) == 0 && r.unprojected_rounds == 0) {
    for (int round = 0; round < p.polish_rounds; ++round) {
      if (p.fit_weight > 0) fit_targets();
      const Eigen::MatrixX3d before = mesh.V;
      untangle(cm, held, p.polish, mesh.V, &slide, p.fit_weight > 0 ? &anchors : nullptr);
      project();
      r.reverted_vertices += revert_worsened(before, p.guard_quality, mesh, sj);
      ++r.polish_rounds;
    }
  }
  // The worst hexes, vertex by vertex (a move never lowers the mesh's minimum).
  if (p.worst.sweeps > 0) {
    const auto tw = std::chrono::steady_clock::now();
    r.worst_moves = search(p.worst);
    r.worst_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tw).count();
  }
  // never hand back something worse than what came in
  const long long inv = inverted(sj);
  if (inv > r.inverted_before || (inv == r.inverted_before && sj.minCoeff() < r.min_sj_before)) {
    mesh.V = start;
    sj = scaled_jacobian(mesh);
    r.slide_rounds = r.polish_rounds = 0;
    r.kept_input = true;
  }
  r.inverted_after = inverted(sj);
  r.min_sj_after = sj.minCoeff();
  r.avg_sj_after = sj.mean();
  if (report) *report = r;
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->add("inverted_before", static_cast<double>(r.inverted_before));
    stats->add("min_sj_before", r.min_sj_before);
    stats->add("min_sj", r.min_sj_after);
    stats->add("avg_sj", r.avg_sj_after);
    stats->add("slide_rounds", r.slide_rounds);
    if (r.inverted_after_first_round >= 0) stats->add("inverted_after_first_round", static_cast<double>(r.inverted_after_first_round));
    if (r.inverted_after_second_round >= 0) stats->add("inverted_after_second_round", static_cast<double>(r.inverted_after_second_round));
    stats->add("fit_samples", static_cast<double>(r.fit_samples));
    stats->add("unprojected_rounds", r.unprojected_rounds);
    if (r.unprojected_rounds > 0) stats->add("unprojected_inverted", static_cast<double>(r.unprojected_inverted));
    if (p.polish_rounds > 0) {
      stats->add("polish_rounds", r.polish_rounds);
      stats->add("reverted_vertices", static_cast<double>(r.reverted_vertices));
    }
    if (p.rescue.sweeps > 0) {
      stats->add("rescue_rounds", r.rescue_rounds);
      stats->add("rescue_moves", static_cast<double>(r.rescue_moves));
    }
    if (p.worst.sweeps > 0) {
      stats->add("worst_moves", static_cast<double>(r.worst_moves));
      stats->add("worst_seconds", r.worst_seconds);
    }
    stats->add("crease_vertices", static_cast<double>(std::count(kind.begin(), kind.end(), 1)));
    if (r.crease_demoted > 0) stats->add("crease_demoted", static_cast<double>(r.crease_demoted));
    stats->add("corner_vertices", static_cast<double>(std::count(kind.begin(), kind.end(), 2)));
  }
  if (r.inverted_after > 0)
    return Status::error("optimize: " + std::to_string(r.inverted_after) + " hexes stay inverted (scaled Jacobian <= " +
                         std::to_string(p.flat) + ")");
  return {};
}

}  // namespace hexmag
