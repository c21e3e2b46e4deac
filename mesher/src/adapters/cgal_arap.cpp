// Adapter: CGAL's as-rigid-as-possible surface deformation (Sorkine & Alexa 2007).
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_deformation.h>

#include "cgal_adapters.h"
#include "cgal_surface_mesh.h"

namespace hexmag::cgal {

Status arap_deform(const TriMesh& surf, const std::vector<int>& region, const std::vector<int>& control,
                   const Eigen::MatrixX3d& targets, int iterations, double tolerance, Eigen::MatrixX3d& out) {
  using Kernel = CGAL::Simple_cartesian<double>;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  Mesh m;
  if (!to_surface_mesh(surf, m)) return Status::error("ARAP: the surface is not a manifold triangle mesh");
  auto vi = [](int v) { return Mesh::Vertex_index(static_cast<Mesh::size_type>(v)); };
  if (targets.rows() != static_cast<Eigen::Index>(control.size()))
    return Status::error("ARAP: one target per control vertex expected");
  CGAL::Surface_mesh_deformation<Mesh> def(m);
  for (int v : region) def.insert_roi_vertex(vi(v));
  for (int v : control) def.insert_control_vertex(vi(v));
  if (!def.preprocess()) return Status::error("ARAP: the deformation system could not be factorized");
  for (size_t k = 0; k < control.size(); ++k)
    def.set_target_position(vi(control[k]), Kernel::Point_3(targets(k, 0), targets(k, 1), targets(k, 2)));
  def.deform(static_cast<unsigned int>(iterations), tolerance);
  out.resize(surf.V.rows(), 3);
  for (Eigen::Index i = 0; i < surf.V.rows(); ++i) {
    const auto& p = m.point(vi(static_cast<int>(i)));
    out.row(i) << p.x(), p.y(), p.z();
  }
  if (!out.allFinite()) return Status::error("ARAP: the deformation produced non-finite positions");
  return {};
}

}  // namespace hexmag::cgal
