#include "cli/progress_line.h"

#include <sys/ioctl.h>
#include <unistd.h>

namespace frlq::cli {

ProgressLineStyle DefaultProgressLineStyle(bool quiet) {
  if (quiet) return ProgressLineStyle::kNone;
  return ::isatty(STDERR_FILENO) != 0 ? ProgressLineStyle::kTerminal : ProgressLineStyle::kLog;
}

ProgressLine::ProgressLine(std::string prefix, ProgressLineOptions options, std::FILE* out)
    : prefix_(std::move(prefix)), options_(options), out_(out) {
  // A line longer than the terminal wraps, and '\r' then redraws only its last row: keep it
  // one column short of the width (when the width is known).
  struct winsize size {};
  if (options_.style == ProgressLineStyle::kTerminal &&
      ::ioctl(::fileno(out_), TIOCGWINSZ, &size) == 0 && size.ws_col > 1) {
    max_columns_ = static_cast<std::size_t>(size.ws_col) - 1;
  }
}

ProgressLine::~ProgressLine() {
  // Finish never throws (stdio only); a destructor must not.
  Finish();
}

void ProgressLine::DrawLocked(const std::string& text) {
  std::string line = prefix_ + text;
  if (options_.style == ProgressLineStyle::kTerminal) {
    if (max_columns_ > 0 && line.size() > max_columns_) {
      std::size_t cut = max_columns_;
      while (cut > 0 && (static_cast<unsigned char>(line[cut]) & 0xC0) == 0x80) --cut;  // UTF-8
      line.resize(cut);
    }
    // Blank what is left of a longer previous line instead of relying on terminal escapes.
    const std::size_t pad = open_length_ > line.size() ? open_length_ - line.size() : 0;
    std::fprintf(out_, "\r%s%*s", line.c_str(), static_cast<int>(pad), "");
    if (pad > 0) std::fprintf(out_, "\r%s", line.c_str());
    line_open_ = true;
    open_length_ = line.size();
  } else {
    std::fprintf(out_, "%s\n", line.c_str());
  }
  std::fflush(out_);
  last_draw_ = std::chrono::steady_clock::now();
  drawn_once_ = true;
  pending_.clear();
}

void ProgressLine::Stage(const std::string& text) {
  if (!enabled()) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  DrawLocked(text);
}

void ProgressLine::Update(const std::string& text) {
  if (!enabled()) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  const double interval = options_.style == ProgressLineStyle::kTerminal
                              ? options_.terminal_interval_s
                              : options_.log_interval_s;
  const double since =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - last_draw_).count();
  if (!drawn_once_ || since >= interval) {
    DrawLocked(text);
  } else {
    pending_ = text;
  }
}

void ProgressLine::Finish() {
  if (!enabled()) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!pending_.empty()) DrawLocked(pending_);
  if (line_open_) {
    std::fprintf(out_, "\n");
    std::fflush(out_);
    line_open_ = false;
    open_length_ = 0;
  }
}

}  // namespace frlq::cli
