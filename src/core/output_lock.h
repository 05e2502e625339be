// Advisory locks on outputs, so that two frlq runs never write the same result at once.
//
// The lock is flock(2) on a lock file beside the output, <parent>/.<name>.frlq-lock (beside, not
// inside: a result folder is swapped as a whole when a run commits). A second process asking for
// the same output fails fast with InputError (exit status 2) naming the output, the lock file and
// the process holding it; it does not wait, so scripts see at once that two runs collided
// instead of blocking behind a long tuning run. flock locks die with their process, so a killed
// run never leaves a stale lock; lock files themselves are kept (removing one would race with a
// run about to lock it) and hold the pid of the last holder, for the message only.
//
// Within one process the lock is re-entrant: a pipeline (`frlq run`) reserves every output it will
// write at the start and its steps lock the same outputs again; the lock is released when the last
// OutputLock on that output is destroyed. Thread-safe.
#pragma once

#include <filesystem>
#include <string>

namespace frlq {

/// Where an output path came from, for error messages: the config file (or "command line") and
/// the key or flag that named it ("output_directory", "--output", "--bode").
struct OutputSource {
  std::string file = "command line";
  std::string key = "output path";
};

class OutputLock {
 public:
  /// Holds nothing.
  OutputLock() = default;
  OutputLock(OutputLock&& other) noexcept;
  OutputLock& operator=(OutputLock&& other) noexcept;
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  /// Releases this holder's share of the lock.
  ~OutputLock();

  /// Locks the output at `target` (a folder or a file, which need not exist; its parent folder is
  /// created). Throws InputError naming `source`, `target` and the holding process when another
  /// process holds the lock, IoError when the lock file cannot be created.
  static OutputLock Acquire(const std::filesystem::path& target, const OutputSource& source);

  /// Path of the lock file of `target`: <parent>/.<name>.frlq-lock, parent made absolute.
  static std::filesystem::path LockFileOf(const std::filesystem::path& target);

  /// Whether some live process (this one included) holds the lock on `target`.
  static bool IsLocked(const std::filesystem::path& target);

  bool held() const { return !key_.empty(); }

 private:
  std::string key_;  ///< lock file path; empty when nothing is held
};

}  // namespace frlq
