#include "batch/job_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "core/input_error.h"

extern char** environ;

namespace frlq::batch {
namespace fs = std::filesystem;
namespace {

// Environment of a job: ours without the variables by which Open MPI / PMIx tell a process that
// it is an MPI rank.
std::vector<std::string> JobEnvironment() {
  std::vector<std::string> out;
  for (char** e = environ; e && *e; ++e) {
    const std::string entry(*e);
    if (entry.rfind("OMPI_", 0) == 0 || entry.rfind("PMIX_", 0) == 0) continue;
    out.push_back(entry);
  }
  return out;
}

int OpenForChild(const fs::path& path, int flags) {
  return ::open(path.c_str(), flags | O_CLOEXEC, 0644);
}

// Process groups of the running jobs of this process (0: free slot), read by the signal handler,
// so only lock-free atomics. More concurrent jobs than slots are still run, just not tracked.
constexpr int kTrackedJobSlots = 4096;
std::atomic<pid_t> g_job_groups[kTrackedJobSlots];
static_assert(std::atomic<pid_t>::is_always_lock_free);

void TrackJob(pid_t pid) {
  for (auto& slot : g_job_groups) {
    pid_t free = 0;
    if (slot.compare_exchange_strong(free, pid)) return;
  }
}

void UntrackJob(pid_t pid) {
  for (auto& slot : g_job_groups) {
    pid_t expected = pid;
    if (slot.compare_exchange_strong(expected, 0)) return;
  }
}

// Runs in the child between fork and exec: async-signal-safe calls only.
[[noreturn]] void ExecJob(const char* executable, char* const* argv, char* const* envp,
                          pid_t parent, int null_fd, int out_fd, int err_fd, int report_fd) {
  // Its own process group: a batch can stop a job with everything it started, and a terminal's
  // Ctrl-C reaches the batch, which stops its jobs (SignalRunningJobs), not the jobs directly.
  ::setpgid(0, 0);
  // Dies with the batch, even when the batch is killed with SIGKILL. The signal is sent when the
  // thread that forked exits; that thread waits for this job, so it lives as long as the job.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(127);  // the batch died before prctl
  struct sigaction default_action {};
  default_action.sa_handler = SIG_DFL;
  for (int signal : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) ::sigaction(signal, &default_action, nullptr);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  if (::dup2(null_fd, STDIN_FILENO) < 0 || ::dup2(out_fd, STDOUT_FILENO) < 0 ||
      ::dup2(err_fd, STDERR_FILENO) < 0) {
    const int error = errno;
    (void)!::write(report_fd, &error, sizeof error);
    ::_exit(127);
  }
  ::execve(executable, argv, envp);
  const int error = errno;
  (void)!::write(report_fd, &error, sizeof error);
  ::_exit(127);
}

// Forks and execs a job; returns its pid, or -1 with `message` set when it could not start.
pid_t StartJobProcess(const std::string& executable, const std::vector<char*>& argv,
                      const std::vector<char*>& envp, int null_fd, int out_fd, int err_fd,
                      std::string* message) {
  // The child reports a failed exec through this pipe; a successful exec closes it (O_CLOEXEC).
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) {
    *message = std::string("cannot start ") + executable + ": pipe: " + std::strerror(errno);
    return -1;
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(report[0]);
    ExecJob(executable.c_str(), argv.data(), envp.data(), parent, null_fd, out_fd, err_fd,
            report[1]);
  }
  const int fork_error = errno;
  ::close(report[1]);
  if (pid < 0) {
    ::close(report[0]);
    *message = "cannot start " + executable + ": fork: " + std::strerror(fork_error);
    return -1;
  }
  ::setpgid(pid, pid);  // also here, so the group exists before we may signal it
  TrackJob(pid);
  int exec_error = 0;
  ssize_t n = -1;
  do {
    n = ::read(report[0], &exec_error, sizeof exec_error);
  } while (n < 0 && errno == EINTR);
  ::close(report[0]);
  if (n == static_cast<ssize_t>(sizeof exec_error)) {
    ::waitpid(pid, nullptr, 0);
    UntrackJob(pid);
    *message = "cannot start " + executable + ": " + std::strerror(exec_error);
    return -1;
  }
  return pid;
}

extern "C" void StopJobsAndExit(int signal) {
  SignalRunningJobs(SIGTERM);
  // End with the same signal, as an unhandled one would.
  ::signal(signal, SIG_DFL);
  ::raise(signal);
}

}  // namespace

