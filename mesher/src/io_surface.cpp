// Writing triangle surfaces: OFF and ASCII PLY, with optional per-face colours.
#include <algorithm>
#include <string_view>
#include <vector>

#include "adapters/openmesh_adapters.h"
#include "hexmag/io.h"
#include "text_io.h"

namespace hexmag {
namespace detail {

// OFF is read here rather than by OpenMesh: OpenMesh's OFF reader allocates whatever the header
// or a face line claims (one face claiming 3e8 corners cost 7 GB and 27 s) and reads 'nan' as an
// empty mesh.  This reader is strict, line-based, and keeps full double precision.
Status parse_off(const std::string& content, const std::string& name, TriMesh& surf,
                 long long& polygons) {
  auto fail = [&](const std::string& what, size_t line) {
    return Status::error(name + ": " + what + " (line " + std::to_string(line) + ")");
  };
  size_t pos = 0, line = 0;
  // Next non-blank, non-comment line, split into tokens.
  std::vector<std::string_view> tok;
  auto next_line = [&]() {
    while (pos < content.size()) {
      size_t e = content.find('\n', pos);
      if (e == std::string::npos) e = content.size();
      std::string_view l(content.data() + pos, e - pos);
      pos = e + 1;
      ++line;
      if (const size_t h = l.find('#'); h != std::string_view::npos) l = l.substr(0, h);
      tok.clear();
      Tokens t(l);
      std::string_view w;
      while (t.next(w)) tok.push_back(w);
      if (!tok.empty()) return true;
    }
    return false;
  };
  if (!next_line()) return Status::error(name + ": empty file");
  std::string head = lower(tok[0]);
  if (head.size() < 3 || head.compare(head.size() - 3, 3, "off") != 0)
    return fail("not an OFF file (no OFF header)", line);
  const std::string prefix = head.substr(0, head.size() - 3);
  for (char c : prefix)
    if (c != 's' && c != 't' && c != 'c' && c != 'n')
      return fail("only 3-D OFF is read (header '" + std::string(tok[0]) + "')", line);
  size_t first = 1;
  if (tok.size() > 1 && lower(tok[1]) == "binary") return fail("binary OFF is not supported", line);
  if (tok.size() <= first) {  // counts on the next line
    if (!next_line()) return Status::error(name + ": truncated OFF header");
    first = 0;
  }
  long long nv, nf;
  if (tok.size() < first + 2 || !parse_int(tok[first], nv) || !parse_int(tok[first + 1], nf) ||
      nv < 0 || nf < 0)
    return fail("bad vertex/face counts", line);
  // Every vertex line holds at least 6 bytes and every face line at least 8: a header claiming
  // more than the file can hold is rejected before anything is allocated.
  const long long room = static_cast<long long>(content.size());
  if (nv > room / 6 || nf > room / 8)
    return fail("counts " + std::to_string(nv) + " vertices, " + std::to_string(nf) +
                    " faces exceed what the file holds",
                line);
  surf.V.resize(nv, 3);
  for (long long i = 0; i < nv; ++i) {
    if (!next_line()) return Status::error(name + ": truncated: " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
    if (tok.size() < 3) return fail("vertex " + std::to_string(i) + " has fewer than 3 coordinates", line);
    for (int k = 0; k < 3; ++k) {
      double x;
      if (!parse_double(tok[k], x)) {
        // from_chars does not take "nan" / "inf" spellings from every writer; name them.
        const std::string w = lower(tok[k]);
        if (w.find("nan") != std::string::npos || w.find("inf") != std::string::npos)
          return fail("vertex " + std::to_string(i) + " has a NaN or infinite coordinate", line);
        return fail("vertex " + std::to_string(i) + ": '" + std::string(tok[k].substr(0, 32)) + "' is not a number", line);
      }
      surf.V(i, k) = x;
    }
  }
  std::vector<int> tris;
  polygons = 0;
  for (long long f = 0; f < nf; ++f) {
    if (!next_line()) return Status::error(name + ": truncated: " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    long long n;
    if (!parse_int(tok[0], n) || n < 3 || static_cast<size_t>(n) + 1 > tok.size())
      return fail("face " + std::to_string(f) + " is malformed", line);
    std::vector<int> idx(n);
    for (long long k = 0; k < n; ++k) {
      long long v;
      if (!parse_int(tok[k + 1], v) || v < 0 || v >= nv)
        return fail("face " + std::to_string(f) + " has a vertex index out of range", line);
      idx[k] = static_cast<int>(v);
    }
    if (n > 3) ++polygons;
    for (long long k = 1; k + 1 < n; ++k) tris.insert(tris.end(), {idx[0], idx[k], idx[k + 1]});
  }
  surf.F = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      tris.data(), static_cast<Eigen::Index>(tris.size() / 3), 3);
  if (surf.V.rows() == 0) return Status::error(name + ": no vertices");
  if (surf.F.rows() == 0) return Status::error(name + ": no faces");
  return {};
}

}  // namespace detail

Status read_surface_from_string(const std::string& content, const std::string& ext,
                                const std::string& name, TriMesh& surf, StageStats* stats) {
  if (ext != ".off" && ext != ".obj" && ext != ".stl" && ext != ".ply")
    return Status::error(name + ": unknown surface format '" + ext +
                         "' (expected .off, .obj, .stl or .ply)");
  if (content.find_first_not_of(" \t\r\n") == std::string::npos)
    return Status::error(name + ": empty file");
  long long polygons = 0;
  Status s = ext == ".off"   ? detail::parse_off(content, name, surf, polygons)
             : ext == ".ply" ? detail::parse_ply(content, name, surf, polygons)
                             : openmesh::read_surface(content, ext, name, surf, polygons);
  if (s && polygons > 0 && stats)
    stats->warn(name + ": split " + std::to_string(polygons) + " polygons into triangles");
  return s;
}

Status read_surface(const std::string& path, TriMesh& surf, StageStats* stats) {
  std::string content;
  Status s = detail::read_file(path, content);
  if (!s) return s;
  return read_surface_from_string(content, file_extension(path), path, surf, stats);
}

Status write_surface(const std::string& path, const TriMesh& surf,
                     const Eigen::MatrixX3i* colors) {
  if (colors && colors->rows() != surf.F.rows())
    return Status::error(path + ": face colours do not match the faces");
  const std::string ext = file_extension(path);
  std::string out;
  auto face_line = [&](Eigen::Index f) {
    out += "3";
    for (int k = 0; k < 3; ++k) out += ' ' + std::to_string(surf.F(f, k));
    if (colors)
      for (int k = 0; k < 3; ++k) out += ' ' + std::to_string(std::clamp((*colors)(f, k), 0, 255));
    out += '\n';
  };
  auto vertex_lines = [&]() {
    for (Eigen::Index i = 0; i < surf.V.rows(); ++i)
      for (int k = 0; k < 3; ++k) {
        detail::append_number(out, surf.V(i, k));
        out += k < 2 ? ' ' : '\n';
      }
  };
  if (ext == ".off") {
    out = "OFF\n" + std::to_string(surf.V.rows()) + " " + std::to_string(surf.F.rows()) + " 0\n";
  } else if (ext == ".ply") {
    out = "ply\nformat ascii 1.0\ncomment hexmag\nelement vertex " + std::to_string(surf.V.rows()) +
          "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
          std::to_string(surf.F.rows()) + "\nproperty list uchar int vertex_indices\n";
    if (colors) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out += "end_header\n";
  } else {
    return Status::error(path + ": unknown surface format '" + ext + "' (expected .off or .ply)");
  }
  vertex_lines();
  for (Eigen::Index f = 0; f < surf.F.rows(); ++f) face_line(f);
  return detail::write_file(path, out);
}

}  // namespace hexmag
