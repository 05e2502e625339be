// Atomic result output.
//
// A run writes into a fresh staging directory beside its final destination; Commit() swaps it in
// with rename(2), so a previous result is never overwritten by a partial one: if the run fails or
// is killed, the old results/<run>/ stays untouched and the staging directory is removed (or left
// as <run>.tmp-<pid> after a kill, which the next run cleans).
#pragma once

#include <filesystem>
#include <string>

namespace frlq {

/// Writes `contents` to `path` through a temporary file and rename(2) in the same directory.
/// Throws std::runtime_error naming the path when the write fails.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& contents);

/// Reads a whole file; throws InputError naming the path when it cannot be read.
std::string ReadWholeFile(const std::filesystem::path& path);

class ResultDirectory {
 public:
  /// Prepares a staging directory for `final_path` (created with parents as needed).
  explicit ResultDirectory(std::filesystem::path final_path);
  ResultDirectory(const ResultDirectory&) = delete;
  ResultDirectory& operator=(const ResultDirectory&) = delete;
  /// Removes the staging directory unless Commit() succeeded.
  ~ResultDirectory();

  /// Where to write files during the run.
  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& final_path() const { return final_; }
  /// staging() / name, for convenience.
  std::filesystem::path File(const std::string& name) const { return staging_ / name; }
  void Write(const std::string& name, const std::string& contents) const;

  /// Replaces final_path() by the staging directory. Idempotent: a second call does nothing.
  void Commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

}  // namespace frlq
