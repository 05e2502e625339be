#include "core/result_directory.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "core/input_error.h"
#include "core/io_error.h"
#include "core/provenance.h"

namespace frlq {
namespace fs = std::filesystem;
namespace {

bool g_rename_exchange_enabled = true;

long Pid() { return static_cast<long>(::getpid()); }

// "<pid>-<8 hex digits>": unique per call even within one process, so two ResultDirectory or
// WriteFileAtomically calls for the same destination never share a staging name.
std::string UniqueSuffix() {
  static std::mt19937_64 rng{std::random_device{}() ^ static_cast<std::uint64_t>(::getpid())};
  static std::mutex mutex;
  std::uint64_t draw;
  {
    std::lock_guard<std::mutex> guard(mutex);
    draw = rng();
  }
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%ld-%08llx", Pid(),
                static_cast<unsigned long long>(draw & 0xffffffffull));
  return buffer;
}

// The path without a trailing separator ("results/x/" -> "results/x").
fs::path WithoutTrailingSeparator(const fs::path& path) {
  fs::path normal = path.lexically_normal();
  if (normal.filename().empty() && normal.has_parent_path() && normal != normal.root_path()) {
    normal = normal.parent_path();
  }
  return normal;
}

fs::path ParentOf(const fs::path& path) {
  const fs::path parent = path.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

void CreateFolders(const fs::path& folder) {
  std::error_code error;
  fs::create_directories(folder, error);
  if (error) throw IoError("create the folder", folder.string(), error.value());
}

// Writes a whole file with POSIX calls so that errno (ENOSPC, EACCES, EROFS, ...) reaches the
// message; the file is removed when the write fails.
void WriteWholeFile(const fs::path& path, const std::string& contents, const fs::path& shown) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError("write", shown.string(), errno);
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      ::unlink(path.c_str());
      throw IoError("write", shown.string(), error);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(path.c_str());
    throw IoError("write", shown.string(), error);
  }
}

std::string CommandLineOfThisProcess() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!raw.empty() && raw.back() == '\0') raw.pop_back();
  for (char& c : raw) {
    if (c == '\0') c = ' ';
  }
  return raw;
}

void WriteMarker(const fs::path& folder) {
  const nlohmann::json marker{{"tool", "frlq"},
                              {"version", ToolVersion()},
                              {"git_commit", GitCommit()},
                              {"command", CommandLineOfThisProcess()},
                              {"created_utc", UtcNowIso8601()}};
  WriteWholeFile(folder / kResultMarkerName, marker.dump(2) + "\n", folder / kResultMarkerName);
}

bool NamesFrlq(const nlohmann::json& j) {
  if (!j.is_object()) return false;
  if (j.contains("tool") && j["tool"] == "frlq") return true;
  return j.contains("provenance") && j["provenance"].is_object() &&
         j["provenance"].contains("tool") && j["provenance"]["tool"] == "frlq";
}

bool JsonFileNamesFrlq(const fs::path& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return false;
  // Result JSON files are small; a huge file is not one of ours.
  if (fs::file_size(path, error) > (64u << 20) || error) return false;
  std::ifstream in(path, std::ios::binary);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return NamesFrlq(j);
}

std::string SomeEntries(const fs::path& folder) {
  std::string listing;
  int count = 0;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    if (count < 3) {
      listing += (listing.empty() ? "" : ", ") + entry.path().filename().string();
    }
    ++count;
  }
  if (count > 3) listing += ", ... (" + std::to_string(count) + " entries)";
  return listing;
}

[[noreturn]] void Refuse(const fs::path& path, const OutputSource& source,
                         const std::string& expected) {
  throw InputError(source.file, source.key, path.string(), expected);
}

// Refuses paths whose nearest existing ancestor is not a folder.
void CheckParents(const fs::path& path, const OutputSource& source) {
  fs::path parent = fs::absolute(path).parent_path();
  std::error_code error;
  while (!parent.empty()) {
    const fs::file_status status = fs::status(parent, error);
    if (fs::exists(status)) {
      if (!fs::is_directory(status)) {
        Refuse(path, source,
               "a path inside folders, but " + parent.string() + " is a file, not a folder");
      }
      if (::access(parent.c_str(), W_OK | X_OK) != 0) {
        const int reason = errno;
        if (reason == EACCES || reason == EROFS) {
          Refuse(path, source,
                 "a path where frlq may create files, but " + parent.string() +
                     " is not writable (" + std::strerror(reason) + ")");
        }
      }
      return;
    }
    if (parent == parent.root_path()) return;
    parent = parent.parent_path();
  }
}

