// SubprocessJobRunner's process control: a job's stray processes die with it, jobs die with the
// batch (even on SIGKILL, through PR_SET_PDEATHSIG), SignalRunningJobs reaches a running job,
// and a program that cannot start is reported, not thrown.
#include "batch/job_runner.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

namespace frlq::batch {
namespace {
namespace fs = std::filesystem;

fs::path FreshDirectory(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("frlq_job_runner_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A job that runs `script` under /bin/sh (the config path is its $2).
SubprocessJobRunner ShellRunner(const std::string& script) {
  SubprocessJobRunnerOptions options;
  options.executable = "/bin/sh";
  options.leading_arguments = {"-c", script, "sh"};
  return SubprocessJobRunner(options);
}

JobRequest Request(const fs::path& dir) {
  return JobRequest{"0000", JobKind::kEvaluate, dir / "config.yaml", dir, dir / "result"};
}

// Whether process `pid` is gone (or a zombie about to be reaped), waiting up to `timeout`.
bool ProcessGone(pid_t pid, std::chrono::milliseconds timeout = std::chrono::milliseconds(3000)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string pid_text, name, state;
    if (!(stat >> pid_text >> name >> state) || state == "Z") return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

pid_t ReadPid(const fs::path& file, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    std::ifstream in(file);
    long pid = 0;
    if (in >> pid && pid > 0) return static_cast<pid_t>(pid);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

// frlq <kind> <config> --quiet: without --quiet, every successful job's stderr.txt (and the
// message in job.json) would hold its progress lines.
TEST(SubprocessJobRunnerTest, JobGetsKindConfigAndQuiet) {
  const fs::path dir = FreshDirectory("arguments");
  const fs::path arguments_file = dir / "arguments.txt";
  SubprocessJobRunner runner = ShellRunner("echo \"$#|$1|$2|$3\" > " + arguments_file.string());
  const JobOutcome outcome = runner.Run(Request(dir));
  ASSERT_EQ(outcome.exit_code, 0);
  std::ifstream in(arguments_file);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "3|evaluate|" + (dir / "config.yaml").string() + "|--quiet");
}

TEST(SubprocessJobRunnerTest, StrayProcessesOfAFinishedJobAreKilled) {
  const fs::path dir = FreshDirectory("stray");
  const std::string pid_file = (dir / "stray.pid").string();
  SubprocessJobRunner runner =
      ShellRunner("sleep 30 & echo $! > " + pid_file + ".tmp && mv " + pid_file + ".tmp " +
                  pid_file + "; exit 0");
  const JobOutcome outcome = runner.Run(Request(dir));
  EXPECT_TRUE(outcome.launched);
  EXPECT_EQ(outcome.exit_code, 0);
  const pid_t stray = ReadPid(pid_file, std::chrono::milliseconds(1000));
  ASSERT_GT(stray, 0);
  EXPECT_TRUE(ProcessGone(stray)) << "the job's background process outlived it";
}

TEST(SubprocessJobRunnerTest, JobsDieWhenTheBatchIsKilled) {
  const fs::path dir = FreshDirectory("parent_death");
  const std::string pid_file = (dir / "job.pid").string();
  // The "batch": a child process running one long job.
  const pid_t batch = ::fork();
  ASSERT_GE(batch, 0);
  if (batch == 0) {
    SubprocessJobRunner runner = ShellRunner("echo $$ > " + pid_file + ".tmp && mv " + pid_file +
                                             ".tmp " + pid_file + " && exec sleep 30");
    runner.Run(Request(dir));
    ::_exit(0);
  }
  const pid_t job = ReadPid(pid_file, std::chrono::milliseconds(3000));
  ASSERT_GT(job, 0);
  EXPECT_FALSE(ProcessGone(job, std::chrono::milliseconds(100)));
  ::kill(batch, SIGKILL);
  ::waitpid(batch, nullptr, 0);
  EXPECT_TRUE(ProcessGone(job)) << "the job outlived the SIGKILLed batch";
  if (!ProcessGone(job, std::chrono::milliseconds(0))) ::kill(job, SIGKILL);
}

TEST(SubprocessJobRunnerTest, SignalRunningJobsReachesARunningJob) {
  const fs::path dir = FreshDirectory("signal");
  SubprocessJobRunner runner = ShellRunner("exec sleep 30");
  JobOutcome outcome;
  std::thread worker([&] { outcome = runner.Run(Request(dir)); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  SignalRunningJobs(SIGTERM);
  worker.join();
  EXPECT_TRUE(outcome.launched);
  EXPECT_EQ(outcome.signal, SIGTERM);
  EXPECT_LT(outcome.wall_time_s, 10.0);
}

TEST(SubprocessJobRunnerTest, AProgramThatCannotStartIsReported) {
  const fs::path dir = FreshDirectory("missing");
  SubprocessJobRunnerOptions options;
  options.executable = (dir / "no_such_program").string();
  SubprocessJobRunner runner(options);
  const JobOutcome outcome = runner.Run(Request(dir));
  EXPECT_FALSE(outcome.launched);
  EXPECT_NE(outcome.stderr_tail.find("No such file or directory"), std::string::npos)
      << outcome.stderr_tail;
  EXPECT_NE(outcome.stderr_tail.find("no_such_program"), std::string::npos);
}

// Jobs start with clone(CLONE_VM | CLONE_VFORK): the child runs in the batch's memory until it
// execs, so no handler of the batch may run there, and the job must get default dispositions.
// With a handler for SIGUSR1 installed here, a job signalling itself must die of SIGUSR1 (the
// handler, had it run in the child, would have counted in this process's memory).
std::atomic<int> g_handled_usr1{0};
extern "C" void CountUsr1(int) { g_handled_usr1.fetch_add(1); }

TEST(SubprocessJobRunnerTest, JobsStartWithDefaultSignalDispositions) {
  const fs::path dir = FreshDirectory("dispositions");
  struct sigaction action {};
  action.sa_handler = CountUsr1;
  sigemptyset(&action.sa_mask);
  struct sigaction previous {};
  ASSERT_EQ(::sigaction(SIGUSR1, &action, &previous), 0);
  SubprocessJobRunner runner = ShellRunner("kill -USR1 $$; sleep 1; exit 0");
  // From several threads at once, as the batch runs them.
  std::vector<JobOutcome> outcomes(4);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < outcomes.size(); ++t) {
    threads.emplace_back([&, t] {
      const fs::path job = dir / std::to_string(t);
      fs::create_directories(job);
      outcomes[t] = runner.Run(Request(job));
    });
  }
  for (auto& thread : threads) thread.join();
  ::sigaction(SIGUSR1, &previous, nullptr);
  for (const JobOutcome& outcome : outcomes) {
    EXPECT_TRUE(outcome.launched);
    EXPECT_EQ(outcome.signal, SIGUSR1);
  }
  EXPECT_EQ(g_handled_usr1.load(), 0);
}

}  // namespace
}  // namespace frlq::batch
