#include "core/result_directory.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include "core/input_error.h"
#include "core/io_error.h"

namespace frlq {
namespace {
namespace fs = std::filesystem;

fs::path FreshDirectory(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("frlq_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// Entries of `folder` other than lock files (which are kept on purpose, see output_lock.h).
std::vector<std::string> EntriesWithoutLocks(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 10 && name.substr(name.size() - 10) == ".frlq-lock") continue;
    names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The message of the InputError `f` throws ("" when it throws nothing).
template <typename F>
std::string InputErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ResultDirectoryTest, CommitReplacesPreviousResultAndWritesTheMarker) {
  const fs::path root = FreshDirectory("commit");
  {
    ResultDirectory run(root / "run");
    run.Write("a.txt", "first");
    run.Commit();
  }
  EXPECT_TRUE(IsFrlqResultFolder(root / "run"));
  {
    ResultDirectory run(root / "run");
    run.Write("b.txt", "second");
    run.Commit();
  }
  EXPECT_FALSE(fs::exists(root / "run" / "a.txt"));
  EXPECT_EQ(ReadWholeFile(root / "run" / "b.txt"), "second");
  EXPECT_TRUE(fs::exists(root / "run" / kResultMarkerName));
  EXPECT_EQ(EntriesWithoutLocks(root), std::vector<std::string>{"run"});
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
  EXPECT_EQ(EntriesWithoutLocks(root), std::vector<std::string>{"run"})
      << "staging directory left behind";
}

TEST(ResultDirectoryTest, RefusesPathsThatAreNotResultFolders) {
  const fs::path root = FreshDirectory("refuse");
  WriteText(root / "inputs" / "config.yaml", "a: 1\n");
  WriteText(root / "README.md", "# readme\n");
  WriteText(root / "results" / "tune" / kResultMarkerName, R"({"tool": "frlq"})");
  WriteText(root / "bad_marker" / kResultMarkerName, "not json");
  fs::create_directory_symlink(root / "results" / "tune", root / "link");
  const OutputSource source{"configs/x.yaml", "output_directory"};

  struct Case {
    fs::path path;
    std::string expected_fragment;
  };
  const std::vector<Case> cases = {
      {"", "the path is empty"},
      {".", "not '.', '..'"},
      {root / "inputs" / "..", "no marker"},
      {"..", "not '.', '..'"},
      {"/", "not '.', '..' or a root"},
      {fs::current_path().parent_path(), "not the working folder or one of its parents"},
      {root / "README.md", "this is an existing file"},
      {root / "README.md" / "out", "is a file, not a folder"},
      {root / "inputs", "holds config.yaml and no marker"},
      {root / "results", "holds tune and no marker"},  // the results root
      {root / "bad_marker", "no marker"},
      {root / "link", "not a symbolic link"},
  };
  for (const Case& c : cases) {
    const std::string message = InputErrorOf([&] { CheckResultFolderPath(c.path, source); });
    EXPECT_NE(message.find(c.expected_fragment), std::string::npos)
        << c.path << " -> '" << message << "'";
    EXPECT_NE(message.find("configs/x.yaml"), std::string::npos) << message;
    EXPECT_NE(message.find("output_directory"), std::string::npos) << message;
    // The constructor refuses the same paths before creating anything.
    EXPECT_FALSE(InputErrorOf([&] { ResultDirectory d(c.path, source); }).empty()) << c.path;
  }
  EXPECT_TRUE(fs::exists(root / "inputs" / "config.yaml"));
  EXPECT_TRUE(fs::is_regular_file(root / "README.md"));
  EXPECT_TRUE(fs::is_symlink(root / "link"));
}

TEST(ResultDirectoryTest, AcceptsNewEmptyMarkedAndLegacyFolders) {
  const fs::path root = FreshDirectory("accept");
  fs::create_directories(root / "empty");
  WriteText(root / "marked" / kResultMarkerName, R"({"tool": "frlq", "version": "0"})");
  WriteText(root / "legacy_tune" / "result.json", R"({"provenance": {"tool": "frlq"}})");
  WriteText(root / "legacy_identify" / "provenance.json", R"({"tool": "frlq"})");
  WriteText(root / "other_tool" / "provenance.json", R"({"tool": "matlab"})");
  for (const char* name : {"new", "new/deeper", "empty", "marked", "legacy_tune",
                           "legacy_identify", "empty/"}) {
    EXPECT_EQ(InputErrorOf([&] { CheckResultFolderPath(root / name, {}); }), "") << name;
  }
  EXPECT_NE(InputErrorOf([&] { CheckResultFolderPath(root / "other_tool", {}); }), "");
  ResultDirectory run(root / "legacy_tune");
  run.Write("result.json", "{}");
  run.Commit();
  EXPECT_TRUE(fs::exists(root / "legacy_tune" / kResultMarkerName));
}

TEST(ResultDirectoryTest, ResultFilePathsAcceptOnlyNewOrOwnFiles) {
  const fs::path root = FreshDirectory("files");
  const std::string header = "frequency_hz,magnitude_db";
  WriteText(root / "bode.csv", header + "\n1,2\n");
  WriteText(root / "README.md", "# readme\n");
  fs::create_directories(root / "folder");
  const OutputSource source{"command line", "--bode"};
  EXPECT_EQ(InputErrorOf([&] { CheckResultFilePath(root / "new.csv", source, header); }), "");
  EXPECT_EQ(InputErrorOf([&] { CheckResultFilePath(root / "bode.csv", source, header); }), "");
  for (const fs::path& bad : {fs::path(""), root / "README.md", root / "folder",
                              fs::path(root.string() + "/"), root / "README.md" / "x.csv"}) {
    const std::string message = InputErrorOf([&] { CheckResultFilePath(bad, source, header); });
    EXPECT_NE(message.find("--bode"), std::string::npos) << bad << ": " << message;
  }
  EXPECT_EQ(ReadWholeFile(root / "README.md"), "# readme\n");
}

TEST(ResultDirectoryTest, CleansLeftoversOfDeadRunsAndRestoresAStrandedPreviousResult) {
  const fs::path root = FreshDirectory("leftovers");
  // A commit killed between the two renames of the fallback: the result is missing, the previous
  // one is aside; an old-style staging and a new-style one of dead runs.
  WriteText(root / "run.tmp-999991-0badc0de.previous" / "a.txt", "previous");
  WriteText(root / "run.tmp-999991-0badc0de.previous" / kResultMarkerName, R"({"tool": "frlq"})");
  WriteText(root / "run.tmp-999991-0badc0de" / "a.txt", "half-written");
  WriteText(root / "run.tmp-999992" / "a.txt", "old style staging");
  WriteText(root / "other.tmp-999993-00000001" / "a.txt", "another output's staging");
  WriteText(root / "run.tmp-notes" / "a.txt", "not a staging name");
  {
    ResultDirectory run(root / "run");
    EXPECT_EQ(ReadWholeFile(root / "run" / "a.txt"), "previous");
  }  // not committed
  EXPECT_EQ(ReadWholeFile(root / "run" / "a.txt"), "previous");
  EXPECT_EQ(EntriesWithoutLocks(root),
            (std::vector<std::string>{"other.tmp-999993-00000001", "run", "run.tmp-notes"}));

  // Legacy <name>.old-<pid> next to an existing result: removed.
  WriteText(root / "run.old-999994" / "a.txt", "older");
  { ResultDirectory run(root / "run"); }
  EXPECT_FALSE(fs::exists(root / "run.old-999994"));
}

TEST(ResultDirectoryTest, FallbackWithoutRenameExchangeReplacesTheResult) {
  const fs::path root = FreshDirectory("fallback");
  internal::SetRenameExchangeEnabledForTesting(false);
  for (int round = 0; round < 3; ++round) {
    ResultDirectory run(root / "run");
    run.Write("n.txt", std::to_string(round));
    run.Commit();
  }
  internal::SetRenameExchangeEnabledForTesting(true);
  EXPECT_EQ(ReadWholeFile(root / "run" / "n.txt"), "2");
  EXPECT_EQ(EntriesWithoutLocks(root), std::vector<std::string>{"run"});
}

// A live run in another process: its lock refuses a second run, which touches nothing of it.
TEST(ResultDirectoryTest, SecondProcessOnTheSameOutputFailsFastAndLeavesTheLiveStaging) {
  const fs::path root = FreshDirectory("live");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    try {
      ResultDirectory run(root / "run");
      run.Write("a.txt", "live");
      const char ok = 'k';
      if (::write(ready[1], &ok, 1) != 1) ::_exit(2);
      ::pause();
    } catch (...) {
    }
    ::_exit(1);
  }
  ::close(ready[1]);
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1);
  ::close(ready[0]);
  EXPECT_TRUE(OutputLock::IsLocked(root / "run"));
  const std::string message = InputErrorOf([&] { ResultDirectory second(root / "run"); });
  EXPECT_NE(message.find("process " + std::to_string(child) + " holds its lock"),
            std::string::npos)
      << message;
  // The live run's staging is still there.
  int stagings = 0;
  for (const auto& e : fs::directory_iterator(root)) {
    if (e.path().filename().string().rfind("run.tmp-" + std::to_string(child) + "-", 0) == 0) {
      ++stagings;
      EXPECT_EQ(ReadWholeFile(e.path() / "a.txt"), "live");
    }
  }
  EXPECT_EQ(stagings, 1);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  // Killed: the lock died with it, and the next run cleans its staging.
  EXPECT_FALSE(OutputLock::IsLocked(root / "run"));
  {
    ResultDirectory run(root / "run");
    run.Write("a.txt", "after");
    run.Commit();
  }
  EXPECT_EQ(EntriesWithoutLocks(root), std::vector<std::string>{"run"});
}

TEST(OutputLockTest, ReentrantWithinAProcess) {
  const fs::path root = FreshDirectory("reentrant");
  {
    OutputLock first = ReserveResultFolder(root / "out", {});
    EXPECT_TRUE(first.held());
    {
      ResultDirectory run(root / "out");  // same process: shares the lock
      run.Commit();
    }
    EXPECT_TRUE(OutputLock::IsLocked(root / "out"));
    OutputLock moved = std::move(first);
    EXPECT_FALSE(first.held());
    EXPECT_TRUE(OutputLock::IsLocked(root / "out"));
  }
  EXPECT_FALSE(OutputLock::IsLocked(root / "out"));
}

TEST(ResultTransactionTest, SwapsEveryFolderInOnlyAtCommit) {
  const fs::path root = FreshDirectory("transaction");
  for (const char* name : {"a", "b"}) {
    ResultDirectory run(root / name);
    run.Write("v.txt", "old");
    run.Commit();
  }
  {
    ResultTransaction transaction;
    ResultDirectory a(root / "a");
    a.Write("v.txt", "new");
    a.Commit();
    EXPECT_EQ(ReadWholeFile(root / "a" / "v.txt"), "old");
    EXPECT_EQ(ReadWholeFile(transaction.Resolve(root / "a" / "v.txt")), "new");
    EXPECT_EQ(transaction.Resolve(root / "b" / "v.txt"), root / "b" / "v.txt");
    // Step 2 fails: the transaction is abandoned.
  }
  EXPECT_EQ(ReadWholeFile(root / "a" / "v.txt"), "old");
  EXPECT_EQ(ReadWholeFile(root / "b" / "v.txt"), "old");
  EXPECT_EQ(EntriesWithoutLocks(root), (std::vector<std::string>{"a", "b"}));
  {
    ResultTransaction transaction;
    for (const char* name : {"a", "b"}) {
      ResultDirectory run(root / name);
      run.Write("v.txt", "new");
      run.Commit();
    }
    transaction.Commit();
  }
  EXPECT_EQ(ReadWholeFile(root / "a" / "v.txt"), "new");
  EXPECT_EQ(ReadWholeFile(root / "b" / "v.txt"), "new");
  EXPECT_EQ(EntriesWithoutLocks(root), (std::vector<std::string>{"a", "b"}));
}

// Property over 20 seeded random histories of runs that commit, fail, or are "killed" (their
// staging abandoned as if the process died), with and without RENAME_EXCHANGE: the destination
// always holds the last committed result, complete, and no leftover outlives the next run.
TEST(ResultDirectoryTest, RandomHistoriesAlwaysLeaveTheLastCommittedResult) {
  std::mt19937 rng(20261217);
  for (int draw = 0; draw < 20; ++draw) {
    const fs::path root = FreshDirectory("history");
    std::string last_committed;
    for (int step = 0; step < 8; ++step) {
      const int action = std::uniform_int_distribution<int>(0, 2)(rng);
      internal::SetRenameExchangeEnabledForTesting(std::uniform_int_distribution<int>(0, 1)(rng));
      const std::string content = std::to_string(draw) + "/" + std::to_string(step);
      if (action == 2) {
        // A killed run of a dead process: an abandoned staging with a partial file.
        WriteText(root / ("run.tmp-99999" + std::to_string(step) + "-0000abcd") / "a.txt", "x");
        continue;
      }
      try {
        ResultDirectory run(root / "run");
        run.Write("a.txt", content);
        run.Write("b.txt", content);
        if (action == 1) throw std::runtime_error("failure");
        run.Commit();
        last_committed = content;
      } catch (const std::runtime_error&) {
      }
      EXPECT_EQ(EntriesWithoutLocks(root).size(), last_committed.empty() ? 0u : 1u);
    }
    internal::SetRenameExchangeEnabledForTesting(true);
    if (last_committed.empty()) continue;
    EXPECT_EQ(ReadWholeFile(root / "run" / "a.txt"), last_committed);
    EXPECT_EQ(ReadWholeFile(root / "run" / "b.txt"), last_committed);
  }
}

TEST(WriteFileAtomicallyTest, WritesWholeContent) {
  const fs::path root = FreshDirectory("atomic");
  WriteFileAtomically(root / "x.json", "{\"a\": 1}");
  EXPECT_EQ(ReadWholeFile(root / "x.json"), "{\"a\": 1}");
  EXPECT_EQ(EntriesWithoutLocks(root), std::vector<std::string>{"x.json"});
}

TEST(WriteFileAtomicallyTest, ErrorsNameThePathAndTheOsReason) {
  const fs::path root = FreshDirectory("atomic_errors");
  WriteText(root / "file", "x");
  try {
    WriteFileAtomically(root / "file" / "x.json", "{}");
    FAIL() << "no error";
  } catch (const IoError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find((root / "file").string()), std::string::npos) << message;
    EXPECT_NE(message.find("Not a directory"), std::string::npos) << message;
  }
  // A folder in the way of the rename: the temporary file is removed.
  fs::create_directories(root / "dir.json" / "inside");
  try {
    WriteFileAtomically(root / "dir.json", "{}");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("dir.json"), std::string::npos) << e.what();
  }
  EXPECT_EQ(EntriesWithoutLocks(root), (std::vector<std::string>{"dir.json", "file"}));
}

TEST(RemoveStaleTemporaryFilesTest, RemovesOnlyTemporariesOfOtherProcesses) {
  const fs::path root = FreshDirectory("temporaries");
  const std::string own = std::to_string(::getpid());
  for (const std::string& name : std::vector<std::string>
       {"a.json.tmp-999995", "b.csv.tmp-999996-0000beef", "c.json.tmp-" + own, "notes.tmp-draft",
        "keep.json"}) {
    WriteText(root / name, "x");
  }
  RemoveStaleTemporaryFiles(root);
  EXPECT_EQ(EntriesWithoutLocks(root),
            (std::vector<std::string>{"c.json.tmp-" + own, "keep.json", "notes.tmp-draft"}));
}

}  // namespace
}  // namespace frlq
