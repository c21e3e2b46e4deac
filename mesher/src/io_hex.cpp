// Hex and tet mesh files: Medit .mesh, legacy VTK .vtk, XML .vtu, Gmsh .msh 4.1.
#include <algorithm>
#include <cmath>
#include <map>
#include <string_view>

#include "hexmag/io.h"
#include "text_io.h"

namespace hexmag {

using detail::append_number;
using detail::kMaxCount;
using detail::Tokens;

const DataArray* MeshData::find_cell(const std::string& name) const {
  for (const auto& a : cell_data)
    if (a.name == name) return &a;
  return nullptr;
}
const DataArray* MeshData::find_point(const std::string& name) const {
  for (const auto& a : point_data)
    if (a.name == name) return &a;
  return nullptr;
}

std::string file_extension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return detail::lower(path.substr(dot));
}

namespace {

// Raw cells as read: vertex lists and VTK cell types, before the all-hex selection.
struct RawMesh {
  std::vector<double> xyz;
  std::vector<long long> conn;
  std::vector<long long> offsets;  // #cells + 1, offsets[0] == 0
  std::vector<int> types;          // VTK cell types
};

Status fail(const std::string& name, const std::string& what) {
  return Status::error(name + ": " + what);
}

// Reads `count` numbers into out; counts come from the file, so nothing is reserved up front.
template <class T>
bool read_numbers(Tokens& tk, long long count, std::vector<T>& out) {
  for (long long i = 0; i < count; ++i) {
    if constexpr (std::is_integral_v<T>) {
      long long v;
      if (!tk.next_int(v)) return false;
      out.push_back(static_cast<T>(v));
    } else {
      double v;
      if (!tk.next_double(v)) return false;
      out.push_back(v);
    }
  }
  return true;
}

bool plausible_count(long long n) { return n >= 0 && n < kMaxCount; }

// VTK cell types that are not volumes: skipped with a warning when reading a hex mesh.
bool is_lower_dim_vtk(int type) { return type >= 1 && type <= 9; }

// Keep the type-12 cells of a raw mesh, check indices and coordinates, and filter cell data.
Status finish_hex(const std::string& name, const RawMesh& raw, HexMesh& mesh, MeshData* data,
                  StageStats* stats) {
  const long long nv = static_cast<long long>(raw.xyz.size() / 3);
  const long long nc = static_cast<long long>(raw.types.size());
  std::vector<long long> keep;
  long long skipped = 0;
  for (long long c = 0; c < nc; ++c) {
    const long long n = raw.offsets[c + 1] - raw.offsets[c];
    if (raw.types[c] == 12) {
      if (n != 8) return fail(name, "cell " + std::to_string(c) + " is a hexahedron with " +
                                        std::to_string(n) + " vertices, not 8");
      keep.push_back(c);
    } else if (is_lower_dim_vtk(raw.types[c])) {
      ++skipped;
    } else {
      return fail(name, "cell " + std::to_string(c) + " has VTK type " +
                            std::to_string(raw.types[c]) + "; only all-hex meshes are read");
    }
  }
  if (keep.empty()) return fail(name, "no hexahedra in the file");
  for (double x : raw.xyz)
    if (!std::isfinite(x)) return fail(name, "a vertex coordinate is NaN or infinite");
  mesh.V.resize(nv, 3);
  for (long long i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) mesh.V(i, k) = raw.xyz[3 * i + k];
  mesh.H.resize(static_cast<Eigen::Index>(keep.size()), 8);
  for (size_t h = 0; h < keep.size(); ++h)
    for (int k = 0; k < 8; ++k) {
      const long long v = raw.conn[raw.offsets[keep[h]] + k];
      if (v < 0 || v >= nv)
        return fail(name, "hexahedron " + std::to_string(h) + " refers to vertex " +
                              std::to_string(v) + ", outside 0.." + std::to_string(nv - 1));
      mesh.H(static_cast<Eigen::Index>(h), k) = static_cast<int>(v);
    }
  if (skipped > 0 && stats)
    stats->warn(name + ": skipped " + std::to_string(skipped) +
                " lower-dimensional cells (points, lines, faces)");
  if (data && skipped > 0) {
    for (auto& a : data->cell_data) {
      std::vector<double> v;
      for (long long c : keep)
        v.insert(v.end(), a.values.begin() + c * a.components,
                 a.values.begin() + (c + 1) * a.components);
      a.values.swap(v);
    }
  }
  return {};
}

// ---- Medit ---------------------------------------------------------------------------------

// Sections a hex reader may meet, with their tuple length (entries per item).
const std::map<std::string, int>& medit_sections() {
  static const std::map<std::string, int> s = {
      {"vertices", 4},         {"edges", 3},         {"triangles", 4},
      {"quadrilaterals", 5},   {"tetrahedra", 5},    {"prisms", 7},
      {"pyramids", 6},         {"hexahedra", 9},     {"corners", 1},
      {"ridges", 1},           {"requiredvertices", 1}, {"requirededges", 1},
      {"requiredtriangles", 1}, {"requiredquadrilaterals", 1}, {"normals", 3},
      {"tangents", 3},         {"normalatvertices", 2}, {"tangentatvertices", 2}};
  return s;
}

Status parse_medit(const std::string& content, const std::string& name, HexMesh& mesh,
                   MeshData* data, StageStats* stats) {
  Tokens tk(content, '#');
  RawMesh raw;
  std::vector<double> refs;
  std::string_view tok;
  bool seen_version = false, seen_end = false;
  while (tk.next(tok)) {
    const std::string key = detail::lower(tok);
    if (key == "meshversionformatted") {
      long long v;
      if (!tk.next_int(v) || v < 1 || v > 4)
        return fail(name, "bad MeshVersionFormatted at line " + std::to_string(tk.line()));
      seen_version = true;
      continue;
    }
    if (key == "dimension") {
      long long d;
      if (!tk.next_int(d) || d != 3)
        return fail(name, "only 3-dimensional meshes are read (Dimension at line " +
                              std::to_string(tk.line()) + ")");
      continue;
    }
    if (key == "end") {
      seen_end = true;
      break;
    }
    auto it = medit_sections().find(key);
    if (it == medit_sections().end())
      return fail(name, "unknown keyword '" + std::string(tok.substr(0, 40)) + "' at line " +
                            std::to_string(tk.line()));
    long long n;
    if (!tk.next_int(n) || !plausible_count(n))
      return fail(name, "bad count after " + std::string(tok) + " at line " +
                            std::to_string(tk.line()));
    const int width = it->second;
    if (key == "vertices") {
      if (!raw.xyz.empty()) return fail(name, "two Vertices sections");
      for (long long i = 0; i < n; ++i) {
        double x[4];
        for (double& c : x)
          if (!tk.next_double(c))
            return fail(name, "truncated or garbled Vertices section (vertex " +
                                  std::to_string(i + 1) + " of " + std::to_string(n) + ")");
        raw.xyz.insert(raw.xyz.end(), x, x + 3);
      }
    } else if (key == "hexahedra") {
      for (long long i = 0; i < n; ++i) {
        for (int k = 0; k < 8; ++k) {
          long long v;
          if (!tk.next_int(v))
            return fail(name, "truncated or garbled Hexahedra section (hexahedron " +
                                  std::to_string(i + 1) + " of " + std::to_string(n) + ")");
          raw.conn.push_back(v - 1);  // Medit is 1-based
        }
        double ref;
        if (!tk.next_double(ref))
          return fail(name, "truncated Hexahedra section (hexahedron " + std::to_string(i + 1) +
                                " has no reference)");
        refs.push_back(ref);
        raw.types.push_back(12);
      }
    } else if (key == "tetrahedra" || key == "prisms" || key == "pyramids") {
      if (n > 0)
        return fail(name, "contains " + std::to_string(n) + " " + key +
                              "; only all-hex meshes are read");
    } else {
      for (long long i = 0; i < n * width; ++i)
        if (!tk.next(tok)) return fail(name, "truncated " + key + " section");
      if (n > 0 && stats) stats->warn(name + ": skipped " + std::to_string(n) + " " + key);
    }
  }
  if (!seen_version && raw.types.empty()) return fail(name, "not a Medit .mesh file");
  if (!seen_end && stats) stats->warn(name + ": no End keyword (file may be truncated)");
  raw.offsets.resize(raw.types.size() + 1);
  for (size_t c = 0; c <= raw.types.size(); ++c) raw.offsets[c] = static_cast<long long>(8 * c);
  if (data) {
    *data = MeshData{};
    if (std::any_of(refs.begin(), refs.end(), [](double r) { return r != 0; }))
      data->cell_data.push_back({"ref", 1, refs, true});
  }
  return finish_hex(name, raw, mesh, data, stats);
}

// ---- legacy VTK ----------------------------------------------------------------------------

// Read one attribute block array (SCALARS/VECTORS/NORMALS/TENSORS/FIELD entries) of `tuples`.
Status read_vtk_array(Tokens& tk, const std::string& name, const std::string& kind,
                      long long tuples, std::vector<DataArray>& out) {
  std::string_view tok;
  DataArray a;
  if (!tk.next(tok)) return fail(name, "truncated " + kind + " header");
  a.name = std::string(tok);
  if (!tk.next(tok)) return fail(name, "truncated " + kind + " header");
  const std::string type = detail::lower(tok);
  a.integer = type.find("int") != std::string::npos || type.find("char") != std::string::npos ||
              type == "vtkidtype" || type.find("long") != std::string::npos;
  if (kind == "scalars") {
    // optional component count, then LOOKUP_TABLE name
    if (!tk.next(tok)) return fail(name, "truncated SCALARS header");
    long long nc = 1;
    if (detail::parse_int(tok, nc)) {
      if (nc < 1 || nc > 4) return fail(name, "SCALARS with " + std::to_string(nc) + " components");
      if (!tk.next(tok)) return fail(name, "truncated SCALARS header");
    }
    if (detail::lower(tok) != "lookup_table" || !tk.next(tok))
      return fail(name, "SCALARS " + a.name + " without LOOKUP_TABLE");
    a.components = static_cast<int>(nc);
  } else if (kind == "vectors" || kind == "normals") {
    a.components = 3;
  } else if (kind == "tensors") {
    a.components = 9;
  }
  if (!read_numbers(tk, tuples * a.components, a.values))
    return fail(name, "truncated or garbled data array " + a.name);
  out.push_back(std::move(a));
  return {};
}

Status read_vtk_field(Tokens& tk, const std::string& name, long long expected_tuples,
                      std::vector<DataArray>* out) {
  std::string_view tok;
  long long narrays;
  if (!tk.next(tok) || !tk.next_int(narrays) || !plausible_count(narrays) || narrays > 4096)
    return fail(name, "bad FIELD header");
  for (long long i = 0; i < narrays; ++i) {
    DataArray a;
    long long nc, nt;
    if (!tk.next(tok)) return fail(name, "truncated FIELD");
    a.name = std::string(tok);
    if (!tk.next_int(nc) || !tk.next_int(nt) || nc < 1 || nc > 1024 || !plausible_count(nt) ||
        !tk.next(tok))
      return fail(name, "bad FIELD array header for " + a.name);
    const std::string type = detail::lower(tok);
    a.components = static_cast<int>(nc);
    a.integer = type.find("int") != std::string::npos || type == "vtkidtype";
    if (!plausible_count(nc * nt) || !read_numbers(tk, nc * nt, a.values))
      return fail(name, "truncated or garbled FIELD array " + a.name);
    if (out && nt == expected_tuples) out->push_back(std::move(a));
  }
  return {};
}

Status parse_vtk(const std::string& content, const std::string& name, HexMesh& mesh,
                 MeshData* data, StageStats* stats) {
  // Three header lines: version, title, ASCII|BINARY.
  size_t pos = 0;
  std::string_view lines[3];
  for (auto& l : lines) {
    if (pos >= content.size()) return fail(name, "truncated legacy VTK header");
    size_t e = content.find('\n', pos);
    if (e == std::string::npos) e = content.size();
    l = std::string_view(content).substr(pos, e - pos);
    pos = e + 1;
  }
  if (lines[0].rfind("# vtk DataFile Version", 0) != 0)
    return fail(name, "not a legacy VTK file (first line is not '# vtk DataFile Version')");
  std::string fmt = detail::lower(lines[2]);
  while (!fmt.empty() && std::isspace(static_cast<unsigned char>(fmt.back()))) fmt.pop_back();
  if (fmt == "binary") return fail(name, "binary legacy VTK is not supported; write it as ASCII");
  if (fmt != "ascii") return fail(name, "third line must be ASCII or BINARY");

  Tokens tk(content, '\0', pos);
  std::string_view tok;
  if (!tk.next(tok) || detail::lower(tok) != "dataset" || !tk.next(tok) ||
      detail::lower(tok) != "unstructured_grid")
    return fail(name, "only DATASET UNSTRUCTURED_GRID is read");

  RawMesh raw;
  MeshData local;
  bool have_points = false, have_cells = false, have_types = false;
  std::vector<DataArray>* attr = nullptr;  // current POINT_DATA / CELL_DATA block
  long long attr_tuples = 0;
  while (tk.next(tok)) {
    const std::string key = detail::lower(tok);
    if (key == "points") {
      long long n;
      if (have_points || !tk.next_int(n) || !plausible_count(n) || !tk.next(tok))
        return fail(name, "bad POINTS header");
      if (!read_numbers(tk, 3 * n, raw.xyz)) return fail(name, "truncated or garbled POINTS");
      have_points = true;
    } else if (key == "cells") {
      long long a, b;
      if (have_cells || !tk.next_int(a) || !tk.next_int(b) || !plausible_count(a) ||
          !plausible_count(b))
        return fail(name, "bad CELLS header");
      std::string_view peek;
      Tokens save = tk;
      if (tk.next(peek) && detail::lower(peek) == "offsets") {
        // VTK 5 layout: OFFSETS type a values, CONNECTIVITY type b values.
        if (!tk.next(tok) || !read_numbers(tk, a, raw.offsets))
          return fail(name, "truncated or garbled OFFSETS");
        if (!tk.next(tok) || detail::lower(tok) != "connectivity" || !tk.next(tok) ||
            !read_numbers(tk, b, raw.conn))
          return fail(name, "truncated or garbled CONNECTIVITY");
        if (raw.offsets.empty() || raw.offsets[0] != 0 || raw.offsets.back() != b)
          return fail(name, "OFFSETS do not span CONNECTIVITY");
        for (size_t i = 1; i < raw.offsets.size(); ++i)
          if (raw.offsets[i] < raw.offsets[i - 1]) return fail(name, "OFFSETS decrease");
      } else {
        tk = save;
        raw.offsets.push_back(0);
        long long used = 0;
        for (long long c = 0; c < a; ++c) {
          long long n;
          if (!tk.next_int(n) || n < 0 || used + 1 + n > b)
            return fail(name, "truncated or garbled CELLS (cell " + std::to_string(c) + ")");
          if (!read_numbers(tk, n, raw.conn))
            return fail(name, "truncated or garbled CELLS (cell " + std::to_string(c) + ")");
          used += 1 + n;
          raw.offsets.push_back(static_cast<long long>(raw.conn.size()));
        }
        if (used != b) return fail(name, "CELLS size " + std::to_string(b) + " does not match");
      }
      have_cells = true;
    } else if (key == "cell_types") {
      long long n;
      if (have_types || !tk.next_int(n) || !plausible_count(n))
        return fail(name, "bad CELL_TYPES header");
      if (!read_numbers(tk, n, raw.types)) return fail(name, "truncated or garbled CELL_TYPES");
      have_types = true;
    } else if (key == "point_data" || key == "cell_data") {
      if (!tk.next_int(attr_tuples) || !plausible_count(attr_tuples))
        return fail(name, "bad " + key + " header");
      attr = key == "point_data" ? &local.point_data : &local.cell_data;
    } else if (key == "scalars" || key == "vectors" || key == "normals" || key == "tensors") {
      if (!attr) return fail(name, key + " outside POINT_DATA/CELL_DATA");
      Status s = read_vtk_array(tk, name, key, attr_tuples, *attr);
      if (!s) return s;
    } else if (key == "field") {
      Status s = read_vtk_field(tk, name, attr_tuples, attr);
      if (!s) return s;
    } else if (key == "lookup_table") {
      long long n;
      if (!tk.next(tok) || !tk.next_int(n) || !plausible_count(n)) return fail(name, "bad LOOKUP_TABLE");
      std::vector<double> skip;
      if (!read_numbers(tk, 4 * n, skip)) return fail(name, "truncated LOOKUP_TABLE");
    } else if (key == "metadata") {
      long long n;
      if (!tk.next(tok) || detail::lower(tok) != "information" || !tk.next_int(n) || n != 0)
        return fail(name, "METADATA blocks other than 'INFORMATION 0' are not supported");
    } else {
      return fail(name, "unexpected keyword '" + std::string(tok.substr(0, 40)) + "' at line " +
                            std::to_string(tk.line()));
    }
  }
  if (!have_points) return fail(name, "no POINTS");
  if (!have_cells || !have_types) return fail(name, "no CELLS or CELL_TYPES");
  if (raw.types.size() + 1 != raw.offsets.size())
    return fail(name, "CELL_TYPES count " + std::to_string(raw.types.size()) +
                          " differs from the number of cells " +
                          std::to_string(raw.offsets.size() - 1));
  const size_t nv = raw.xyz.size() / 3, nc = raw.types.size();
  for (const auto& a : local.point_data)
    if (a.values.size() != nv * a.components) return fail(name, "POINT_DATA size mismatch");
  for (const auto& a : local.cell_data)
    if (a.values.size() != nc * a.components) return fail(name, "CELL_DATA size mismatch");
  if (data) *data = std::move(local);
  return finish_hex(name, raw, mesh, data, stats);
}

// ---- XML VTU -------------------------------------------------------------------------------

struct XmlTag {
  std::string name;  // lower-case; "/piece" for a closing tag
  std::map<std::string, std::string> attrs;
  size_t body = 0;  // offset just past '>'
};

// Next tag at or after pos; false at end or on a malformed tag.
bool next_tag(const std::string& s, size_t& pos, XmlTag& tag, bool& malformed) {
  malformed = false;
  for (;;) {
    const size_t lt = s.find('<', pos);
    if (lt == std::string::npos) return false;
    if (s.compare(lt, 4, "<!--") == 0) {
      const size_t e = s.find("-->", lt + 4);
      if (e == std::string::npos) return malformed = true, false;
      pos = e + 3;
      continue;
    }
    if (s.compare(lt, 2, "<?") == 0) {
      const size_t e = s.find("?>", lt + 2);
      if (e == std::string::npos) return malformed = true, false;
      pos = e + 2;
      continue;
    }
    const size_t gt = s.find('>', lt);
    if (gt == std::string::npos) return malformed = true, false;
    std::string_view in(s.data() + lt + 1, gt - lt - 1);
    if (!in.empty() && in.back() == '/') in.remove_suffix(1);
    size_t i = 0;
    while (i < in.size() && !std::isspace(static_cast<unsigned char>(in[i]))) ++i;
    tag.name = detail::lower(in.substr(0, i));
    tag.attrs.clear();
    while (i < in.size()) {
      while (i < in.size() && std::isspace(static_cast<unsigned char>(in[i]))) ++i;
      if (i >= in.size()) break;
      const size_t eq = in.find('=', i);
      if (eq == std::string_view::npos || eq + 1 >= in.size()) return malformed = true, false;
      std::string key = detail::lower(in.substr(i, eq - i));
      const char q = in[eq + 1];
      if (q != '"' && q != '\'') return malformed = true, false;
      const size_t end = in.find(q, eq + 2);
      if (end == std::string_view::npos) return malformed = true, false;
      tag.attrs[key] = std::string(in.substr(eq + 2, end - eq - 2));
      i = end + 1;
    }
    tag.body = gt + 1;
    pos = gt + 1;
    return true;
  }
}

Status parse_vtu(const std::string& content, const std::string& name, HexMesh& mesh,
                 MeshData* data, StageStats* stats) {
  size_t pos = 0;
  XmlTag tag;
  bool malformed = false;
  std::string section;  // points | cells | pointdata | celldata
  long long np = -1, nc = -1;
  int pieces = 0;
  bool is_vtkfile = false;
  RawMesh raw;
  std::vector<long long> offsets;
  MeshData local;
  while (next_tag(content, pos, tag, malformed)) {
    const std::string& t = tag.name;
    if (t == "vtkfile") {
      if (tag.attrs["type"] != "UnstructuredGrid")
        return fail(name, "VTKFile type is not UnstructuredGrid");
      if (tag.attrs.count("compressor"))
        return fail(name, "compressed VTU is not supported; write ASCII data arrays");
      is_vtkfile = true;
    } else if (t == "piece") {
      if (++pieces > 1) return fail(name, "VTU with several pieces is not supported");
      if (!detail::parse_int(tag.attrs["numberofpoints"], np) || !plausible_count(np) ||
          !detail::parse_int(tag.attrs["numberofcells"], nc) || !plausible_count(nc))
        return fail(name, "Piece without valid NumberOfPoints/NumberOfCells");
    } else if (t == "points" || t == "cells" || t == "pointdata" || t == "celldata") {
      section = t;
    } else if (t == "/points" || t == "/cells" || t == "/pointdata" || t == "/celldata") {
      section.clear();
    } else if (t == "appendeddata") {
      return fail(name, "appended VTU data is not supported; write ASCII data arrays");
    } else if (t == "dataarray") {
      if (np < 0) return fail(name, "DataArray outside a Piece");
      const std::string format = tag.attrs.count("format") ? tag.attrs["format"] : "ascii";
      if (format != "ascii")
        return fail(name, "VTU DataArray format '" + format + "' is not supported; use ascii");
      long long ncomp = 1;
      if (tag.attrs.count("numberofcomponents") &&
          (!detail::parse_int(tag.attrs["numberofcomponents"], ncomp) || ncomp < 1 || ncomp > 1024))
        return fail(name, "bad NumberOfComponents");
      const size_t end = content.find('<', tag.body);
      if (end == std::string::npos) return fail(name, "unterminated DataArray");
      Tokens tk(std::string_view(content).substr(tag.body, end - tag.body));
      const std::string arr = tag.attrs["name"];
      const std::string type = detail::lower(tag.attrs["type"]);
      auto count_ok = [&](size_t got, long long want) {
        return static_cast<long long>(got) == want && tk.at_end();
      };
      if (section == "points") {
        if (ncomp != 3) return fail(name, "Points array must have 3 components");
        if (!read_numbers(tk, 3 * np, raw.xyz) || !count_ok(raw.xyz.size(), 3 * np))
          return fail(name, "Points array does not hold 3 x " + std::to_string(np) + " numbers");
      } else if (section == "cells") {
        if (arr == "connectivity") {
          while (!tk.at_end()) {
            long long v;
            if (!tk.next_int(v)) return fail(name, "garbled connectivity");
            raw.conn.push_back(v);
          }
        } else if (arr == "offsets") {
          if (!read_numbers(tk, nc, offsets) || !count_ok(offsets.size(), nc))
            return fail(name, "offsets array does not hold " + std::to_string(nc) + " numbers");
        } else if (arr == "types") {
          if (!read_numbers(tk, nc, raw.types) || !count_ok(raw.types.size(), nc))
            return fail(name, "types array does not hold " + std::to_string(nc) + " numbers");
        }
      } else if (section == "pointdata" || section == "celldata") {
        DataArray a;
        a.name = arr;
        a.components = static_cast<int>(ncomp);
        a.integer = type.find("int") != std::string::npos;
        const long long n = (section == "pointdata" ? np : nc) * ncomp;
        if (!plausible_count(n) || !read_numbers(tk, n, a.values) || !count_ok(a.values.size(), n))
          return fail(name, "data array '" + arr + "' does not hold " + std::to_string(n) +
                                " numbers");
        (section == "pointdata" ? local.point_data : local.cell_data).push_back(std::move(a));
      }
      pos = end;
    }
  }
  if (malformed) return fail(name, "malformed XML tag");
  if (!is_vtkfile) return fail(name, "not a VTK XML file (no VTKFile element)");
  if (np < 0) return fail(name, "no Piece");
  if (static_cast<long long>(raw.xyz.size()) != 3 * np) return fail(name, "no Points array");
  if (static_cast<long long>(offsets.size()) != nc || static_cast<long long>(raw.types.size()) != nc)
    return fail(name, "missing offsets or types array");
  raw.offsets.push_back(0);
  for (long long o : offsets) {
    if (o < raw.offsets.back() || o > static_cast<long long>(raw.conn.size()))
      return fail(name, "offsets do not increase within connectivity");
    raw.offsets.push_back(o);
  }
  if (data) *data = std::move(local);
  return finish_hex(name, raw, mesh, data, stats);
}

// ---- writers -------------------------------------------------------------------------------

void append_points(std::string& out, const Eigen::MatrixX3d& V) {
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    for (int k = 0; k < 3; ++k) {
      append_number(out, V(i, k));
      out += k < 2 ? ' ' : '\n';
    }
  }
}

