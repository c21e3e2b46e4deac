#pragma once
// Command-line parsing for the hexmag subcommands: declared options, strict value checks, and
// --help text generated from the declarations.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace hexmag::cli {

/// A usage error: printed as "hexmag CMD: message" with exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Throw a UsageError when `path` cannot be a file written later: its directory is missing (or
/// is not a directory), or it names a directory.  An empty path passes.  The commands check their
/// outputs before any work: `hexmag mesh -o missing/bear.vtu` found it only when it wrote, after
/// the whole pipeline.
void check_output_path(const std::string& path);

class Args {
 public:
  /// @param usage  "hexmag quality MESH [options]" line; summary: one paragraph for --help
  Args(std::string usage, std::string summary) : usage_(std::move(usage)), summary_(std::move(summary)) {}
  /// Declare an option taking a value (--name VALUE or --name=VALUE).
  Args& option(const std::string& name, const std::string& value_name, const std::string& help,
               const std::string& default_value = "");
  /// Declare a flag (--name).
  Args& flag(const std::string& name, const std::string& help);
  /// Declare a required positional argument.
  Args& positional(const std::string& name, const std::string& help);
  /// Parse argv[first..]; false when --help was asked (the help is then printed).
  bool parse(int argc, char** argv, int first);

  const std::string& pos(const std::string& name) const;
  bool has(const std::string& name) const;  ///< given on the command line
  std::string str(const std::string& name) const;  ///< value or default
  std::vector<std::string> all(const std::string& name) const;  ///< every occurrence, in order
  double number(const std::string& name, double lo, double hi) const;  ///< finite, in [lo, hi]
  long long integer(const std::string& name, long long lo, long long hi) const;
  std::string help() const;

 private:
  struct Opt {
    std::string name, value_name, help, def;
    bool takes_value;
  };
  const Opt* find(const std::string& name) const;
  std::string usage_, summary_;
  std::vector<Opt> opts_;
  std::vector<std::pair<std::string, std::string>> positionals_;  // name, help
  std::map<std::string, std::string> pos_values_;
  std::multimap<std::string, std::string> values_;
};

}  // namespace hexmag::cli
