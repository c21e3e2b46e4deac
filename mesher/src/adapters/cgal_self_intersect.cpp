// Adapter: CGAL Polygon Mesh Processing self-intersection test.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <iterator>

#include "cgal_adapters.h"
#include "cgal_surface_mesh.h"

namespace hexmag::cgal {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

struct Full {};  // thrown to stop the enumeration at the cap

// Counts the pairs CGAL reports (and keeps them, if asked), stopping at the cap.
struct PairIterator {
  using iterator_category = std::output_iterator_tag;
  using value_type = void;
  using difference_type = std::ptrdiff_t;
  using pointer = void;
  using reference = void;
  long long* n;
  long long cap;
  std::vector<std::array<int, 2>>* pairs;
  PairIterator& operator*() { return *this; }
  PairIterator& operator++() { return *this; }
  PairIterator operator++(int) { return *this; }
  template <class FacePair>
  PairIterator& operator=(const FacePair& fp) {
    if (pairs) pairs->push_back({static_cast<int>(fp.first.idx()), static_cast<int>(fp.second.idx())});
    if (++*n >= cap) throw Full{};
    return *this;
  }
};
}  // namespace

long long self_intersecting_pairs(const TriMesh& surf, long long max_pairs, std::vector<std::array<int, 2>>* pairs) {
  if (pairs) pairs->clear();
  Mesh m;
  // Callers pass closed manifold surfaces (check_surface tests manifoldness first).
  if (!to_surface_mesh(surf, m)) return max_pairs;
  namespace PMP = CGAL::Polygon_mesh_processing;
  if (!PMP::does_self_intersect(m)) return 0;
  long long n = 0;
  try {
    PMP::self_intersections(m, PairIterator{&n, max_pairs, pairs});
  } catch (const Full&) {
  }
  return n;
}

}  // namespace hexmag::cgal
