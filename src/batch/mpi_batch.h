// Distributed batches under mpirun with dynamic load balancing.
//
// Rank 0 is the coordinator: it decides which jobs are pending (resume), hands out job indices
// one at a time to whichever rank asks, collects every job's record (sent back as JSON, so the
// summary does not need a shared file system, though resume does), and writes summary.csv,
// batch.json and report.html. Below kCoordinateOnlyFromRanks ranks, rank 0 also runs jobs itself
// on its own threads while it serves requests, so `mpirun -n 1` runs a batch too and every rank
// counts as a worker; from kCoordinateOnlyFromRanks ranks on it only coordinates (its job
// processes would compete with message handling for its core; MpiRunOptions::coordinator_jobs
// overrides the rule). A worker sends each record in the compact form of EncodeJobOutcome; the
// coordinator completes it from its own plan. Each rank runs
// `parallel_jobs_per_rank` jobs at a time (default 1: one rank per core, as mpirun places them).
// Only the main thread of a rank calls MPI (MPI_THREAD_FUNNELED); job threads hand their records
// to it. Every rank builds the same BatchPlan from the same batch file and base configs, so the
// generated configs, ids and results are the same as in a local run.
#pragma once

#include <optional>

#include "batch/batch_engine.h"

namespace frlq::batch {

/// How this process was started, from Open MPI's launcher environment (OMPI_COMM_WORLD_SIZE,
/// OMPI_COMM_WORLD_RANK); no MPI call is made.
struct MpiLaunch {
  bool under_mpirun = false;
  int world_size = 1;
  int world_rank = 0;
};
MpiLaunch DetectMpiLaunch();

/// True when this build has MPI support (CMake found MPI: FRLQ_HAVE_MPI).
bool MpiSupportBuilt();

/// MPI_Init_thread on construction, MPI_Finalize on destruction. Throws std::runtime_error when
/// MPI support is not built or initialization fails.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Rank 0's `value` on every rank (MPI_Bcast).
  int BroadcastFromCoordinator(int value) const;

 private:
  int rank_ = 0;
  int size_ = 1;
};

/// From this many ranks on, rank 0 runs no jobs by default (MpiRunOptions::coordinator_jobs =
/// -1): it then gives up 1/16 or less of the ranks, and keeps its core for coordination, which
/// matters at hundreds of ranks (see docs/batch_scaling.md).
inline constexpr int kCoordinateOnlyFromRanks = 16;

struct MpiRunOptions {
  /// Jobs each worker rank runs at a time; >= 1.
  int parallel_jobs_per_rank = 1;
  /// Jobs rank 0 runs itself besides coordinating: -1 (default) automatic, i.e.
  /// parallel_jobs_per_rank below kCoordinateOnlyFromRanks ranks and 0 from there on; 0 to
  /// coordinate only; n > 0 for n jobs. With a single rank at least 1 (nobody else runs jobs).
  int coordinator_jobs = -1;
  FailedJobPolicy failed_jobs = FailedJobPolicy::kRetry;
  /// Progress display of the coordinator (workers print nothing).
  ProgressOptions progress;
  /// Seconds the coordinator sleeps when no message is waiting; > 0. 1 ms answers requests
  /// quickly at negligible CPU cost next to job processes that take 0.1 s or more.
  double poll_interval_s = 0.001;

  bool IsValid(std::string* error) const;
};

/// Jobs rank 0 runs at a time in a world of `world_size` ranks under `options` (the rule of
/// MpiRunOptions::coordinator_jobs).
int CoordinatorJobs(const MpiRunOptions& options, int world_size);

/// Collective over MPI_COMM_WORLD: every rank must call it with the same plan. Returns the
/// summary on rank 0 and nullopt on the others. Throws std::runtime_error when MPI support is not
/// built, ContractError for invalid options.
std::optional<BatchSummary> RunBatchWithMpi(const MpiSession& session, const BatchPlan& plan,
                                            const MpiRunOptions& options, JobRunner& runner);

}  // namespace frlq::batch
