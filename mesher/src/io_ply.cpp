// Strict PLY reader (ASCII, binary little- and big-endian): vertex x, y, z and face
// vertex_indices; every other element and property is skipped.  Written here rather than taken
// from OpenMesh because OpenMesh's PLY reader loops forever on malformed input (found by the
// fuzz test: a face list count of -1, a broken format line).
#include <cstring>
#include <sstream>
#include <string_view>
#include <vector>

#include "text_io.h"

namespace hexmag::detail {
namespace {

enum class Type { I8, U8, I16, U16, I32, U32, F32, F64, Bad };

Type ply_type(const std::string& t) {
  if (t == "char" || t == "int8") return Type::I8;
  if (t == "uchar" || t == "uint8") return Type::U8;
  if (t == "short" || t == "int16") return Type::I16;
  if (t == "ushort" || t == "uint16") return Type::U16;
  if (t == "int" || t == "int32") return Type::I32;
  if (t == "uint" || t == "uint32") return Type::U32;
  if (t == "float" || t == "float32") return Type::F32;
  if (t == "double" || t == "float64") return Type::F64;
  return Type::Bad;
}

int type_size(Type t) {
  switch (t) {
    case Type::I8: case Type::U8: return 1;
    case Type::I16: case Type::U16: return 2;
    case Type::I32: case Type::U32: case Type::F32: return 4;
    case Type::F64: return 8;
    default: return 0;
  }
}

struct Property {
  std::string name;
  Type type = Type::Bad;       // value type
  Type count_type = Type::Bad;  // list count type, Bad for a scalar
};

struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> props;
};

// Reads numbers from the body, ASCII or binary.
class Body {
 public:
  Body(std::string_view bytes, int format) : s_(bytes), tk_(bytes), format_(format) {}
  bool read(Type t, double& v) {
    if (format_ == 0) return tk_.next_double(v);
    const int n = type_size(t);
    if (pos_ + n > s_.size()) return false;
    unsigned char b[8];
    std::memcpy(b, s_.data() + pos_, n);
    pos_ += n;
    if (format_ == 2)
      for (int i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    switch (t) {
      case Type::I8: { int8_t x; std::memcpy(&x, b, 1); v = x; break; }
      case Type::U8: { uint8_t x; std::memcpy(&x, b, 1); v = x; break; }
      case Type::I16: { int16_t x; std::memcpy(&x, b, 2); v = x; break; }
      case Type::U16: { uint16_t x; std::memcpy(&x, b, 2); v = x; break; }
      case Type::I32: { int32_t x; std::memcpy(&x, b, 4); v = x; break; }
      case Type::U32: { uint32_t x; std::memcpy(&x, b, 4); v = x; break; }
      case Type::F32: { float x; std::memcpy(&x, b, 4); v = x; break; }
      case Type::F64: { std::memcpy(&v, b, 8); break; }
      default: return false;
    }
    return true;
  }
  size_t remaining() const { return format_ == 0 ? s_.size() : s_.size() - pos_; }

 private:
  std::string_view s_;
  Tokens tk_;
  size_t pos_ = 0;
  int format_;  // 0 ascii, 1 little endian, 2 big endian
};

}  // namespace

Status parse_ply(const std::string& content, const std::string& name, TriMesh& surf,
                 long long& polygons) {
  auto fail = [&](const std::string& what) { return Status::error(name + ": " + what); };
  size_t pos = 0;
  int line_no = 0, format = -1;
  std::vector<Element> elements;
  bool ended = false;
  while (!ended) {
    const size_t e = content.find('\n', pos);
    if (e == std::string::npos) return fail("PLY header has no end_header");
    std::string text = content.substr(pos, e - pos);
    if (!text.empty() && text.back() == '\r') text.pop_back();
    pos = e + 1;
    ++line_no;
    std::istringstream line(text);
    std::vector<std::string> w;
    for (std::string x; line >> x;) w.push_back(x);
    const std::string where = "malformed PLY header line " + std::to_string(line_no);
    if (line_no == 1) {
      if (w.size() != 1 || w[0] != "ply") return fail("not a PLY file (first line is not 'ply')");
      continue;
    }
    if (w.empty()) return fail(where);
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3 || w[2] != "1.0") return fail(where);
      if (w[1] == "ascii") format = 0;
      else if (w[1] == "binary_little_endian") format = 1;
      else if (w[1] == "binary_big_endian") format = 2;
      else return fail(where);
    } else if (w[0] == "element") {
      long long n = -1;
      if (w.size() != 3 || !parse_int(w[2], n) || n < 0 || n >= kMaxCount) return fail(where);
      elements.push_back({w[1], n, {}});
    } else if (w[0] == "property") {
      if (elements.empty()) return fail(where + " (property before any element)");
      Property p;
      if (w.size() == 5 && w[1] == "list") {
        p.count_type = ply_type(w[2]);
        p.type = ply_type(w[3]);
        p.name = w[4];
        if (p.count_type == Type::Bad || p.count_type == Type::F32 || p.count_type == Type::F64)
          return fail(where);
      } else if (w.size() == 3) {
        p.type = ply_type(w[1]);
        p.name = w[2];
      }
      if (p.type == Type::Bad) return fail(where);
      elements.back().props.push_back(p);
    } else if (w[0] == "end_header") {
      ended = true;
    } else {
      return fail(where);
    }
  }
  if (format < 0) return fail("PLY header has no format line");
  const Element* ve = nullptr;
  const Element* fe = nullptr;
  for (const auto& el : elements) {
    if (el.name == "vertex") ve = &el;
    if (el.name == "face") fe = &el;
  }
  if (!ve || !fe) return fail("PLY without vertex and face elements");
  int ix = -1, iy = -1, iz = -1, ifl = -1;
  for (size_t k = 0; k < ve->props.size(); ++k) {
    const auto& p = ve->props[k];
    if (p.count_type != Type::Bad) continue;
    if (p.name == "x") ix = static_cast<int>(k);
    if (p.name == "y") iy = static_cast<int>(k);
    if (p.name == "z") iz = static_cast<int>(k);
  }
  for (size_t k = 0; k < fe->props.size(); ++k)
    if (fe->props[k].count_type != Type::Bad &&
        (fe->props[k].name == "vertex_indices" || fe->props[k].name == "vertex_index"))
      ifl = static_cast<int>(k);
  if (ix < 0 || iy < 0 || iz < 0) return fail("PLY vertices lack x, y and z");
  if (ifl < 0) return fail("PLY faces lack vertex_indices");
  // Every item takes at least one byte (binary) or two (ASCII, a digit and a separator).
  const long long room = static_cast<long long>(content.size() - pos);
  long long claimed = 0;
  for (const auto& el : elements) claimed += el.count * static_cast<long long>(std::max<size_t>(1, el.props.size()));
  if (claimed > room)
    return fail("PLY header claims " + std::to_string(ve->count) + " vertices and " +
                std::to_string(fe->count) + " faces, more than the file holds");

  Body body(std::string_view(content).substr(pos), format);
  std::vector<double> xyz;
  std::vector<int> tris;
  polygons = 0;
  const long long nv = ve->count;
  for (const auto& el : elements) {
    for (long long i = 0; i < el.count; ++i) {
      double coord[3] = {0, 0, 0};
      for (size_t k = 0; k < el.props.size(); ++k) {
        const Property& p = el.props[k];
        double v;
        if (p.count_type == Type::Bad) {
          if (!body.read(p.type, v)) return fail("truncated or garbled PLY " + el.name + " " + std::to_string(i));
          if (&el == ve) {
            if (static_cast<int>(k) == ix) coord[0] = v;
            if (static_cast<int>(k) == iy) coord[1] = v;
            if (static_cast<int>(k) == iz) coord[2] = v;
          }
          continue;
        }
        double n;
        if (!body.read(p.count_type, n) || n < 0 || n != static_cast<long long>(n) ||
            n * type_size(p.type) > static_cast<double>(body.remaining()) || n > 1e6)
          return fail("truncated or garbled PLY " + el.name + " " + std::to_string(i) + " (list count)");
        std::vector<int> idx;
        for (long long j = 0; j < static_cast<long long>(n); ++j) {
          if (!body.read(p.type, v)) return fail("truncated or garbled PLY " + el.name + " " + std::to_string(i));
          if (&el == fe && static_cast<int>(k) == ifl) {
            if (v < 0 || v >= nv || v != static_cast<long long>(v))
              return fail("PLY face " + std::to_string(i) + " has a vertex index out of range");
            idx.push_back(static_cast<int>(v));
          }
        }
        if (&el == fe && static_cast<int>(k) == ifl) {
          if (idx.size() < 3) return fail("PLY face " + std::to_string(i) + " has fewer than 3 corners");
          if (idx.size() > 3) ++polygons;
          for (size_t j = 1; j + 1 < idx.size(); ++j) tris.insert(tris.end(), {idx[0], idx[j], idx[j + 1]});
        }
      }
      if (&el == ve) xyz.insert(xyz.end(), coord, coord + 3);
    }
  }
  surf.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
  surf.F = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      tris.data(), static_cast<Eigen::Index>(tris.size() / 3), 3);
  if (surf.V.rows() == 0) return fail("no vertices");
  if (surf.F.rows() == 0) return fail("no faces");
  return {};
}

}  // namespace hexmag::detail
