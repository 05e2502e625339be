#include "core/result_directory.h"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "core/input_error.h"

namespace frlq {
namespace fs = std::filesystem;

void WriteFileAtomically(const fs::path& path, const std::string& contents) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path temporary =
      path.string() + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + temporary.string());
    out << contents;
    out.flush();
    if (!out) throw std::runtime_error("failed writing " + temporary.string());
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) {
    fs::remove(temporary);
    throw std::runtime_error("cannot rename " + temporary.string() + " to " + path.string() + ": " +
                             error.message());
  }
}

std::string ReadWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "", "a readable file (cannot open it)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

ResultDirectory::ResultDirectory(fs::path final_path) : final_(std::move(final_path)) {
  if (final_.has_parent_path()) fs::create_directories(final_.parent_path());
  const std::string prefix = final_.filename().string() + ".tmp-";
  // Clean stale staging directories of killed runs of the same destination.
  if (final_.has_parent_path()) {
    for (const auto& entry : fs::directory_iterator(final_.parent_path())) {
      const std::string name = entry.path().filename().string();
      if (entry.is_directory() && name.rfind(prefix, 0) == 0) {
        std::error_code ignored;
        fs::remove_all(entry.path(), ignored);
      }
    }
  }
  staging_ = final_.string() + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
  fs::create_directories(staging_);
}

ResultDirectory::~ResultDirectory() {
  if (!committed_) {
    std::error_code ignored;
    fs::remove_all(staging_, ignored);
  }
}

void ResultDirectory::Write(const std::string& name, const std::string& contents) const {
  const fs::path path = staging_ / name;
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << contents;
  if (!out) throw std::runtime_error("failed writing " + path.string());
}

void ResultDirectory::Commit() {
  if (committed_) return;
  const fs::path previous =
      final_.string() + ".old-" + std::to_string(static_cast<long>(::getpid()));
  std::error_code error;
  const bool had_previous = fs::exists(final_);
  if (had_previous) {
    fs::rename(final_, previous, error);
    if (error)
      throw std::runtime_error("cannot move aside " + final_.string() + ": " + error.message());
  }
  fs::rename(staging_, final_, error);
  if (error) {
    if (had_previous) fs::rename(previous, final_);
    throw std::runtime_error("cannot commit " + final_.string() + ": " + error.message());
  }
  if (had_previous) fs::remove_all(previous, error);
  committed_ = true;
}

}  // namespace frlq
