// Adapter: CGAL Polygon Mesh Processing self-intersection test.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <iterator>

#include "cgal_adapters.h"

namespace hexmag::cgal {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

struct Full {};  // thrown to stop the enumeration at the cap

struct CountingIterator {
  using iterator_category = std::output_iterator_tag;
  using value_type = void;
  using difference_type = std::ptrdiff_t;
  using pointer = void;
  using reference = void;
  long long* n;
  long long cap;
  CountingIterator& operator*() { return *this; }
  CountingIterator& operator++() { return *this; }
  CountingIterator operator++(int) { return *this; }
  template <class T>
  CountingIterator& operator=(const T&) {
    if (++*n >= cap) throw Full{};
    return *this;
  }
};
}  // namespace

long long self_intersecting_pairs(const TriMesh& surf, long long max_pairs) {
  Mesh m;
  std::vector<Mesh::Vertex_index> vi(surf.V.rows());
  for (Eigen::Index i = 0; i < surf.V.rows(); ++i)
    vi[i] = m.add_vertex(K::Point_3(surf.V(i, 0), surf.V(i, 1), surf.V(i, 2)));
  for (Eigen::Index f = 0; f < surf.F.rows(); ++f)
    m.add_face(vi[surf.F(f, 0)], vi[surf.F(f, 1)], vi[surf.F(f, 2)]);
  namespace PMP = CGAL::Polygon_mesh_processing;
  if (!PMP::does_self_intersect(m)) return 0;
  long long n = 0;
  try {
    PMP::self_intersections(m, CountingIterator{&n, max_pairs});
  } catch (const Full&) {
  }
  return n;
}

}  // namespace hexmag::cgal