void append_values(std::string& out, const DataArray& a) {
  const size_t per_line = static_cast<size_t>(std::max(1, a.components));
  for (size_t i = 0; i < a.values.size(); ++i) {
    if (a.integer)
      append_number(out, static_cast<long long>(std::llround(a.values[i])));
    else
      append_number(out, a.values[i]);
    out += (i + 1) % per_line == 0 ? '\n' : ' ';
  }
}

Status check_data(const std::string& path, const MeshData* data, size_t nv, size_t nc) {
  if (!data) return {};
  for (const auto& a : data->point_data)
    if (a.values.size() != nv * a.components)
      return fail(path, "point data '" + a.name + "' has the wrong size");
  for (const auto& a : data->cell_data)
    if (a.values.size() != nc * a.components)
      return fail(path, "cell data '" + a.name + "' has the wrong size");
  return {};
}

template <int N, int Opts>
std::string vtk_legacy(const Eigen::MatrixX3d& V, const Eigen::Matrix<int, Eigen::Dynamic, N, Opts>& C,
                       int cell_type, const MeshData* data) {
  std::string out = "# vtk DataFile Version 3.0\nhexmag\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  out += "POINTS " + std::to_string(V.rows()) + " double\n";
  append_points(out, V);
  out += "CELLS " + std::to_string(C.rows()) + " " + std::to_string(C.rows() * (N + 1)) + "\n";
  for (Eigen::Index c = 0; c < C.rows(); ++c) {
    out += std::to_string(N);
    for (int k = 0; k < N; ++k) {
      out += ' ';
      append_number(out, C(c, k));
    }
    out += '\n';
  }
  out += "CELL_TYPES " + std::to_string(C.rows()) + "\n";
  for (Eigen::Index c = 0; c < C.rows(); ++c) out += std::to_string(cell_type) + "\n";
  auto block = [&](const char* head, const std::vector<DataArray>& arrs, Eigen::Index n) {
    if (arrs.empty()) return;
    out += std::string(head) + " " + std::to_string(n) + "\nFIELD FieldData " +
           std::to_string(arrs.size()) + "\n";
    for (const auto& a : arrs) {
      out += a.name + " " + std::to_string(a.components) + " " + std::to_string(n) +
             (a.integer ? " int\n" : " double\n");
      append_values(out, a);
    }
  };
  if (data) {
    block("CELL_DATA", data->cell_data, C.rows());
    block("POINT_DATA", data->point_data, V.rows());
  }
  return out;
}

