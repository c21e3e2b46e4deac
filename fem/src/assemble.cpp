#include "hexmag/fem/assemble.h"

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

namespace hexmag::fem {

Status orient_cells(HexMesh& mesh, long long* reoriented) {
  long long flipped = 0;
  for (Eigen::Index h = 0; h < mesh.H.rows(); ++h) {
    Corners X;
    for (int k = 0; k < 8; ++k) X.row(k) = mesh.V.row(mesh.H(h, k));
    const auto d = hex8_corner_jacobians(X);
    if ((d.array() > 0).all()) continue;
    if ((d.array() < 0).all()) {
      for (int k = 0; k < 4; ++k) std::swap(mesh.H(h, k), mesh.H(h, k + 4));
      ++flipped;
      continue;
    }
    return Status::error("hexahedron " + std::to_string(h) +
                         " is tangled or degenerate (corner Jacobians of both signs or zero)");
  }
  if (reoriented) *reoriented = flipped;
  return {};
}

namespace {

// Greedy colouring of elements so that no two elements of one colour share a node.
std::vector<std::vector<int>> colour_elements(const HexMesh& mesh) {
  const int nv = static_cast<int>(mesh.V.rows());
  std::vector<std::vector<int>> node_elems(nv);
  for (int h = 0; h < mesh.H.rows(); ++h)
    for (int k = 0; k < 8; ++k) node_elems[mesh.H(h, k)].push_back(h);
  std::vector<int> colour(mesh.H.rows(), -1);
  std::vector<std::vector<int>> groups;
  std::vector<char> used;
  for (int h = 0; h < mesh.H.rows(); ++h) {
    used.assign(groups.size() + 1, 0);
    for (int k = 0; k < 8; ++k)
      for (int e : node_elems[mesh.H(h, k)])
        if (colour[e] >= 0) used[colour[e]] = 1;
    int c = 0;
    while (used[c]) ++c;
    colour[h] = c;
    if (c == static_cast<int>(groups.size())) groups.emplace_back();
    groups[c].push_back(h);
  }
  return groups;
}

// Node-level pattern: for each node its sorted neighbour nodes (itself included).
std::vector<std::vector<int>> node_neighbours(const HexMesh& mesh) {
  std::vector<std::vector<int>> nb(mesh.V.rows());
  for (int h = 0; h < mesh.H.rows(); ++h)
    for (int a = 0; a < 8; ++a)
      for (int b = 0; b < 8; ++b) nb[mesh.H(h, a)].push_back(mesh.H(h, b));
  for (auto& n : nb) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return nb;
}

// A 3 x 3 block per node pair of the pattern, column-major: column 3b + j holds, for every
// neighbour a of b in increasing order, rows 3a, 3a+1, 3a+2.
SparseMatrix make_pattern(const std::vector<std::vector<int>>& nb) {
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(nb.size());
  std::vector<Eigen::Index> nnz_col(n);
  for (size_t b = 0; b < nb.size(); ++b)
    for (int j = 0; j < 3; ++j) nnz_col[3 * b + j] = 3 * static_cast<Eigen::Index>(nb[b].size());
  SparseMatrix A(n, n);
  A.reserve(nnz_col);
  for (size_t b = 0; b < nb.size(); ++b)
    for (int j = 0; j < 3; ++j)
      for (int a : nb[b])
        for (int i = 0; i < 3; ++i) A.insert(3 * a + i, 3 * static_cast<Eigen::Index>(b) + j) = 0.0;
  A.makeCompressed();
  return A;
}

}  // namespace

Status assemble(const HexMesh& mesh, const Material& mat, const AssemblyParams& params,
                SparseMatrix& K, SparseMatrix* M, StageStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  Status s = mat.validate();
  if (!s) return s;
  if (params.quadrature < 1 || params.quadrature > 64)
    return Status::error("quadrature must have 1 to 64 points per direction");
  if (mesh.H.rows() == 0) return Status::error("the mesh has no hexahedra");
  const auto nb = node_neighbours(mesh);
  for (size_t v = 0; v < nb.size(); ++v)
    if (nb[v].empty())
      return Status::error("node " + std::to_string(v) +
                           " belongs to no hexahedron (its stiffness would be singular); remove unreferenced nodes first");
  K = make_pattern(nb);
  if (M) *M = K;
  const auto groups = colour_elements(mesh);
  const Hex8Quadrature quad = hex8_quadrature(params.quadrature);
  const int threads = params.threads > 0 ? params.threads
                                         : std::max(1u, std::thread::hardware_concurrency());
  const int* outer = K.outerIndexPtr();
  double* kv = K.valuePtr();
  double* mv = M ? M->valuePtr() : nullptr;
  std::vector<int> bad(threads, -1);

  // Position of row node a within column node b: offset of a in nb[b] (3 rows each).
  auto add_block = [&](double* values, int a, int b, const ElementMatrix& E, int la, int lb) {
    const auto& col = nb[b];
    const int k = static_cast<int>(std::lower_bound(col.begin(), col.end(), a) - col.begin());
    for (int j = 0; j < 3; ++j) {
      const int start = outer[3 * b + j] + 3 * k;
      for (int i = 0; i < 3; ++i) values[start + i] += E(3 * la + i, 3 * lb + j);
    }
  };
  for (const auto& group : groups) {
    auto work = [&](int t) {
      ElementMatrix Ke, Me;
      Corners X;
      for (size_t g = t; g < group.size(); g += threads) {
        const int h = group[g];
        for (int k = 0; k < 8; ++k) X.row(k) = mesh.V.row(mesh.H(h, k));
        if (!hex8_matrices(X, mat, quad, Ke, mv ? &Me : nullptr)) {
          if (bad[t] < 0) bad[t] = h;
          continue;
        }
        for (int a = 0; a < 8; ++a)
          for (int b = 0; b < 8; ++b) {
            add_block(kv, mesh.H(h, a), mesh.H(h, b), Ke, a, b);
            if (mv) add_block(mv, mesh.H(h, a), mesh.H(h, b), Me, a, b);
          }
      }
    };
    if (threads == 1 || group.size() < 64) {
      // small colours: serial, same element order as the threads would cover
      for (int t = 0; t < threads; ++t) work(t);
    } else {
      std::vector<std::thread> pool;
      for (int t = 0; t < threads; ++t) pool.emplace_back(work, t);
      for (auto& th : pool) th.join();
    }
  }
  for (int b : bad)
    if (b >= 0)
      return Status::error("hexahedron " + std::to_string(b) +
                           " has det J <= 0 at a quadrature point (inverted or degenerate)");
  if (stats) {
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats->add("hexes", static_cast<double>(mesh.H.rows()));
    stats->add("dofs", static_cast<double>(K.rows()));
    stats->add("nonzeros", static_cast<double>(K.nonZeros()));
    stats->add("colours", static_cast<double>(groups.size()));
  }
  return {};
}

}  // namespace hexmag::fem
