#pragma once
// Entry points of the OpenMesh adapter, declared without OpenMesh types.
#include <string>

#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag::openmesh {

/// Read the bytes of an .obj, or .stl (ASCII or binary) file with OpenMesh's readers into a
/// raw triangle list; polygons counts faces split into fans.  Never allocates more than the
/// bytes can hold: a reader that reports more is stopped with an error.
Status read_surface(const std::string& content, const std::string& ext, const std::string& name,
                    TriMesh& surf, long long& polygons);

}  // namespace hexmag::openmesh