// Whether `ancestor` is `path` or one of its parents (both absolute and normal).
bool IsSameOrAncestor(const fs::path& ancestor, const fs::path& path) {
  auto a = ancestor.begin();
  auto p = path.begin();
  for (; a != ancestor.end(); ++a, ++p) {
    if (a->empty()) continue;  // trailing separator
    if (p == path.end() || *a != *p) return false;
  }
  return true;
}

// Staging and leftovers of runs of the destination `name`: "<name>.tmp-<pid>[-<hex>][.previous]"
// (this version) and "<name>.tmp-<pid>" / "<name>.old-<pid>" (earlier versions).
struct Leftover {
  long pid = 0;
  bool holds_previous = false;  // a previous result moved aside (restore it if the result is gone)
};
std::optional<Leftover> ParseLeftover(const std::string& entry, const std::string& name) {
  if (entry.size() <= name.size() + 1 || entry.compare(0, name.size(), name) != 0) {
    return std::nullopt;
  }
  static const std::regex kPattern(R"(^\.(tmp|old)-([0-9]+)(-[0-9a-f]+)?(\.previous)?$)");
  std::smatch match;
  const std::string rest = entry.substr(name.size());
  if (!std::regex_match(rest, match, kPattern)) return std::nullopt;
  Leftover leftover;
  leftover.pid = std::stol(match[2].str());
  leftover.holds_previous = match[1].str() == "old" || match[4].matched;
  return leftover;
}

// Called while holding the destination's lock: no live run of another process can own any of
// these leftovers (it would hold the lock), so each belongs to a dead run.
void CleanLeftovers(const fs::path& final_path) {
  const fs::path parent = ParentOf(final_path);
  const std::string name = final_path.filename().string();
  std::error_code error;
  std::vector<std::pair<fs::path, Leftover>> found;
  for (const auto& entry : fs::directory_iterator(parent, error)) {
    const auto leftover = ParseLeftover(entry.path().filename().string(), name);
    if (!leftover || leftover->pid == Pid()) continue;
    if (!entry.is_directory(error)) continue;
    found.emplace_back(entry.path(), *leftover);
  }
  // First put back a previous result that a killed commit left aside, then remove the rest.
  for (const auto& [path, leftover] : found) {
    if (leftover.holds_previous && !fs::exists(final_path, error)) {
      fs::rename(path, final_path, error);
    }
  }
  for (const auto& [path, leftover] : found) {
    if (fs::exists(path, error)) fs::remove_all(path, error);
  }
}

bool ExchangeUnsupported(int error) {
  return error == EINVAL || error == ENOSYS || error == ENOTSUP || error == EOPNOTSUPP;
}

// Puts `staging` at `final_path` (see the file comment of result_directory.h).
void SwapIn(const fs::path& staging, const fs::path& final_path) {
  std::error_code error;
  if (!fs::exists(fs::symlink_status(final_path, error))) {
    if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, final_path.c_str(), RENAME_NOREPLACE) ==
        0) {
      return;
    }
    const int reason = errno;
    if (ExchangeUnsupported(reason)) {
      if (::rename(staging.c_str(), final_path.c_str()) == 0) return;
    }
    if (reason != EEXIST) throw IoError("move the result into place at", final_path.string(), reason);
  }
  if (g_rename_exchange_enabled &&
      ::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, final_path.c_str(), RENAME_EXCHANGE) == 0) {
    // `staging` now holds the previous result. A kill before it is removed leaves it as a staging
    // folder of a dead run, which the next run on this output removes.
    fs::remove_all(staging, error);
    return;
  }
  const int reason = g_rename_exchange_enabled ? errno : EINVAL;
  if (!ExchangeUnsupported(reason)) {
    throw IoError("replace the result at", final_path.string(), reason);
  }
  // Two renames. Between them the destination is missing; the previous result is kept under a
  // name the next run recognizes and puts back (CleanLeftovers).
  const fs::path previous = staging.string() + ".previous";
  if (::rename(final_path.c_str(), previous.c_str()) != 0) {
    throw IoError("move the previous result aside from", final_path.string(), errno);
  }
  if (::rename(staging.c_str(), final_path.c_str()) != 0) {
    const int failure = errno;
    ::rename(previous.c_str(), final_path.c_str());
    throw IoError("move the result into place at", final_path.string(), failure);
  }
  fs::remove_all(previous, error);
}

