// Reading input files (configs, model descriptions, data) with stated limits.
//
// Every loader reads its file through ReadInputFile so that the same rules hold for all of them:
// the path must name a regular file (a directory is reported as a directory, not as an empty
// file), the file must not exceed the size stated for its kind (so a 200 MB file given by mistake
// is refused at once instead of being parsed for half a minute), it must be text (no NUL byte),
// and a leading UTF-8 byte-order mark (what spreadsheet programs write) is removed. CRLF line
// ends are left in place: the YAML parser and the CSV readers accept them.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace frlq {

/// What a file is, for its size limit and for messages.
enum class InputFileKind {
  kConfig,  ///< YAML: configs, model descriptions, specs, parameter files, batch files
  kCsv,     ///< CSV data: frequency-response data, designs tables
};

/// Largest YAML input accepted: 1 MiB. The shipped configs are < 4 KiB and the model
/// description < 8 KiB; a file a thousand times larger is a mistake (a data file given as a
/// config), and parsing one costs seconds and gigabytes in yaml-cpp.
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t{1} << 20;
/// Largest CSV input accepted: 64 MiB (about a million rows of frequency, magnitude, phase,
/// coherence; the shipped data are < 20 KiB). The parsed rows take ~10x the file size in memory.
inline constexpr std::size_t kMaxCsvFileBytes = std::size_t{64} << 20;

/// Size limit of `kind` in bytes.
std::size_t MaxInputFileBytes(InputFileKind kind);

/// Reads the whole of `path`. Throws InputError (naming the path) when it does not exist, is a
/// directory or another non-regular file, cannot be opened, exceeds MaxInputFileBytes(kind), or
/// contains a NUL byte (binary). Removes a leading UTF-8 byte-order mark.
std::string ReadInputFile(const std::filesystem::path& path, InputFileKind kind);

/// `text` without a leading UTF-8 byte-order mark (EF BB BF).
std::string_view WithoutByteOrderMark(std::string_view text);

}  // namespace frlq
