// Adapter: CGAL's ray-cast shape diameter function (Shapira et al. 2008), raw per-face values.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/mesh_segmentation.h>

#include "cgal_adapters.h"

namespace hexmag::cgal {

Status shape_diameter(const TriMesh& surf, Eigen::VectorXd& sdf) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<K::Point_3>;
  Mesh m;
  std::vector<Mesh::Vertex_index> vi(surf.V.rows());
  for (Eigen::Index i = 0; i < surf.V.rows(); ++i)
    vi[i] = m.add_vertex(K::Point_3(surf.V(i, 0), surf.V(i, 1), surf.V(i, 2)));
  std::vector<Mesh::Face_index> fi(surf.F.rows());
  for (Eigen::Index f = 0; f < surf.F.rows(); ++f) {
    fi[f] = m.add_face(vi[surf.F(f, 0)], vi[surf.F(f, 1)], vi[surf.F(f, 2)]);
    if (fi[f] == Mesh::null_face()) return Status::error("shape diameter: the surface is not a manifold triangle mesh");
  }
  auto pm = m.add_property_map<Mesh::Face_index, double>("f:sdf", 0.0).first;
  // 2/3 pi cone and 25 rays are CGAL's defaults; no post-processing, so values stay in mesh units.
  CGAL::sdf_values(m, pm, 2.0 / 3.0 * CGAL_PI, 25, false);
  sdf.resize(surf.F.rows());
  for (Eigen::Index f = 0; f < surf.F.rows(); ++f) sdf[f] = pm[fi[f]];
  return {};
}

}  // namespace hexmag::cgal