std::string vtu(const HexMesh& m, const MeshData* data) {
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
      "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n";
  out += "<Piece NumberOfPoints=\"" + std::to_string(m.V.rows()) + "\" NumberOfCells=\"" +
         std::to_string(m.H.rows()) + "\">\n";
  auto arrays = [&](const char* tagname, const std::vector<DataArray>& arrs) {
    out += std::string("<") + tagname + ">\n";
    for (const auto& a : arrs) {
      out += std::string("<DataArray type=\"") + (a.integer ? "Int32" : "Float64") +
             "\" Name=\"" + a.name + "\" NumberOfComponents=\"" + std::to_string(a.components) +
             "\" format=\"ascii\">\n";
      append_values(out, a);
      out += "</DataArray>\n";
    }
    out += std::string("</") + tagname + ">\n";
  };
  if (data) {
    arrays("PointData", data->point_data);
    arrays("CellData", data->cell_data);
  }
  out += "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  append_points(out, m.V);
  out += "</DataArray>\n</Points>\n<Cells>\n";
  out += "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (Eigen::Index h = 0; h < m.H.rows(); ++h) {
    for (int k = 0; k < 8; ++k) {
      append_number(out, m.H(h, k));
      out += k < 7 ? ' ' : '\n';
    }
  }
  out += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (Eigen::Index h = 0; h < m.H.rows(); ++h) out += std::to_string(8 * (h + 1)) + "\n";
  out += "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (Eigen::Index h = 0; h < m.H.rows(); ++h) out += "12\n";
  out += "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

