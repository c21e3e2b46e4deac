// Adapter: CGAL's ray-cast shape diameter function (Shapira et al. 2008), raw per-face values.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/mesh_segmentation.h>

#include "cgal_adapters.h"
#include "cgal_surface_mesh.h"

namespace hexmag::cgal {

Status shape_diameter(const TriMesh& surf, Eigen::VectorXd& sdf) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<K::Point_3>;
  Mesh m;
  if (!to_surface_mesh(surf, m)) return Status::error("shape diameter: the surface is not a manifold triangle mesh");
  auto pm = m.add_property_map<Mesh::Face_index, double>("f:sdf", 0.0).first;
  // 2/3 pi cone and 25 rays are CGAL's defaults; no post-processing, so values stay in mesh units.
  CGAL::sdf_values(m, pm, 2.0 / 3.0 * CGAL_PI, 25, false);
  sdf.resize(surf.F.rows());
  for (Eigen::Index f = 0; f < surf.F.rows(); ++f) sdf[f] = pm[Mesh::Face_index(static_cast<Mesh::size_type>(f))];
  return {};
}

}  // namespace hexmag::cgal
