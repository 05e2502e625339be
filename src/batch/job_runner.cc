#include "batch/job_runner.h"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <memory>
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

// What the child of StartJobProcess needs; prepared by the parent, since the child shares the
// parent's memory (CLONE_VM) and must not allocate.
struct ChildStart {
  const char* executable;
  char* const* argv;
  char* const* envp;
  pid_t parent;
  int null_fd, out_fd, err_fd;
  int exec_error;  // written by the child when it cannot exec (the parent is suspended meanwhile)
};

// Runs in the child between clone and exec, in the parent's address space while the parent
// thread is suspended (CLONE_VFORK): raw system calls only, no allocation, no locks.
int ChildMain(void* argument) {
  ChildStart& start = *static_cast<ChildStart*>(argument);
  // Its own process group: a batch can stop a job with everything it started, and a terminal's
  // Ctrl-C reaches the batch, which stops its jobs (SignalRunningJobs), not the jobs directly.
  ::setpgid(0, 0);
  // Dies with the batch, even when the batch is killed with SIGKILL. The signal is sent when the
  // thread that started the job exits; that thread waits for this job, so it lives as long as
  // the job.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != start.parent) ::_exit(127);  // the batch died before prctl
  // Every signal is blocked (by the parent, before clone). Handlers of the batch must never run
  // here (they would run in the batch's memory), so every caught signal goes back to its default
  // before the mask is cleared; SIGPIPE too, in case the batch ignores it.
  for (int signal = 1; signal < NSIG; ++signal) {
    struct sigaction current {};
    if (::sigaction(signal, nullptr, &current) != 0) continue;
    const bool caught = (current.sa_flags & SA_SIGINFO) != 0 || (current.sa_handler != SIG_DFL &&
                                                                 current.sa_handler != SIG_IGN);
    if (caught || signal == SIGPIPE) {
      struct sigaction default_action {};
      default_action.sa_handler = SIG_DFL;
      ::sigaction(signal, &default_action, nullptr);
    }
  }
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  if (::dup2(start.null_fd, STDIN_FILENO) < 0 || ::dup2(start.out_fd, STDOUT_FILENO) < 0 ||
      ::dup2(start.err_fd, STDERR_FILENO) < 0) {
    start.exec_error = errno;
    ::_exit(127);
  }
  ::execve(start.executable, start.argv, start.envp);
  start.exec_error = errno;
  ::_exit(127);
}

// Starts a job; returns its pid, or -1 with `message` set when it could not start.
//
// clone(CLONE_VM | CLONE_VFORK) instead of fork: fork copies the batch's page tables (and
// write-protects its pages) for every job, which was ~0.8 ms of the batch's CPU per job for a
// 40 MB process and grows with its size; sharing the memory until exec costs ~0.1 ms whatever
// the size. posix_spawn does the same, but cannot set PR_SET_PDEATHSIG.
pid_t StartJobProcess(const std::string& executable, const std::vector<char*>& argv,
                      const std::vector<char*>& envp, int null_fd, int out_fd, int err_fd,
                      std::string* message) {
  ChildStart start{executable.c_str(), argv.data(), envp.data(), ::getpid(),
                   null_fd,            out_fd,      err_fd,      0};
  // The child runs on a stack of its own, so that it cannot overwrite the parent's frames.
  constexpr std::size_t kChildStackBytes = 64 * 1024;
  std::unique_ptr<char[]> stack(new char[kChildStackBytes]);
  sigset_t all, previous;
  sigfillset(&all);
  ::pthread_sigmask(SIG_SETMASK, &all, &previous);
  const pid_t pid = ::clone(ChildMain, stack.get() + kChildStackBytes,
                            CLONE_VM | CLONE_VFORK | SIGCHLD, &start);
  const int clone_error = errno;
  // Returns when the child has exec'd or exited.
  if (pid > 0) {
    ::setpgid(pid, pid);  // already done by the child; EACCES after its exec is harmless
    TrackJob(pid);
  }
  ::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  if (pid < 0) {
    *message = "cannot start " + executable + ": clone: " + std::strerror(clone_error);
    return -1;
  }
  if (start.exec_error != 0) {
    ::waitpid(pid, nullptr, 0);
    UntrackJob(pid);
    *message = "cannot start " + executable + ": " + std::strerror(start.exec_error);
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
    : options_(std::move(options)), environment_(JobEnvironment()) {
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
  // No progress line: a job's stderr.txt and job.json's message keep only what went wrong
  // (every job kind, tune | evaluate | identify, takes --quiet).
  arguments.push_back("--quiet");
  std::vector<char*> argv;
  for (auto& a : arguments) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (const auto& e : environment_) envp.push_back(const_cast<char*>(e.c_str()));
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
