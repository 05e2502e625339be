#include "core/provenance.h"

#include <ctime>

#include "core/build_info.h"

namespace frlq {

std::string ToolVersion() { return kBuildVersion; }
std::string GitCommit() { return kBuildGitCommit; }
std::string BuildType() { return kBuildType; }

std::string UtcNowIso8601() {
  std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

Provenance Provenance::Now(const std::string& command_line, const std::string& config_path,
                           const std::string& config_text) {
  Provenance p;
  p.date_utc = UtcNowIso8601();
  p.command_line = command_line;
  p.config_path = config_path;
  p.config_text = config_text;
  return p;
}

nlohmann::json Provenance::ToJson() const {
  return nlohmann::json{{"tool", tool},
                        {"version", version},
                        {"git_commit", git_commit},
                        {"build_type", build_type},
                        {"date_utc", date_utc},
                        {"command_line", command_line},
                        {"config_path", config_path},
                        {"config_text", config_text},
                        {"seeds", seeds}};
}

}  // namespace frlq
