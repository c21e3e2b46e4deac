#pragma once
// Entry points of the CGAL adapter files, declared with Eigen types only so that no CGAL header
// leaks into the rest of the code.
#include "hexmag/types.h"

namespace hexmag::cgal {

/// Number of intersecting face pairs of a closed manifold triangle surface (adjacent faces that
/// share only their common edge or vertex do not count), capped at max_pairs.
long long self_intersecting_pairs(const TriMesh& surf, long long max_pairs);

}  // namespace hexmag::cgal