ResultTransaction* g_active_transaction = nullptr;

}  // namespace

namespace internal {
void SetRenameExchangeEnabledForTesting(bool enabled) { g_rename_exchange_enabled = enabled; }
}  // namespace internal

void WriteFileAtomically(const fs::path& path, const std::string& contents) {
  if (path.has_parent_path()) CreateFolders(path.parent_path());
  const fs::path temporary = path.string() + ".tmp-" + UniqueSuffix();
  WriteWholeFile(temporary, contents, path);
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw IoError("replace", path.string(), error);
  }
}

std::string ReadWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "", "a readable file (cannot open it)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

bool IsFrlqResultFolder(const fs::path& folder) {
  std::error_code error;
  if (!fs::is_directory(folder, error)) return false;
  if (fs::exists(folder / kResultMarkerName, error)) {
    return JsonFileNamesFrlq(folder / kResultMarkerName);
  }
  for (const char* legacy :
       {"provenance.json", "result.json", "run.json", "batch.json", "fit.json", "metrics.json"}) {
    if (JsonFileNamesFrlq(folder / legacy)) return true;
  }
  return false;
}

void CheckResultFolderPath(const fs::path& path, const OutputSource& source) {
  if (path.empty()) Refuse(path, source, "a folder path for the results (the path is empty)");
  const fs::path normal = WithoutTrailingSeparator(path);
  const std::string last = normal.filename().string();
  if (last.empty() || last == "." || last == "..") {
    Refuse(path, source,
           "a result folder of its own, not '.', '..' or a root (frlq replaces the whole "
           "folder)");
  }
  const fs::path absolute = fs::absolute(normal).lexically_normal();
  std::error_code error;
  const fs::path cwd = fs::current_path(error);
  if (!error && IsSameOrAncestor(absolute, cwd.lexically_normal())) {
    Refuse(path, source,
           "a result folder of its own, not the working folder or one of its parents (frlq "
           "replaces the whole folder)");
  }
  const fs::file_status status = fs::symlink_status(normal, error);
  if (fs::is_symlink(status)) {
    Refuse(path, source, "a real folder, not a symbolic link (frlq replaces the whole folder)");
  }
  if (!fs::exists(status)) {
    CheckParents(normal, source);
    return;
  }
  if (!fs::is_directory(status)) {
    Refuse(path, source,
           "a folder for the results, but this is an existing file (frlq will not replace it)");
  }
  CheckParents(normal, source);
  if (IsFrlqResultFolder(normal)) return;
  if (fs::is_empty(normal, error) && !error) return;
  Refuse(path, source,
         "a new folder or one of frlq's own result folders (with a " +
             std::string(kResultMarkerName) + " marker), but this folder holds " +
             SomeEntries(normal) +
             " and no marker; frlq replaces the whole folder, so it will not write here");
}

OutputLock ReserveResultFolder(const fs::path& path, const OutputSource& source) {
  CheckResultFolderPath(path, source);
  return OutputLock::Acquire(WithoutTrailingSeparator(path), source);
}

void CheckResultFilePath(const fs::path& path, const OutputSource& source,
                         const std::string& own_header) {
  if (path.empty()) Refuse(path, source, "a file path (the path is empty)");
  const std::string text = path.string();
  const std::string last = path.filename().string();
  if (text.back() == '/' || last.empty() || last == "." || last == "..") {
    Refuse(path, source, "a file path, not a folder");
  }
  std::error_code error;
  const fs::file_status status = fs::symlink_status(path, error);
  if (fs::is_symlink(status)) Refuse(path, source, "a file path, not a symbolic link");
  if (fs::exists(status)) {
    if (fs::is_directory(status)) Refuse(path, source, "a file path, but this is a folder");
    if (!fs::is_regular_file(status)) Refuse(path, source, "a regular file path");
    std::ifstream in(path, std::ios::binary);
    std::string head(own_header.size(), '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    if (!in || head != own_header) {
      Refuse(path, source,
             "a new file or one frlq wrote (starting with '" + own_header +
                 "'), but this existing file has other contents; frlq will not replace it");
    }
  }
  CheckParents(path, source);
}

