#include "batch/progress.h"

#include <cstdio>

namespace frlq::batch {

ProgressReporter::ProgressReporter(int total, int already_done, std::ostream& out,
                                   ProgressOptions options)
    : total_(total),
      done_(already_done),
      out_(out),
      options_(options),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void ProgressReporter::JobFinished(bool failed) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++done_;
  ++done_this_run_;
  if (failed) ++failed_;
  DrawLocked(false);
}

void ProgressReporter::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  DrawLocked(true);
  finished_ = true;
}

std::string ProgressReporter::Line() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return LineLocked();
}

std::string ProgressReporter::LineLocked() const {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0.0 ? done_this_run_ / elapsed : 0.0;
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "batch: %d/%d done, %d failed, %.2f jobs/s", done_, total_,
                failed_, rate);
  std::string line = buffer;
  if (done_ < total_ && rate > 0.0) {
    std::snprintf(buffer, sizeof buffer, ", ~%.0f s left", (total_ - done_) / rate);
    line += buffer;
  }
  return line;
}

void ProgressReporter::DrawLocked(bool final_draw) {
  if (options_.style == ProgressStyle::kNone || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  const double interval = options_.style == ProgressStyle::kTerminal ? options_.terminal_interval_s
                                                                     : options_.log_interval_s;
  if (!final_draw && since < interval) return;
  last_draw_ = now;
  if (options_.style == ProgressStyle::kTerminal) {
    out_ << "\r" << LineLocked() << "\033[K";
    if (final_draw) out_ << "\n";
  } else {
    out_ << LineLocked() << "\n";
  }
  out_.flush();
}

}  // namespace frlq::batch
