#include "core/input_file.h"

#include <algorithm>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "core/input_error.h"

namespace frlq {
namespace fs = std::filesystem;

std::size_t MaxInputFileBytes(InputFileKind kind) {
  return kind == InputFileKind::kCsv ? kMaxCsvFileBytes : kMaxConfigFileBytes;
}

std::string_view WithoutByteOrderMark(std::string_view text) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  return text;
}

namespace {
std::string KindText(InputFileKind kind) {
  return kind == InputFileKind::kCsv ? "a CSV file" : "a YAML file";
}
std::string SizeText(std::size_t bytes) {
  return bytes % (std::size_t{1} << 20) == 0 ? std::to_string(bytes >> 20) + " MiB"
                                             : std::to_string(bytes) + " bytes";
}
}  // namespace

std::string ReadInputFile(const fs::path& path, InputFileKind kind) {
  const std::string name = path.string();
  // status() follows symbolic links, so a link to a file is a file.
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (name.empty()) throw InputError("", "file path", "", KindText(kind) + " (the path is empty)");
  if (!fs::exists(status)) {
    throw InputError(name, "", "",
                     KindText(kind) + " (no such file" +
                         (error && error != std::errc::no_such_file_or_directory
                              ? ": " + error.message()
                              : std::string()) +
                         ")");
  }
  if (fs::is_directory(status)) {
    throw InputError(name, "", "", KindText(kind) + " (this path is a directory)");
  }
  if (!fs::is_regular_file(status)) {
    throw InputError(name, "", "", KindText(kind) + " (this path is not a regular file)");
  }
  const std::uintmax_t size = fs::file_size(path, error);
  const std::size_t limit = MaxInputFileBytes(kind);
  if (!error && size > limit) {
    throw InputError(name, "", "", KindText(kind) + " of at most " + SizeText(limit) + " (it has " +
                         std::to_string(size) + " bytes)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(name, "", "",
                     KindText(kind) + " that can be read (cannot open it: " +
                         std::strerror(errno) + ")");
  }
  // Read at most limit + 1 bytes even if the file grew after the size check, in chunks sized
  // to the file: allocating (and zeroing) the whole limit for every file was ~38 % of a small
  // `frlq identify` run's wall time (page faults; measured with perf, 2026-12-18).
  std::string text;
  text.reserve(static_cast<std::size_t>(std::min<std::uintmax_t>(error ? 0 : size, limit)) + 1);
  constexpr std::size_t kChunkBytes = 1 << 16;
  char chunk[kChunkBytes];
  while (text.size() <= limit) {
    const std::size_t want = std::min(kChunkBytes, limit + 1 - text.size());
    in.read(chunk, static_cast<std::streamsize>(want));
    if (in.bad()) {
      throw InputError(name, "", "", KindText(kind) + " that can be read (read error)");
    }
    const auto got = static_cast<std::size_t>(in.gcount());
    text.append(chunk, got);
    if (got < want) break;  // end of file
  }
  if (text.size() > limit) {
    throw InputError(name, "", "", KindText(kind) + " of at most " + SizeText(limit));
  }
  const std::size_t nul = text.find('\0');
  if (nul != std::string::npos) {
    throw InputError(name, "byte " + std::to_string(nul), "",
                     KindText(kind) + " of text (found a NUL byte: a binary file?)");
  }
  const std::string_view body = WithoutByteOrderMark(text);
  if (body.size() != text.size()) text.erase(0, 3);
  return text;
}

}  // namespace frlq
