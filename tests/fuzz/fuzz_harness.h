// Shared harness of the libFuzzer targets (tests/fuzz/*_fuzzer.cc).
//
// Every target feeds the fuzzer's bytes to one frlq loader, exactly as the command-line program
// would read a user's file. The contract checked is the README's: bad input throws InputError
// whose message names the file; anything else escaping the loader (ContractError, a yaml-cpp or
// standard-library exception, a crash, a sanitizer report, a hang) is a finding, reported by
// std::abort() so that libFuzzer saves the input. The same targets are linked with
// replay_main.cc in the normal build, where CTest replays tests/data/fuzz_regressions/<target>/.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/input_error.h"

namespace frlq::fuzz {

/// Longest accepted error message. The inputs are at most a few kB (scripts/fuzz.sh sets
/// -max_len); a message that echoes a whole value back is a finding (issue 15, item 4: "messages
/// quote at most a short excerpt of a value").
inline constexpr std::size_t kMaxMessageLength = 2000;

[[noreturn]] inline void Finding(const std::string& what) {
  std::fprintf(stderr, "\nfrlq fuzz finding: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// Runs `load()`; returns normally when it succeeds or throws an InputError that names
/// `file_label` (the path the loader was given) and is not overlong; aborts otherwise.
template <typename Load>
void ExpectLoadOrInputError(const std::string& file_label, Load&& load) {
  try {
    load();
  } catch (const InputError& e) {
    const std::string message = e.what();
    if (message.find(file_label) == std::string::npos) {
      Finding("InputError does not name the file '" + file_label + "': " + message.substr(0, 500));
    }
    if (message.size() > kMaxMessageLength) {
      Finding("InputError message of " + std::to_string(message.size()) +
              " characters (more than " + std::to_string(kMaxMessageLength) +
              "): " + message.substr(0, 500));
    }
  } catch (const std::exception& e) {
    Finding(std::string("exception other than InputError: ") + e.what());
  } catch (...) {
    Finding("a non-std exception");
  }
}

/// The fuzzer's bytes as a string (may hold NULs and invalid UTF-8: loaders must cope).
inline std::string AsText(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Writes the bytes to <tmp>/frlq-fuzz-<pid>/<name> (for loaders that take a path) and returns
/// the path. The folder is per process, so parallel fuzzers never share a file; it is removed
/// when the process exits normally.
inline std::string WriteInputFile(const std::uint8_t* data, std::size_t size,
                                  const std::string& name) {
  namespace fs = std::filesystem;
  static const fs::path directory = [] {
    const fs::path d = fs::temp_directory_path() / ("frlq-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::atexit([] {
      std::error_code ignored;
      fs::remove_all(fs::temp_directory_path() / ("frlq-fuzz-" + std::to_string(::getpid())),
                     ignored);
    });
    return d;
  }();
  const fs::path path = directory / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) Finding("harness could not write " + path.string());
  return path.string();
}

}  // namespace frlq::fuzz
