#include "text_io.h"

#include <cctype>
#include <fstream>
#include <sstream>

namespace hexmag::detail {

Status read_file(const std::string& path, std::string& content) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::error(path + ": cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Status::error(path + ": read error");
  content = ss.str();
  return {};
}

Status write_file(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return Status::error(path + ": cannot open file for writing");
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();
  if (!out) return Status::error(path + ": write error (disk full?)");
  return {};
}

void Tokens::skip_space() {
  while (pos_ < s_.size()) {
    const char c = s_[pos_];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++pos_;
    } else if (comment_ != '\0' && c == comment_) {
      while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
    } else {
      break;
    }
  }
}

bool Tokens::at_end() {
  skip_space();
  return pos_ >= s_.size();
}

bool Tokens::next(std::string_view& tok) {
  skip_space();
  if (pos_ >= s_.size()) return false;
  const size_t b = pos_;
  while (pos_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[pos_])) &&
         !(comment_ != '\0' && s_[pos_] == comment_))
    ++pos_;
  tok = s_.substr(b, pos_ - b);
  return true;
}

bool parse_int(std::string_view tok, long long& v) {
  if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
  auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  return r.ec == std::errc() && r.ptr == tok.data() + tok.size();
}

bool parse_double(std::string_view tok, double& v) {
  if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
  auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  return r.ec == std::errc() && r.ptr == tok.data() + tok.size();
}

bool Tokens::next_int(long long& v) {
  std::string_view t;
  return next(t) && parse_int(t, v);
}

bool Tokens::next_double(double& v) {
  std::string_view t;
  return next(t) && parse_double(t, v);
}

size_t Tokens::line() const {
  size_t n = 1;
  for (size_t i = 0; i < pos_ && i < s_.size(); ++i) n += s_[i] == '\n';
  return n;
}

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

}  // namespace hexmag::detail
