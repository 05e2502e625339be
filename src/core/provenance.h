// What every result records about how it was made: tool version, git commit of the source the
// binary was built from, build type, UTC time, the command line, the config (path and full text)
// and the seeds. Two runs of the same config and seeds give the same numbers; this block lets a
// reader check that they were the same config and build.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace frlq {

/// Version string of this build ("0.1.0").
std::string ToolVersion();
/// Git commit of the source tree at build time ("unknown" outside a checkout); "+dirty" suffix
/// when the tree had uncommitted changes.
std::string GitCommit();
/// "Release", "Debug", ...
std::string BuildType();

struct Provenance {
  std::string tool = "frlq";
  std::string version = ToolVersion();
  std::string git_commit = GitCommit();
  std::string build_type = BuildType();
  std::string date_utc;      ///< ISO 8601, set by Provenance::Now()
  std::string command_line;  ///< argv joined by spaces
  std::string config_path;
  std::string config_text;  ///< the config file's full text, verbatim
  std::vector<std::uint64_t> seeds;

  /// Fills date_utc with the current UTC time; the other fields from the arguments.
  static Provenance Now(const std::string& command_line, const std::string& config_path,
                        const std::string& config_text);
  nlohmann::json ToJson() const;
};

/// Current UTC time as "2026-12-13T03:04:05Z".
std::string UtcNowIso8601();

}  // namespace frlq
