#include "core/result_directory.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

namespace frlq {
namespace {
namespace fs = std::filesystem;

fs::path FreshDirectory(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("frlq_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(ResultDirectoryTest, CommitReplacesPreviousResult) {
  const fs::path root = FreshDirectory("commit");
  {
    ResultDirectory run(root / "run");
    run.Write("a.txt", "first");
    run.Commit();
  }
  {
    ResultDirectory run(root / "run");
    run.Write("b.txt", "second");
    run.Commit();
  }
  EXPECT_FALSE(fs::exists(root / "run" / "a.txt"));
  EXPECT_EQ(ReadWholeFile(root / "run" / "b.txt"), "second");
}

TEST(ResultDirectoryTest, FailedRunLeavesPreviousResultUntouched) {
  const fs::path root = FreshDirectory("failed");
  {
    ResultDirectory run(root / "run");
    run.Write("a.txt", "good");
    run.Commit();
  }
  try {
    ResultDirectory run(root / "run");
    run.Write("a.txt", "partial");
    throw std::runtime_error("simulated failure mid-run");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(ReadWholeFile(root / "run" / "a.txt"), "good");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(root)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1) << "staging directory left behind";
}

TEST(WriteFileAtomicallyTest, WritesWholeContent) {
  const fs::path root = FreshDirectory("atomic");
  WriteFileAtomically(root / "x.json", "{\"a\": 1}");
  EXPECT_EQ(ReadWholeFile(root / "x.json"), "{\"a\": 1}");
}

}  // namespace
}  // namespace frlq