bool SubprocessJobRunnerOptions::IsValid(std::string* error) const {
  if (executable.empty()) {
    if (error) *error = "executable: empty; expected the path of the program to run";
    return false;
  }
  if (stderr_tail_bytes < 1 || stderr_tail_bytes > 1000000) {
    if (error) {
      *error = "stderr_tail_bytes = " + std::to_string(stderr_tail_bytes) + ": expected 1..1000000";
    }
    return false;
  }
  return true;
}

SubprocessJobRunner::SubprocessJobRunner(SubprocessJobRunnerOptions options)
    : options_(std::move(options)) {
  std::string error;
  Require(options_.IsValid(&error), "SubprocessJobRunnerOptions: " + error);
}

JobOutcome SubprocessJobRunner::Run(const JobRequest& request) {
  JobOutcome outcome;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  fs::create_directories(request.job_directory);
  const fs::path stdout_path = request.job_directory / "stdout.txt";
  const fs::path stderr_path = request.job_directory / "stderr.txt";

  std::vector<std::string> arguments;
  arguments.push_back(options_.executable);
  for (const auto& a : options_.leading_arguments) arguments.push_back(a);
  arguments.push_back(JobKindName(request.kind));
  arguments.push_back(request.config_path.string());
  std::vector<char*> argv;
  for (auto& a : arguments) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> environment = JobEnvironment();
  std::vector<char*> envp;
  for (auto& e : environment) envp.push_back(e.data());
  envp.push_back(nullptr);

  const int null_fd = OpenForChild("/dev/null", O_RDONLY);
  const int out_fd = OpenForChild(stdout_path, O_WRONLY | O_CREAT | O_TRUNC);
  const int err_fd = OpenForChild(stderr_path, O_WRONLY | O_CREAT | O_TRUNC);
  auto close_all = [&] {
    for (int fd : {null_fd, out_fd, err_fd}) {
      if (fd >= 0) ::close(fd);
    }
  };
  if (null_fd < 0 || out_fd < 0 || err_fd < 0) {
    outcome.stderr_tail = "cannot open the job's stdout/stderr files in " +
                          request.job_directory.string() + ": " + std::strerror(errno);
    close_all();
    outcome.wall_time_s = elapsed();
    return outcome;
  }

  const pid_t pid = StartJobProcess(options_.executable, argv, envp, null_fd, out_fd, err_fd,
                                    &outcome.stderr_tail);
  close_all();
  if (pid < 0) {
    outcome.wall_time_s = elapsed();
    return outcome;
  }
  outcome.launched = true;

  // Wait for the job without reaping it, so that its process-group id cannot be reused while we
  // stop what it left running in its group; then reap it.
  siginfo_t info{};
  int waited = -1;
  do {
    waited = ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT);
  } while (waited < 0 && errno == EINTR);
  ::kill(-pid, SIGKILL);  // stray processes the job started in its group (ESRCH when none)
  int status = 0;
  pid_t reaped = -1;
  do {
    reaped = ::waitpid(pid, &status, 0);
  } while (reaped < 0 && errno == EINTR);
  UntrackJob(pid);
  if (reaped < 0) waited = -1;
  outcome.wall_time_s = elapsed();
  if (waited < 0) {
    outcome.stderr_tail = std::string("waitpid failed: ") + std::strerror(errno);
    return outcome;
  }
  if (WIFEXITED(status)) outcome.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) outcome.signal = WTERMSIG(status);
  outcome.stderr_tail = FileTail(stderr_path, options_.stderr_tail_bytes);
  return outcome;
}

void SignalRunningJobs(int signal) {
  for (auto& slot : g_job_groups) {
    const pid_t group = slot.load();
    if (group > 0) ::kill(-group, signal);
  }
}

void StopJobsOnTerminationSignals() {
  struct sigaction action {};
  action.sa_handler = StopJobsAndExit;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  for (int signal : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(signal, &action, nullptr);
}

std::string CurrentExecutablePath() {
  std::error_code error;
  const fs::path path = fs::read_symlink("/proc/self/exe", error);
  if (error) throw std::runtime_error("cannot resolve /proc/self/exe: " + error.message());
  return path.string();
}

std::string FileTail(const fs::path& path, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff begin = size > static_cast<std::streamoff>(max_bytes)
                                   ? size - static_cast<std::streamoff>(max_bytes)
                                   : 0;
  in.seekg(begin);
  std::string text(static_cast<std::size_t>(size - begin), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (begin > 0) {
    const auto newline = text.find('\n');
    if (newline != std::string::npos && newline + 1 < text.size()) text = text.substr(newline + 1);
  }
  return text;
}

}  // namespace frlq::batch
