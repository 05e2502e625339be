// The progress line of a `frlq` subcommand on stderr (issue 13 item 6): on a terminal one line
// redrawn in place with '\r'; on a log file or pipe whole lines at a modest rate (every stage,
// and at most one update per ProgressLineOptions::log_interval_s); nothing with --quiet. The
// library under src/ never prints: it reports through callbacks (TuningRunOptions::progress,
// FrequencyFitOptions::progress, EvaluationRunOptions::progress, MainJobProgress), and the
// commands turn those into this line.
//
// Thread-safe (one mutex); the commands call it from the computing thread.
#pragma once

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace frlq::cli {

enum class ProgressLineStyle {
  kNone,      ///< --quiet: print nothing
  kTerminal,  ///< stderr is a terminal: redraw one line with '\r'
  kLog,       ///< stderr is a file or a pipe: whole lines, throttled
};

/// kNone when `quiet`, else kTerminal when stderr is a terminal (isatty), else kLog.
ProgressLineStyle DefaultProgressLineStyle(bool quiet);

struct ProgressLineOptions {
  ProgressLineStyle style = ProgressLineStyle::kLog;
  /// Minimum seconds between redraws on a terminal; >= 0. 0.1 s looks live without costing.
  double terminal_interval_s = 0.1;
  /// Minimum seconds between update lines in a log; >= 0. 1 s: a long tune run writes ~60 lines
  /// a minute, readable in a CI log, and a sub-second command writes only its stage lines.
  double log_interval_s = 1.0;
};

class ProgressLine {
 public:
  /// `prefix` starts every line ("frlq identify: "). `out` is where it goes (stderr; a test may
  /// pass a temporary file).
  ProgressLine(std::string prefix, ProgressLineOptions options, std::FILE* out = stderr);
  /// Ends the terminal line (Finish), so that an error message after an exception starts on a
  /// line of its own.
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// A new stage ("simulation", "tune 1/2"): always drawn (one log line per stage). On a
  /// terminal of known width the line is cut one column short of it (a wrapped line cannot be
  /// redrawn with '\r').
  void Stage(const std::string& text);
  /// Progress within a stage: drawn when the style's interval has passed since the last draw;
  /// otherwise kept and drawn by the next draw or by Finish.
  void Update(const std::string& text);
  /// Draws a kept update (log) or the last state (terminal) and ends the terminal line. Further
  /// calls print nothing until the next Stage or Update.
  void Finish();

  bool enabled() const { return options_.style != ProgressLineStyle::kNone; }

 private:
  void DrawLocked(const std::string& text);

  std::string prefix_;
  ProgressLineOptions options_;
  std::FILE* out_;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_draw_{};
  bool drawn_once_ = false;
  bool line_open_ = false;       ///< terminal: a line without its newline is on screen
  std::size_t open_length_ = 0;  ///< terminal: characters of that line (to blank a longer one)
  std::string pending_;          ///< an update not drawn yet
  std::size_t max_columns_ = 0;  ///< terminal: width - 1 (0: unknown, no truncation)
};

}  // namespace frlq::cli
