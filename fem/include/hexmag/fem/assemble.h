#pragma once
/// @file assemble.h
/// Global stiffness and consistent mass of a hex mesh: the sparsity pattern is built once from
/// the node adjacency, and elements are assembled in parallel by colour (no two elements of a
/// colour share a node), so the sums come out bit-identical on any thread count.
#include <Eigen/SparseCore>

#include "hexmag/fem/hex8.h"
#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag::fem {

using SparseMatrix = Eigen::SparseMatrix<double>;  ///< column-major, full symmetric storage

/// Make every cell positively oriented.  A cell whose 8 corner Jacobians are all negative is
/// listed with the opposite handedness and is reordered (0123 <-> 4567); one with mixed signs is
/// tangled and is an error.
/// @param[in,out] mesh   #V x 3, #H x 8
/// @param[out] reoriented  number of cells reordered
Status orient_cells(HexMesh& mesh, long long* reoriented = nullptr);

struct AssemblyParams {
  int quadrature = 10;  ///< Gauss points per direction (the paper: 10^3 per hex)
  int threads = 0;      ///< 0: all hardware threads
};

/// Assemble K (and M if asked) for 3 dofs per node, node-major (dof 3v + i).
/// @param[in]  mesh  positively oriented (see orient_cells), every node in some hexahedron
/// @param[out] K     3#V x 3#V stiffness, symmetric positive semi-definite
/// @param[out] M     nullptr, or 3#V x 3#V consistent mass
/// @return error if an element has det J <= 0 at a quadrature point
Status assemble(const HexMesh& mesh, const Material& mat, const AssemblyParams& params,
                SparseMatrix& K, SparseMatrix* M = nullptr, StageStats* stats = nullptr);

}  // namespace hexmag::fem
