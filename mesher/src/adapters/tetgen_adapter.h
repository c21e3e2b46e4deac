#pragma once
// Entry point of the TetGen adapter, declared without TetGen types.
#include <string>

#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag::tetgen {

/// Run TetGen's tetrahedralize() on a triangle surface with the given switches (e.g. "pzQYq1.5").
/// @param[out] tets  TetGen's points and tets as it returns them (its own orientation)
/// @return error naming TetGen's complaint (it throws an int code), or no tets
Status tetrahedralize(const TriMesh& surf, const std::string& switches, TetMesh& tets);

}  // namespace hexmag::tetgen