template <int N, int Opts>
std::string medit(const Eigen::MatrixX3d& V, const Eigen::Matrix<int, Eigen::Dynamic, N, Opts>& C,
                  const char* section) {
  std::string out = "MeshVersionFormatted 2\nDimension 3\nVertices\n" +
                    std::to_string(V.rows()) + "\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    for (int k = 0; k < 3; ++k) {
      append_number(out, V(i, k));
      out += ' ';
    }
    out += "0\n";
  }
  out += std::string(section) + "\n" + std::to_string(C.rows()) + "\n";
  for (Eigen::Index c = 0; c < C.rows(); ++c) {
    for (int k = 0; k < N; ++k) {
      append_number(out, C(c, k) + 1);
      out += ' ';
    }
    out += "1\n";
  }
  out += "End\n";
  return out;
}

std::string gmsh41(const HexMesh& m) {
  const Eigen::Vector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
  std::string out = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 0 1\n1";
  for (int k = 0; k < 3; ++k) out += ' ' + std::to_string(lo[k]);
  for (int k = 0; k < 3; ++k) out += ' ' + std::to_string(hi[k]);
  out += " 0 0\n$EndEntities\n$Nodes\n";
  const std::string nv = std::to_string(m.V.rows()), nh = std::to_string(m.H.rows());
  out += "1 " + nv + " 1 " + nv + "\n3 1 0 " + nv + "\n";
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) out += std::to_string(i + 1) + "\n";
  append_points(out, m.V);
  out += "$EndNodes\n$Elements\n1 " + nh + " 1 " + nh + "\n3 1 5 " + nh + "\n";
  for (Eigen::Index h = 0; h < m.H.rows(); ++h) {
    out += std::to_string(h + 1);
    for (int k = 0; k < 8; ++k) out += ' ' + std::to_string(m.H(h, k) + 1);
    out += '\n';
  }
  out += "$EndElements\n";
  return out;
}

}  // namespace

