#pragma once
// Running the hexmag program from a test: exit code, stdout and stderr.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "test_util.h"

namespace hexmag::test {

struct CliRun {
  int code;
  std::string out, err;
};

/// Run `hexmag ARGS`; stderr goes through a file private to this process (ctest runs the tests
/// of one program in parallel).
inline CliRun run(const std::string& args) {
  const std::string errf = tmp_path("cli_stderr_" + std::to_string(getpid()) + ".txt");
  CliRun r;
  FILE* p = popen((std::string(HEXMAG_BINARY) + " " + args + " 2>" + errf).c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(errf);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

/// Path of a public model of libcgal-demo: model("bear") -> DATA/meshes/bear.off.
inline std::string model(const std::string& name) { return data_dir() + "/meshes/" + name + ".off"; }

/// The whole of a file ("" when it cannot be read).
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace hexmag::test
