#pragma once
/// @file status.h
/// Status (expected failures a user can act on) and StageStats (one record per pipeline stage).
#include <string>
#include <utility>
#include <vector>

namespace hexmag {

/// Outcome of a stage: ok, or an error message that names the input and what is wrong with it.
class [[nodiscard]] Status {
 public:
  Status() = default;
  static Status error(std::string message) { return Status(std::move(message)); }
  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  const std::string& message() const { return message_; }

 private:
  explicit Status(std::string m) : failed_(true), message_(std::move(m)) {}
  bool failed_ = false;
  std::string message_;
};

/// One stage's record: time, sizes in and out, a few figures, and warnings.  Printed as one table
/// at the end of a run and written to the JSON report (fTetWild's per-stage stats).
struct StageStats {
  explicit StageStats(std::string stage_name = "") : name(std::move(stage_name)) {}
  std::string name;
  double seconds = 0.0;
  std::vector<std::pair<std::string, double>> figures;  ///< e.g. {"tets", 35012}
  std::vector<std::string> warnings;

  void add(std::string key, double value) { figures.emplace_back(std::move(key), value); }
  void warn(std::string w) { warnings.push_back(std::move(w)); }
};

}  // namespace hexmag
