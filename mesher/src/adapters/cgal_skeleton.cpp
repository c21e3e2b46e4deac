// Adapter: CGAL isotropic remeshing (with sharp edges kept) and the mean-curvature-flow skeleton
// (Tagliasacchi et al. 2012).  The only file that includes those CGAL headers.
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Random.h>
#include <CGAL/extract_mean_curvature_flow_skeleton.h>

#include <cmath>
#include <exception>
#include <map>

#include "cgal_adapters.h"
#include "cgal_surface_mesh.h"
#include "deterministic_heap.h"

namespace hexmag::cgal {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

void from_mesh(const Mesh& m, TriMesh& out) {
  std::map<Mesh::Vertex_index, int> id;
  out.V.resize(static_cast<Eigen::Index>(m.number_of_vertices()), 3);
  int n = 0;
  for (auto v : m.vertices()) {
    const auto& p = m.point(v);
    out.V.row(n) << p.x(), p.y(), p.z();
    id[v] = n++;
  }
  out.F.resize(static_cast<Eigen::Index>(m.number_of_faces()), 3);
  int f = 0;
  for (auto fd : m.faces()) {
    int k = 0;
    for (auto v : m.vertices_around_face(m.halfedge(fd))) out.F(f, k++) = id[v];
    ++f;
  }
}

}  // namespace

Status isotropic_remesh(const TriMesh& in, double edge_length, double feature_angle_deg, int iterations,
                        TriMesh& out, const std::vector<int>& level) {
  Mesh m;
  if (!to_surface_mesh(in, m)) return Status::error("remeshing: the surface is not a manifold triangle mesh");
  if (!level.empty() && static_cast<Eigen::Index>(level.size()) != in.F.rows())
    return Status::error("remeshing: one level per face expected");
  CGAL::get_default_random() = CGAL::Random(20170101);
  try {
    auto ecm = m.add_property_map<Mesh::Edge_index, bool>("e:is_constrained", false).first;
    PMP::detect_sharp_edges(m, feature_angle_deg, ecm);
    const auto np = CGAL::parameters::number_of_iterations(iterations)
                        .edge_is_constrained_map(ecm)
                        .protect_constraints(false)
                        .relax_constraints(false);
    if (level.empty()) {
      PMP::isotropic_remeshing(faces(m), edge_length, m, np);
    } else {
      // Faces of to_surface_mesh come in the input's order.  Each level's faces are remeshed as
      // one patch, coarsest first; the faces a patch's remeshing makes get level 0, never a later one.
      // One patch id for every face, ours: the ids CGAL 5.5 computes cover only the range's
      // faces, and its normal check then asks for a face outside it (std::map::at threw on the
      // sphere with cylinder, where a crease meets the border of the range).
      auto lv = m.add_property_map<Mesh::Face_index, int>("f:level", 0).first;
      auto same = m.add_property_map<Mesh::Face_index, int>("f:patch", 0).first;
      int f = 0, top = 0;
      for (auto fd : m.faces()) {
        lv[fd] = level[f++];
        top = std::max(top, lv[fd]);
      }
      for (int k = 0; k <= top; ++k) {
        std::vector<Mesh::Face_index> patch;
        for (auto fd : m.faces())
          if (lv[fd] == k) patch.push_back(fd);
        if (patch.empty()) continue;
        PMP::isotropic_remeshing(patch, edge_length / std::pow(2.0, k), m, np.face_patch_map(same));
        for (auto fd : m.faces())
          if (lv[fd] == k) lv[fd] = -1;  // done
        m.collect_garbage();  // no later face reuses a removed one's level
      }
    }
    m.collect_garbage();
  } catch (const std::exception& e) {
    return Status::error(std::string("remeshing failed: ") + e.what());
  }
  from_mesh(m, out);
  return {};
}

Status mcf_skeleton(const TriMesh& surf, bool medially_centered, SkeletonGraph& skel) {
  // Everything CGAL allocates lives in a deterministic arena (see deterministic_heap.h) and is
  // destroyed before the arena closes; the results are copied out with the arena paused.
  {
    // CGAL's lazy exact kernel creates thread-local shared representations of default points,
    // vectors and numbers on first use, which live until the thread exits: create them now, on
    // the ordinary heap, so that none of them lands in the arena (it crashed at exit when one did).
    using Epeck = CGAL::Exact_predicates_exact_constructions_kernel;
    const Epeck::Point_3 p;
    const Epeck::Vector_3 v;
    const Epeck::FT x;
    const Epeck::Point_3 q(1, 2, 3);
    (void)CGAL::to_double(q.x() + x);
    (void)p;
    (void)v;
  }
  detail::DeterministicHeap heap;
  // messages are built with the arena paused, since they outlive it
  auto fail = [&](const char* what, const char* detail = "") {
    heap.pause();
    return Status::error(std::string(what) + detail);
  };
  Mesh m;
  if (!to_surface_mesh(surf, m)) return fail("skeleton: the surface is not a manifold triangle mesh");
  using Skeletonization = CGAL::Mean_curvature_flow_skeletonization<Mesh>;
  Skeletonization::Skeleton s;
  // The skeleton's Delaunay step draws from CGAL's global default random generator; reseed it so
  // that every call, not only the first of a process, gives the same skeleton.
  CGAL::get_default_random() = CGAL::Random(20170101);
  try {
    Skeletonization mcs(m);
    mcs.set_is_medially_centered(medially_centered);
    mcs.contract_until_convergence();
    mcs.convert_to_skeleton(s);
  } catch (const std::exception& e) {
    return fail("skeleton extraction failed: ", e.what());
  }
  heap.pause();
  const auto nv = boost::num_vertices(s);
  if (nv == 0) return Status::error("skeleton extraction produced an empty skeleton");
  skel.points.resize(static_cast<Eigen::Index>(nv), 3);
  skel.vertex_node.assign(surf.V.rows(), -1);
  for (std::size_t v = 0; v < nv; ++v) {
    const auto& p = s[v].point;
    skel.points.row(static_cast<Eigen::Index>(v)) << p.x(), p.y(), p.z();
    for (auto sv : s[v].vertices) skel.vertex_node[static_cast<std::size_t>(sv)] = static_cast<int>(v);
  }
  skel.edges.clear();
  for (auto e : CGAL::make_range(boost::edges(s)))
    skel.edges.push_back({static_cast<int>(boost::source(e, s)), static_cast<int>(boost::target(e, s))});
  for (int n : skel.vertex_node)
    if (n < 0) return Status::error("skeleton extraction left a surface vertex without a skeletal point");
  return {};
}

}  // namespace hexmag::cgal
