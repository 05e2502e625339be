// Progress display of a batch on a terminal or a log: done/total, failed, jobs/s, time left.
#pragma once

#include <chrono>
#include <mutex>
#include <ostream>
#include <string>

namespace frlq::batch {

enum class ProgressStyle {
  kNone,      ///< print nothing
  kTerminal,  ///< redraw one line with '\r' at most every terminal_interval_s
  kLog,       ///< print a full line at most every log_interval_s (stderr is a file or pipe)
};

struct ProgressOptions {
  ProgressStyle style = ProgressStyle::kLog;
  /// Minimum seconds between redraws on a terminal; > 0. 0.2 s looks live without flooding.
  double terminal_interval_s = 0.2;
  /// Minimum seconds between log lines; > 0. 5 s keeps a CI log readable for long batches.
  double log_interval_s = 5.0;
};

/// Thread-safe progress counter. `total` jobs of which `already_done` were finished by an
/// earlier run (they count as done but not towards the rate).
class ProgressReporter {
 public:
  ProgressReporter(int total, int already_done, std::ostream& out, ProgressOptions options = {});
  /// Records one finished job and redraws when the throttle interval has passed.
  void JobFinished(bool failed);
  /// Draws the final state (always) and ends the terminal line.
  void Finish();
  /// The current progress line (no '\r', no newline), e.g.
  /// "batch: 7/12 done, 1 failed, 0.85 jobs/s, ~6 s left".
  std::string Line() const;

 private:
  void DrawLocked(bool final_draw);
  std::string LineLocked() const;

  int total_;
  int done_;
  int done_this_run_ = 0;
  int failed_ = 0;
  std::ostream& out_;
  ProgressOptions options_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  bool finished_ = false;
  mutable std::mutex mutex_;
};

}  // namespace frlq::batch