OutputLock ReserveResultFile(const fs::path& path, const OutputSource& source,
                             const std::string& own_header) {
  CheckResultFilePath(path, source, own_header);
  OutputLock lock = OutputLock::Acquire(path, source);
  // Temporary files of this output left by killed runs (we hold the lock, so none is live).
  const std::string name = path.filename().string();
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(ParentOf(path), error)) {
    const auto leftover = ParseLeftover(entry.path().filename().string(), name);
    if (leftover && leftover->pid != Pid() && entry.is_regular_file(error)) {
      fs::remove(entry.path(), error);
    }
  }
  return lock;
}

void EnsureResultMarker(const fs::path& folder) {
  CreateFolders(folder);
  std::error_code error;
  if (!fs::exists(folder / kResultMarkerName, error)) WriteMarker(folder);
}

void RemoveStaleTemporaryFiles(const fs::path& folder) {
  static const std::regex kTemporary(R"(^.+\.tmp-([0-9]+)(-[0-9a-f]+)?$)");
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    std::smatch match;
    if (!std::regex_match(name, match, kTemporary)) continue;
    if (std::stol(match[1].str()) == Pid() || !entry.is_regular_file(error)) continue;
    fs::remove(entry.path(), error);
  }
}

ResultDirectory::ResultDirectory(fs::path final_path, const OutputSource& source)
    : final_(WithoutTrailingSeparator(final_path)) {
  CheckResultFolderPath(final_, source);
  lock_ = OutputLock::Acquire(final_, source);
  CleanLeftovers(final_);
  const fs::path parent = ParentOf(final_);
  CreateFolders(parent);
  staging_ = parent / (final_.filename().string() + ".tmp-" + UniqueSuffix());
  if (::mkdir(staging_.c_str(), 0755) != 0) {
    throw IoError("create the staging folder", staging_.string(), errno);
  }
  try {
    WriteMarker(staging_);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging_, ignored);
    throw;
  }
}

ResultDirectory::~ResultDirectory() {
  if (!committed_) {
    std::error_code ignored;
    fs::remove_all(staging_, ignored);
  }
}

void ResultDirectory::Write(const std::string& name, const std::string& contents) const {
  const fs::path path = staging_ / name;
  if (path.has_parent_path()) CreateFolders(path.parent_path());
  WriteWholeFile(path, contents, final_ / name);
}

void ResultDirectory::Commit() {
  if (committed_) return;
  if (ResultTransaction* transaction = ResultTransaction::Active()) {
    transaction->Adopt(final_, staging_, std::move(lock_));
    committed_ = true;
    return;
  }
  SwapIn(staging_, final_);
  committed_ = true;
  lock_ = OutputLock();
}

ResultTransaction::ResultTransaction() {
  Require(g_active_transaction == nullptr, "ResultTransaction: another one is active");
  g_active_transaction = this;
}

ResultTransaction::~ResultTransaction() {
  if (!committed_) {
    std::error_code ignored;
    for (const Staged& s : staged_) fs::remove_all(s.staging, ignored);
  }
  if (g_active_transaction == this) g_active_transaction = nullptr;
}

ResultTransaction* ResultTransaction::Active() { return g_active_transaction; }

void ResultTransaction::Adopt(fs::path final_path, fs::path staging, OutputLock lock) {
  staged_.push_back({std::move(final_path), std::move(staging), std::move(lock)});
}

fs::path ResultTransaction::Resolve(const fs::path& path) const {
  if (path.empty()) return path;
  const fs::path absolute = fs::absolute(path).lexically_normal();
  for (const Staged& s : staged_) {
    const fs::path root = fs::absolute(s.final_path).lexically_normal();
    if (!IsSameOrAncestor(root, absolute)) continue;
    fs::path resolved = s.staging;
    auto a = root.begin();
    auto p = absolute.begin();
    for (; a != root.end(); ++a) {
      if (!a->empty()) ++p;
    }
    for (; p != absolute.end(); ++p) resolved /= *p;
    return resolved;
  }
  return path;
}

void ResultTransaction::Commit() {
  if (committed_) return;
  // Stop being active first: nothing may be staged into a transaction that is committing.
  if (g_active_transaction == this) g_active_transaction = nullptr;
  while (!staged_.empty()) {
    SwapIn(staged_.front().staging, staged_.front().final_path);
    staged_.erase(staged_.begin());
  }
  committed_ = true;
}

}  // namespace frlq