Status read_hex_mesh_from_string(const std::string& content, const std::string& ext,
                                 const std::string& name, HexMesh& mesh, MeshData* data,
                                 StageStats* stats) {
  if (content.empty()) return fail(name, "empty file");
  if (ext == ".mesh") return parse_medit(content, name, mesh, data, stats);
  if (ext == ".vtk") return parse_vtk(content, name, mesh, data, stats);
  if (ext == ".vtu") return parse_vtu(content, name, mesh, data, stats);
  return fail(name, "unknown hex mesh format '" + ext + "' (expected .mesh, .vtk or .vtu)");
}

Status read_hex_mesh(const std::string& path, HexMesh& mesh, MeshData* data, StageStats* stats) {
  std::string content;
  Status s = detail::read_file(path, content);
  if (!s) return s;
  return read_hex_mesh_from_string(content, file_extension(path), path, mesh, data, stats);
}

Status write_hex_mesh(const std::string& path, const HexMesh& mesh, const MeshData* data) {
  Status s = check_data(path, data, mesh.V.rows(), mesh.H.rows());
  if (!s) return s;
  const std::string ext = file_extension(path);
  if (ext == ".vtk") return detail::write_file(path, vtk_legacy(mesh.V, mesh.H, 12, data));
  if (ext == ".vtu") return detail::write_file(path, vtu(mesh, data));
  if (ext == ".mesh") return detail::write_file(path, medit(mesh.V, mesh.H, "Hexahedra"));
  if (ext == ".msh") {
    if (mesh.V.rows() == 0) return fail(path, "cannot write an empty mesh");
    return detail::write_file(path, gmsh41(mesh));
  }
  return fail(path, "unknown hex mesh format '" + ext + "' (expected .vtu, .vtk, .mesh or .msh)");
}

Status write_tet_mesh(const std::string& path, const TetMesh& mesh, const MeshData* data) {
  Status s = check_data(path, data, mesh.V.rows(), mesh.T.rows());
  if (!s) return s;
  const std::string ext = file_extension(path);
  if (ext == ".vtk") return detail::write_file(path, vtk_legacy(mesh.V, mesh.T, 10, data));
  if (ext == ".mesh") return detail::write_file(path, medit(mesh.V, mesh.T, "Tetrahedra"));
  return fail(path, "unknown tet mesh format '" + ext + "' (expected .vtk or .mesh)");
}

}  // namespace hexmag
