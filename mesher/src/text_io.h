#pragma once
// Internal helpers shared by the readers and writers: whole-file reading, a bounded tokenizer
// over a file's bytes, and exact (round-trip) number formatting.  Not a public header.
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag::detail {

/// The bytes of a file, or an error naming it.
Status read_file(const std::string& path, std::string& content);
/// Write bytes to a file, or an error naming it.
Status write_file(const std::string& path, const std::string& content);

/// Whitespace-separated tokens of a text; `comment` starts a comment running to the end of line.
class Tokens {
 public:
  explicit Tokens(std::string_view text, char comment = '\0', size_t start = 0)
      : s_(text), pos_(start), comment_(comment) {}
  /// The next token, or false at the end of the text.
  bool next(std::string_view& tok);
  /// The next token parsed as a whole integer / finite-or-not double; false on end or garbage.
  bool next_int(long long& v);
  bool next_double(double& v);
  /// 1-based line of the current position (for error messages).
  size_t line() const;
  bool at_end();

 private:
  void skip_space();
  std::string_view s_;
  size_t pos_;
  char comment_;
};

bool parse_int(std::string_view tok, long long& v);
bool parse_double(std::string_view tok, double& v);
/// Strict OFF reader (see io_surface.cpp); polygons counts faces split into fans.
Status parse_off(const std::string& content, const std::string& name, TriMesh& surf,
                 long long& polygons);

/// Strict PLY reader (see io_ply.cpp).
Status parse_ply(const std::string& content, const std::string& name, TriMesh& surf,
                 long long& polygons);

/// Lower-case copy.
std::string lower(std::string_view s);

/// Shortest text that reads back to exactly the same double.
inline void append_number(std::string& out, double x) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}
inline void append_number(std::string& out, long long x) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}
inline void append_number(std::string& out, int x) { append_number(out, static_cast<long long>(x)); }

/// Largest count a reader accepts for any section (vertices, cells, values); a larger claim is an
/// error before anything is allocated.
constexpr long long kMaxCount = 1LL << 31;

}  // namespace hexmag::detail
