// cli/progress_line.h: a log gets every stage and throttled updates as whole lines, a terminal
// one line redrawn with '\r' and a single newline, --quiet nothing.
#include "cli/progress_line.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>

namespace frlq::cli {
namespace {

// Runs `body` on a ProgressLine writing to a temporary file and returns what it wrote (the
// line is destroyed before reading, as at the end of a command).
template <typename Body>
std::string Capture(ProgressLineOptions options, Body body) {
  std::FILE* file = std::tmpfile();
  EXPECT_NE(file, nullptr);
  {
    ProgressLine line("p: ", options, file);
    body(line);
  }
  std::rewind(file);
  std::string text;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) text.append(buffer, n);
  std::fclose(file);
  return text;
}

TEST(ProgressLineTest, QuietPrintsNothing) {
  ProgressLineOptions options;
  options.style = ProgressLineStyle::kNone;
  EXPECT_EQ(Capture(options,
                    [](ProgressLine& line) {
                      line.Stage("a");
                      line.Update("b");
                      line.Finish();
                    }),
            "");
  EXPECT_EQ(DefaultProgressLineStyle(true), ProgressLineStyle::kNone);
}

// 20 random call sequences against a model of the contract: with an interval no test reaches,
// a log line for every Stage, for the first call if it is an Update, and for the last Update
// of a stretch that is not followed by a Stage (Finish draws it).
TEST(ProgressLineTest, LogHasEveryStageAndTheLastUpdate) {
  ProgressLineOptions options;
  options.style = ProgressLineStyle::kLog;
  options.log_interval_s = 1e9;
  std::mt19937_64 generator(20261217);
  for (int draw = 0; draw < 20; ++draw) {
    std::vector<std::pair<bool, std::string>> calls;  // (is stage, text)
    const int n = 1 + static_cast<int>(generator() % 30);
    for (int i = 0; i < n; ++i) {
      std::string text = "t";  // (not "t" + to_string: GCC 12 warns -Wrestrict, a false positive)
      text += std::to_string(i);
      calls.push_back({generator() % 4 == 0, text});
    }
    std::string expected;
    std::string pending;
    for (std::size_t i = 0; i < calls.size(); ++i) {
      if (calls[i].first || i == 0) {
        expected += "p: " + calls[i].second + "\n";
        pending.clear();
      } else {
        pending = calls[i].second;
      }
    }
    if (!pending.empty()) expected += "p: " + pending + "\n";
    const std::string text = Capture(options, [&calls](ProgressLine& line) {
      for (const auto& [stage, value] : calls) stage ? line.Stage(value) : line.Update(value);
    });
    EXPECT_EQ(text, expected) << "draw " << draw;
  }
}

TEST(ProgressLineTest, LogWithoutThrottleHasEveryUpdate) {
  ProgressLineOptions options;
  options.style = ProgressLineStyle::kLog;
  options.log_interval_s = 0.0;
  const std::string text = Capture(options, [](ProgressLine& line) {
    for (int i = 0; i < 5; ++i) line.Update(std::to_string(i));
  });
  EXPECT_EQ(text, "p: 0\np: 1\np: 2\np: 3\np: 4\n");
}

TEST(ProgressLineTest, TerminalRedrawsOneLineAndEndsItOnce) {
  ProgressLineOptions options;
  options.style = ProgressLineStyle::kTerminal;
  options.terminal_interval_s = 0.0;
  const std::string text = Capture(options, [](ProgressLine& line) {
    line.Stage("a long first stage");
    line.Update("short");
    line.Finish();
    line.Finish();  // a second Finish adds nothing
  });
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.find("\rp: a long first stage"), 0u);
  // The shorter redraw blanks the rest of the longer line and ends with the new text.
  EXPECT_NE(text.find("\rp: short      "), std::string::npos);
  EXPECT_NE(text.find("\rp: short\n"), std::string::npos);
}

TEST(ProgressLineTest, DestructorEndsAnOpenTerminalLine) {
  ProgressLineOptions options;
  options.style = ProgressLineStyle::kTerminal;
  const std::string text = Capture(options, [](ProgressLine& line) { line.Stage("x"); });
  EXPECT_EQ(text, "\rp: x\n");
}

}  // namespace
}  // namespace frlq::cli
