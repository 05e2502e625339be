#include "core/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <map>
#include <mutex>

#include "core/input_error.h"
#include "core/io_error.h"

namespace frlq {
namespace fs = std::filesystem;
namespace {

// Locks held by this process: lock file -> (descriptor, number of OutputLock holders). flock is
// per open file description, so a second open() + flock() in the same process would conflict
// with the first; holders share one descriptor instead.
struct HeldLock {
  int fd = -1;
  int holders = 0;
};
std::mutex g_mutex;
std::map<std::string, HeldLock>& HeldLocks() {
  static std::map<std::string, HeldLock> locks;
  return locks;
}

std::string ReadHolderPid(int fd) {
  char buffer[32] = {};
  const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
  if (n <= 0) return "";
  std::string text(buffer, static_cast<std::size_t>(n));
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

void Release(const std::string& key) {
  if (key.empty()) return;
  std::lock_guard<std::mutex> guard(g_mutex);
  auto found = HeldLocks().find(key);
  if (found == HeldLocks().end()) return;
  if (--found->second.holders == 0) {
    ::close(found->second.fd);  // releases the flock
    HeldLocks().erase(found);
  }
}

}  // namespace

fs::path OutputLock::LockFileOf(const fs::path& target) {
  fs::path absolute = fs::absolute(target).lexically_normal();
  if (absolute.filename().empty()) absolute = absolute.parent_path();  // "dir/" -> "dir"
  return absolute.parent_path() / ("." + absolute.filename().string() + ".frlq-lock");
}

OutputLock::OutputLock(OutputLock&& other) noexcept : key_(std::move(other.key_)) {
  other.key_.clear();
}

OutputLock& OutputLock::operator=(OutputLock&& other) noexcept {
  if (this != &other) {
    Release(key_);
    key_ = std::move(other.key_);
    other.key_.clear();
  }
  return *this;
}

OutputLock::~OutputLock() { Release(key_); }

OutputLock OutputLock::Acquire(const fs::path& target, const OutputSource& source) {
  const fs::path lock_file = LockFileOf(target);
  std::error_code error;
  fs::create_directories(lock_file.parent_path(), error);
  if (error) throw IoError("create the folder", lock_file.parent_path().string(), error.value());
  const std::string key = lock_file.string();

  std::lock_guard<std::mutex> guard(g_mutex);
  auto found = HeldLocks().find(key);
  if (found != HeldLocks().end()) {
    ++found->second.holders;
    OutputLock lock;
    lock.key_ = key;
    return lock;
  }
  // O_CLOEXEC: a job process started by a batch must not inherit (and so prolong) the lock.
  const int fd = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError("create the lock file", key, errno);
  int status = -1;
  do {
    status = ::flock(fd, LOCK_EX | LOCK_NB);
  } while (status != 0 && errno == EINTR);
  if (status != 0) {
    const int lock_errno = errno;
    const std::string holder = ReadHolderPid(fd);
    ::close(fd);
    if (lock_errno != EWOULDBLOCK) throw IoError("lock", key, lock_errno);
    throw InputError(source.file, source.key, target.string(),
                     "an output no other frlq run is writing, but process " +
                         (holder.empty() ? std::string("?") : holder) +
                         " holds its lock (" + key +
                         "); wait for that run to finish or choose another output");
  }
  const std::string pid = std::to_string(static_cast<long>(::getpid())) + "\n";
  if (::ftruncate(fd, 0) == 0) {
    // The pid is only for the message of a run that collides with this one.
    const ssize_t ignored = ::pwrite(fd, pid.data(), pid.size(), 0);
    (void)ignored;
  }
  HeldLocks()[key] = HeldLock{fd, 1};
  OutputLock lock;
  lock.key_ = key;
  return lock;
}

bool OutputLock::IsLocked(const fs::path& target) {
  const fs::path lock_file = LockFileOf(target);
  {
    std::lock_guard<std::mutex> guard(g_mutex);
    if (HeldLocks().count(lock_file.string())) return true;
  }
  const int fd = ::open(lock_file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool locked = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return locked;
}

}  // namespace frlq
