#pragma once
/// @file io.h
/// Reading and writing meshes.  Every reader validates what it reads (counts, index ranges,
/// finite coordinates) and never allocates what a file merely claims; a failure is a Status whose
/// message names the file and the problem.
#include <string>
#include <vector>

#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag {

/// One named array of point or cell data: values.size() == count * components, tuple-major.
struct DataArray {
  std::string name;
  int components = 1;
  std::vector<double> values;
  bool integer = false;  ///< written as Int32 (region ids, flags) instead of Float64
};

/// Point and cell data carried with a mesh to and from .vtu / .vtk (for ParaView).
struct MeshData {
  std::vector<DataArray> point_data;  ///< each with #V tuples
  std::vector<DataArray> cell_data;   ///< each with #cells tuples
  /// The array called name, or nullptr.
  const DataArray* find_cell(const std::string& name) const;
  const DataArray* find_point(const std::string& name) const;
};

// ---- triangle surfaces ---------------------------------------------------------------------

/// Read a triangle surface (.off, .obj, .stl ASCII or binary, .ply) through OpenMesh's readers,
/// without building topology, so that problems stay visible to check_surface.  Polygons with more
/// than 3 corners are split into fans (counted in stats).  Unreferenced vertices are kept.
/// @param[out] surf  #V x 3 positions, #F x 3 triangles as listed in the file
/// @return error if the file is unreadable, empty, not a known format, or has indices out of range
Status read_surface(const std::string& path, TriMesh& surf, StageStats* stats = nullptr);

/// As read_surface, from the bytes of a file whose extension (".off", ...) names the format.
/// @param[in] name  used in error messages
Status read_surface_from_string(const std::string& content, const std::string& ext,
                                const std::string& name, TriMesh& surf,
                                StageStats* stats = nullptr);

/// Write a triangle surface as .off or .ply (ASCII), optionally with one RGB colour per face.
/// @param[in] face_colors  nullptr, or #F x 3 values in 0..255
Status write_surface(const std::string& path, const TriMesh& surf,
                     const Eigen::MatrixX3i* face_colors = nullptr);

// ---- hex meshes ----------------------------------------------------------------------------

/// Read an all-hex mesh: Medit .mesh (Vertices, Hexahedra), legacy VTK .vtk (ASCII, classic
/// CELLS or VTK 5 OFFSETS/CONNECTIVITY layout, cell type 12), XML .vtu (ASCII data arrays).
/// Lower-dimensional cells (points, lines, triangles, quads) are skipped with a warning; any
/// other volume cell is an error.
/// @param[out] mesh  #V x 3, #H x 8 in VTK order
/// @param[out] data  point and cell data found in the file (.vtk, .vtu; Medit refs as "ref")
Status read_hex_mesh(const std::string& path, HexMesh& mesh, MeshData* data = nullptr,
                     StageStats* stats = nullptr);

/// As read_hex_mesh, from the bytes of a file; ext (".mesh", ".vtk", ".vtu") names the format.
Status read_hex_mesh_from_string(const std::string& content, const std::string& ext,
                                 const std::string& name, HexMesh& mesh,
                                 MeshData* data = nullptr, StageStats* stats = nullptr);

/// Write an all-hex mesh in the format the extension names: .mesh, .vtk (ASCII, classic layout),
/// .vtu (ASCII XML, with data), .msh (Gmsh 4.1 ASCII).  Data arrays go to .vtk and .vtu.
Status write_hex_mesh(const std::string& path, const HexMesh& mesh,
                      const MeshData* data = nullptr);

// ---- tet meshes ----------------------------------------------------------------------------

/// Write a tet mesh as .vtk (cell type 10) or .mesh (Tetrahedra).
Status write_tet_mesh(const std::string& path, const TetMesh& mesh,
                      const MeshData* data = nullptr);

/// Lower-case extension of a path including the dot (".vtu"), or "" when there is none.
std::string file_extension(const std::string& path);

}  // namespace hexmag
