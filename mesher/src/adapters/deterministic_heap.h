#pragma once
// A scope in which operator new draws from a private arena whose addresses depend only on the
// sequence of allocations made inside the scope, not on what the process allocated before.
//
// Why: CGAL's Mean_curvature_flow_skeletonization works on an internal Polyhedron_3 and keeps
// its edges to collapse in a std::set ordered by handle, i.e. by heap address.  With the
// ordinary heap the skeleton then depends on the process's earlier allocations: the same model
// gave 2, 3 or 4 segments depending on which command-line options had been parsed.  Inside this
// scope the order of addresses is a function of the algorithm's own allocation sequence, so the
// result is a function of the input alone.
//
// Only the thread that opened the scope allocates from the arena; freeing a block of the arena
// from anywhere is allowed; the arena is unmapped when the scope closes, so every object
// allocated inside it must be destroyed before then (copy results out after pause()).
#include <cstddef>

namespace hexmag::detail {

class DeterministicHeap {
 public:
  DeterministicHeap();
  ~DeterministicHeap();
  DeterministicHeap(const DeterministicHeap&) = delete;
  DeterministicHeap& operator=(const DeterministicHeap&) = delete;
  /// Route this thread's allocations back to the ordinary heap (for results that outlive the scope).
  void pause();
  void resume();
  /// Bytes of the arena touched so far (its high-water mark).
  std::size_t bytes_used() const;
};

}  // namespace hexmag::detail
