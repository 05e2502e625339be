// Safe, atomic result output.
//
// Where a run may write. A result folder may be written only when it does not exist yet, is
// empty, or is frlq's own result: it carries the marker file `.frlq-result` (JSON: tool, version,
// git commit, command, date), which every result folder gets, or, for results written before the
// marker existed, a provenance.json / result.json / run.json / batch.json / fit.json /
// metrics.json whose provenance names the tool "frlq". Everything else is refused with
// InputError (exit status 2) naming the config file (or "command line"), the key or flag, the
// path and what was expected: an empty path, ".", "..", the filesystem root, the working folder
// or one of its ancestors, a symbolic link, a file, and any folder that holds files but no
// marker (a folder of configs or problems, the results root, a source tree). Commands check this
// and take the output's lock (output_lock.h) with ReserveResultFolder() at their START, before
// any computation, so a bad output path costs nothing and two runs on one output collide at once.
//
// How a run writes. ResultDirectory stages the run in a fresh folder beside the destination,
// <name>.tmp-<pid>-<random>, and Commit() swaps it in with renameat2(RENAME_EXCHANGE): there is
// no moment without a complete result at the destination, and a failed or killed run leaves the
// previous result as it was. The exchanged-out previous result is then deleted; a kill at that
// point leaves it as a staging folder, which the next run removes. On a filesystem that refuses
// RENAME_EXCHANGE, Commit() falls back to two renames (previous result aside as
// <staging>.previous, staging in); a kill between them is repaired by the next run, which puts
// the previous result back. Staging folders are cleaned only by a run that holds the output's
// lock, so a live run's staging is never touched (a live run holds the lock); old-style
// <name>.tmp-<pid> and <name>.old-<pid> leftovers of earlier versions are cleaned the same way.
//
// Whole pipelines. Inside a ResultTransaction (`frlq run`), Commit() only hands the staged folder
// to the transaction; ResultTransaction::Commit() swaps every folder in at the end, so a pipeline
// that fails at step 3 leaves the results of steps 1 and 2 as they were. Later steps read earlier
// steps' staged files through ResultTransaction::Resolve().
//
// File writes report the OS reason: IoError (an InputError, exit 2) such as
// "cannot write results/x/history.csv: No space left on device (errno 28)", and remove their
// temporary files on failure.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/output_lock.h"

namespace frlq {

/// Name of the marker file every result folder carries.
inline constexpr const char* kResultMarkerName = ".frlq-result";

/// Writes `contents` to `path` through a temporary file (<path>.tmp-<pid>-<random>) and rename(2)
/// in the same folder, creating parent folders as needed. Throws IoError naming the path and the
/// OS reason (the temporary file is removed).
void WriteFileAtomically(const std::filesystem::path& path, const std::string& contents);

/// Reads a whole file; throws InputError naming the path when it cannot be read.
std::string ReadWholeFile(const std::filesystem::path& path);

/// Whether `folder` is one of frlq's result folders (marker, or a legacy result; see above).
bool IsFrlqResultFolder(const std::filesystem::path& folder);

/// Throws InputError(source.file, source.key, path, expectation) unless `path` may receive a
/// result folder (see the file comment). Creates nothing.
void CheckResultFolderPath(const std::filesystem::path& path, const OutputSource& source);

/// CheckResultFolderPath + OutputLock::Acquire: call at the start of a command, before any
/// computation, and keep the lock for the whole run.
OutputLock ReserveResultFolder(const std::filesystem::path& path, const OutputSource& source);

/// For a single output file (`frlq model --bode FILE`): throws InputError unless `path` is a
/// non-empty path of a file that does not exist yet or is frlq's own, i.e. starts with
/// `own_header` (the first line frlq writes into such files). Refuses folders and symbolic
/// links. Creates nothing.
void CheckResultFilePath(const std::filesystem::path& path, const OutputSource& source,
                         const std::string& own_header);

/// CheckResultFilePath + OutputLock::Acquire + removal of <name>.tmp-* files of dead runs.
OutputLock ReserveResultFile(const std::filesystem::path& path, const OutputSource& source,
                             const std::string& own_header);

/// Writes the marker into `folder` (created with parents as needed) unless it has one. For
/// outputs written in place, such as a batch folder. Throws IoError.
void EnsureResultMarker(const std::filesystem::path& folder);

/// Removes regular files named <prefix>.tmp-* in `folder` (temporary files of WriteFileAtomically
/// left by killed runs). Call only while holding the lock of everything written there.
void RemoveStaleTemporaryFiles(const std::filesystem::path& folder);

class ResultDirectory {
 public:
  /// Checks `final_path` (CheckResultFolderPath), locks it (re-entrant, see output_lock.h),
  /// cleans stale staging of dead runs and creates a fresh staging folder holding the marker.
  /// Throws InputError / IoError.
  explicit ResultDirectory(std::filesystem::path final_path, const OutputSource& source = {});
  ResultDirectory(const ResultDirectory&) = delete;
  ResultDirectory& operator=(const ResultDirectory&) = delete;
  /// Removes the staging folder unless Commit() succeeded.
  ~ResultDirectory();

  /// Where to write files during the run.
  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& final_path() const { return final_; }
  /// staging() / name, for convenience.
  std::filesystem::path File(const std::string& name) const { return staging_ / name; }
  /// Writes staging() / name (parent folders created). Throws IoError.
  void Write(const std::string& name, const std::string& contents) const;

  /// Replaces final_path() by the staging folder (see the file comment); inside a
  /// ResultTransaction, hands it to the transaction instead. Idempotent. Throws IoError.
  void Commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  OutputLock lock_;
  bool committed_ = false;
};

/// Groups the result folders of a pipeline so they are all swapped in at the end (see the file
/// comment). At most one is active per process at a time (ContractError otherwise); not for use
/// from several threads.
class ResultTransaction {
 public:
  ResultTransaction();
  ResultTransaction(const ResultTransaction&) = delete;
  ResultTransaction& operator=(const ResultTransaction&) = delete;
  /// Unless committed: removes every staged folder; the previous results stay as they were.
  ~ResultTransaction();

  /// `path` inside a folder staged in this transaction but not yet swapped in: the same path in
  /// its staging folder; any other path unchanged.
  std::filesystem::path Resolve(const std::filesystem::path& path) const;

  /// Swaps every staged folder in, in the order they were committed. Each swap is atomic; an I/O
  /// error part-way (IoError) leaves the earlier folders new and the later ones as they were.
  void Commit();

  /// The active transaction of this process, or null. For ResultDirectory::Commit.
  static ResultTransaction* Active();
  /// Takes over a staged folder and its lock. For ResultDirectory::Commit.
  void Adopt(std::filesystem::path final_path, std::filesystem::path staging, OutputLock lock);

 private:
  struct Staged {
    std::filesystem::path final_path;
    std::filesystem::path staging;
    OutputLock lock;
  };
  std::vector<Staged> staged_;
  bool committed_ = false;
};

namespace internal {
/// Tests only: with false, ResultDirectory::Commit takes the fallback path of a filesystem that
/// refuses renameat2(RENAME_EXCHANGE).
void SetRenameExchangeEnabledForTesting(bool enabled);
}  // namespace internal

}  // namespace frlq
