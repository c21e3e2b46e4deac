#include "args.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace hexmag::cli {

Args& Args::option(const std::string& name, const std::string& value_name, const std::string& help,
                   const std::string& def) {
  opts_.push_back({name, value_name, help, def, true});
  return *this;
}

Args& Args::flag(const std::string& name, const std::string& help) {
  opts_.push_back({name, "", help, "", false});
  return *this;
}

Args& Args::positional(const std::string& name, const std::string& help) {
  positionals_.emplace_back(name, help);
  return *this;
}

const Args::Opt* Args::find(const std::string& name) const {
  for (const auto& o : opts_)
    if (o.name == name) return &o;
  return nullptr;
}

bool Args::parse(int argc, char** argv, int first) {
  size_t npos = 0;
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << help();
      return false;
    }
    if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      std::string name = a.rfind("--", 0) == 0 ? a.substr(2) : a.substr(1);
      std::string value;
      bool inline_value = false;
      if (const size_t eq = name.find('='); eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      if (name == "o") name = "output";
      const Opt* o = find(name);
      if (!o) throw UsageError("unknown option '" + a + "' (see --help)");
      if (o->takes_value) {
        if (!inline_value) {
          if (i + 1 >= argc) throw UsageError("option --" + name + " needs a value");
          value = argv[++i];
        }
        values_.emplace(name, value);
      } else {
        if (inline_value) throw UsageError("option --" + name + " takes no value");
        values_.emplace(name, "1");
      }
      continue;
    }
    if (npos >= positionals_.size()) throw UsageError("unexpected argument '" + a + "' (see --help)");
    pos_values_[positionals_[npos++].first] = a;
  }
  if (npos < positionals_.size())
    throw UsageError("missing " + positionals_[npos].first + " (see --help)");
  return true;
}

const std::string& Args::pos(const std::string& name) const { return pos_values_.at(name); }

bool Args::has(const std::string& name) const { return values_.count(name) > 0; }

void check_output_path(const std::string& path) {
  if (path.empty()) return;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_directory(p, ec)) throw UsageError(path + ": is a directory, not a file to write");
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) throw UsageError(path + ": cannot be written: no directory " + dir.string());
}

std::string Args::str(const std::string& name) const {
  auto it = values_.find(name);
  if (it != values_.end()) {
    // the last occurrence wins
    auto range = values_.equal_range(name);
    std::string v;
    for (auto r = range.first; r != range.second; ++r) v = r->second;
    return v;
  }
  const Opt* o = find(name);
  return o ? o->def : "";
}

std::vector<std::string> Args::all(const std::string& name) const {
  std::vector<std::string> v;
  auto range = values_.equal_range(name);
  for (auto r = range.first; r != range.second; ++r) v.push_back(r->second);
  return v;
}

double Args::number(const std::string& name, double lo, double hi) const {
  const std::string s = str(name);
  double v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
    throw UsageError("--" + name + ": expected a number, got '" + s + "'");
  if (v < lo || v > hi) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "--%s: %g is outside the accepted range [%g, %g]", name.c_str(), v, lo, hi);
    throw UsageError(buf);
  }
  return v;
}

long long Args::integer(const std::string& name, long long lo, long long hi) const {
  const std::string s = str(name);
  long long v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    throw UsageError("--" + name + ": expected an integer, got '" + s + "'");
  if (v < lo || v > hi)
    throw UsageError("--" + name + ": " + s + " is outside the accepted range [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::string Args::help() const {
  std::string h = "usage: " + usage_ + "\n\n" + summary_ + "\n";
  if (!positionals_.empty()) {
    h += "\narguments:\n";
    for (const auto& [n, d] : positionals_) {
      char buf[512];
      std::snprintf(buf, sizeof buf, "  %-24s %s\n", n.c_str(), d.c_str());
      h += buf;
    }
  }
  h += "\noptions:\n";
  for (const auto& o : opts_) {
    std::string left = (o.name == "output" ? "-o, --output" : "--" + o.name) +
                       (o.takes_value ? " " + o.value_name : "");
    std::string right = o.help + (o.def.empty() ? "" : " (default " + o.def + ")");
    char buf[1024];
    std::snprintf(buf, sizeof buf, "  %-24s %s\n", left.c_str(), right.c_str());
    h += buf;
  }
  h += "  -h, --help               this text\n";
  return h;
}

}  // namespace hexmag::cli
