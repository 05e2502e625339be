#include "batch/job_runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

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

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, null_fd, STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out_fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err_fd, STDERR_FILENO);
  pid_t pid = -1;
  const int spawn_error =
      ::posix_spawn(&pid, options_.executable.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  close_all();
  if (spawn_error != 0) {
    outcome.stderr_tail = "cannot start " + options_.executable + ": " + std::strerror(spawn_error);
    outcome.wall_time_s = elapsed();
    return outcome;
  }
  outcome.launched = true;

  int status = 0;
  pid_t waited = -1;
  do {
    waited = ::waitpid(pid, &status, 0);
  } while (waited < 0 && errno == EINTR);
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
