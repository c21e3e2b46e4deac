#pragma once
// TriMesh -> CGAL::Surface_mesh, shared by the CGAL adapter files (include only from those).
#include <CGAL/Surface_mesh.h>

#include "hexmag/types.h"

namespace hexmag::cgal {

/// Fill an empty Surface_mesh with the surface.  Vertex i becomes Vertex_index(i) and face f
/// Face_index(f).  false if a face cannot be added (the surface is not manifold).
template <class Point>
bool to_surface_mesh(const TriMesh& in, CGAL::Surface_mesh<Point>& m) {
  using Mesh = CGAL::Surface_mesh<Point>;
  m.reserve(static_cast<typename Mesh::size_type>(in.V.rows()), 0, static_cast<typename Mesh::size_type>(in.F.rows()));
  for (Eigen::Index i = 0; i < in.V.rows(); ++i) m.add_vertex(Point(in.V(i, 0), in.V(i, 1), in.V(i, 2)));
  for (Eigen::Index f = 0; f < in.F.rows(); ++f)
    if (m.add_face(typename Mesh::Vertex_index(in.F(f, 0)), typename Mesh::Vertex_index(in.F(f, 1)),
                   typename Mesh::Vertex_index(in.F(f, 2))) == Mesh::null_face())
      return false;
  return true;
}

}  // namespace hexmag::cgal
