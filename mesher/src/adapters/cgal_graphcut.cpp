// Adapter: CGAL's alpha-expansion graph cut (Boykov, Veksler & Zabih 2001).
#include <CGAL/boost/graph/alpha_expansion_graphcut.h>

#include "cgal_adapters.h"

namespace hexmag::cgal {

double alpha_expansion(const std::vector<std::pair<std::size_t, std::size_t>>& edges,
                       const std::vector<double>& edge_costs, const std::vector<std::vector<double>>& label_costs,
                       std::vector<std::size_t>& labels) {
  return CGAL::alpha_expansion_graphcut(edges, edge_costs, label_costs, labels);
}

}  // namespace hexmag::cgal
