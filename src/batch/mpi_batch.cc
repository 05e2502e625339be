#include "batch/mpi_batch.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "core/input_error.h"

#ifdef FRLQ_HAVE_MPI
#include <mpi.h>
#endif

namespace frlq::batch {

MpiLaunch DetectMpiLaunch() {
  MpiLaunch launch;
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  const char* rank = std::getenv("OMPI_COMM_WORLD_RANK");
  if (size) {
    launch.under_mpirun = true;
    launch.world_size = std::max(1, std::atoi(size));
    launch.world_rank = rank ? std::atoi(rank) : 0;
  }
  return launch;
}

bool MpiRunOptions::IsValid(std::string* error) const {
  if (parallel_jobs_per_rank < 1) {
    if (error) {
      *error =
          "parallel_jobs_per_rank = " + std::to_string(parallel_jobs_per_rank) + ": expected >= 1";
    }
    return false;
  }
  if (coordinator_jobs < -1) {
    if (error) {
      *error = "coordinator_jobs = " + std::to_string(coordinator_jobs) +
               ": expected -1 (automatic) or >= 0";
    }
    return false;
  }
  if (!(poll_interval_s > 0.0)) {
    if (error) *error = "poll_interval_s = " + std::to_string(poll_interval_s) + ": expected > 0";
    return false;
  }
  return true;
}

int CoordinatorJobs(const MpiRunOptions& options, int world_size) {
  // Alone, the coordinator must run the jobs: nobody else would.
  if (world_size == 1) return std::max(1, options.coordinator_jobs >= 0 ? options.coordinator_jobs
                                                                        : options.parallel_jobs_per_rank);
  if (options.coordinator_jobs >= 0) return options.coordinator_jobs;
  return world_size < kCoordinateOnlyFromRanks ? options.parallel_jobs_per_rank : 0;
}

#ifndef FRLQ_HAVE_MPI

bool MpiSupportBuilt() { return false; }
MpiSession::MpiSession() { throw std::runtime_error("this frlq was built without MPI support"); }
MpiSession::~MpiSession() = default;
int MpiSession::BroadcastFromCoordinator(int value) const { return value; }
std::optional<BatchSummary> RunBatchWithMpi(const MpiSession&, const BatchPlan&,
                                            const MpiRunOptions&, JobRunner&) {
  throw std::runtime_error("this frlq was built without MPI support");
}

#else

namespace {

constexpr int kTagRequest = 1;  // worker -> coordinator: give me a job (one int, ignored)
constexpr int kTagAssign = 2;   // coordinator -> worker: job index, or -1 for "no more jobs"
constexpr int kTagResult = 3;   // worker -> coordinator: a record (EncodeJobOutcome), no request
constexpr int kTagDone = 4;     // worker -> coordinator: all my jobs reported, I stop
// worker -> coordinator: a record and a request for the next job in one message (the common
// case: one message each way per job).
constexpr int kTagResultAndRequest = 5;

// Completes `request` without Open MPI's busy wait (a blocking MPI_Recv spins, with
// sched_yield when oversubscribed: measured 2-3 ms of a worker's CPU per job while the
// coordinator answered): MPI_Test, sleeping 50 us first and doubling up to `longest`.
void WaitWithoutSpinning(MPI_Request* request, std::chrono::duration<double> longest) {
  auto pause = std::chrono::duration<double>(50e-6);
  for (;;) {
    int done = 0;
    MPI_Test(request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(pause);
    pause = std::min(longest, 2 * pause);
  }
}

// The next job index from the coordinator (-1: none left), waited for without spinning.
int ReceiveAssignment(std::chrono::duration<double> longest) {
  int index = -1;
  MPI_Request request;
  MPI_Irecv(&index, 1, MPI_INT, 0, kTagAssign, MPI_COMM_WORLD, &request);
  WaitWithoutSpinning(&request, longest);
  return index;
}

// Hands out pending job positions, shared by the coordinator's job threads and remote requests.
class Dispenser {
 public:
  explicit Dispenser(std::vector<int> pending) : pending_(std::move(pending)) {}
  int Next() {
    std::lock_guard<std::mutex> lock(mutex_);
    return next_ < pending_.size() ? pending_[next_++] : -1;
  }

 private:
  std::vector<int> pending_;
  std::size_t next_ = 0;
  std::mutex mutex_;
};

BatchSummary Coordinate(const MpiSession& session, const BatchPlan& plan,
                        const MpiRunOptions& options, JobRunner& runner) {
  const auto start = std::chrono::steady_clock::now();
  ResumeState state = ScanFinishedJobs(plan, options.failed_jobs);
  BatchSummary summary;
  summary.records.resize(plan.jobs.size());
  for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
    if (state.reused[i]) summary.records[i] = std::move(*state.reused[i]);
  }
  ProgressReporter progress(static_cast<int>(plan.jobs.size()),
                            static_cast<int>(plan.jobs.size() - state.pending.size()), std::cerr,
                            options.progress);
  Dispenser dispenser(state.pending);
  std::mutex records_mutex;
  auto store = [&](JobRecord record) {
    const bool failed = record.status == JobStatus::kFailed;
    {
      std::lock_guard<std::mutex> lock(records_mutex);
      const auto index = static_cast<std::size_t>(record.index);
      Require(index < summary.records.size(), "MPI batch: job index out of range");
      summary.records[index] = std::move(record);
    }
    progress.JobFinished(failed);
  };

  std::vector<std::thread> local;
  const int own_jobs = CoordinatorJobs(options, session.size());
  for (int t = 0; t < own_jobs; ++t) {
    local.emplace_back([&] {
      for (int index = dispenser.Next(); index >= 0; index = dispenser.Next()) {
        store(RunPlannedJob(plan, plan.jobs[static_cast<std::size_t>(index)], runner));
      }
    });
  }

  // CPU of this thread (clock_gettime(CLOCK_THREAD_CPUTIME_ID)), for the message handling's
  // share of the coordinator's CPU (BatchSummary::coordinator_message_cpu_s).
  auto thread_cpu_s = [] {
    timespec now{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
  };
  double message_cpu_s = 0.0;
  int active_workers = session.size() - 1;
  std::string message;  // reused: no allocation per record
  const auto poll = std::chrono::duration<double>(options.poll_interval_s);
  while (active_workers > 0) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      std::this_thread::sleep_for(poll);
      continue;
    }
    const double handling_start = thread_cpu_s();
    const int source = status.MPI_SOURCE;
    if (status.MPI_TAG == kTagResult || status.MPI_TAG == kTagResultAndRequest) {
      int length = 0;
      MPI_Get_count(&status, MPI_CHAR, &length);
      message.resize(static_cast<std::size_t>(length));
      MPI_Recv(message.data(), length, MPI_CHAR, source, status.MPI_TAG, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      store(DecodeJobOutcome(message, plan));
      if (status.MPI_TAG == kTagResultAndRequest) {
        int index = dispenser.Next();
        MPI_Send(&index, 1, MPI_INT, source, kTagAssign, MPI_COMM_WORLD);
      }
    } else if (status.MPI_TAG == kTagRequest || status.MPI_TAG == kTagDone) {
      int ignored = 0;
      MPI_Recv(&ignored, 1, MPI_INT, source, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (status.MPI_TAG == kTagDone) {
        --active_workers;
      } else {
        int index = dispenser.Next();
        MPI_Send(&index, 1, MPI_INT, source, kTagAssign, MPI_COMM_WORLD);
      }
    } else {
      throw std::runtime_error("MPI batch: unexpected message tag " +
                               std::to_string(status.MPI_TAG) + " from rank " +
                               std::to_string(source));
    }
    message_cpu_s += thread_cpu_s() - handling_start;
  }
  for (auto& thread : local) thread.join();
  progress.Finish();

  summary.mode = "mpi";
  summary.processes = session.size();
  summary.parallel_jobs_per_process = options.parallel_jobs_per_rank;
  summary.coordinator_jobs = own_jobs;
  summary.coordinator_message_cpu_s = message_cpu_s;
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CountRecords(summary);
  return summary;
}

// A worker rank: asks for a job whenever one of its parallel_jobs_per_rank slots is free, runs
// it on one of as many long-lived threads (a thread per job, never joined until the end, kept
// each finished thread's stack: ~10 kB of resident memory per job), and sends each record back.
// Only this (main) thread calls MPI.
void Work(const BatchPlan& plan, const MpiRunOptions& options, JobRunner& runner) {
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<int> assigned;      // job indices handed to this rank, not yet started
  std::deque<JobRecord> finished;  // records not yet sent
  bool no_more_jobs = false;
  std::vector<std::thread> threads;
  for (int t = 0; t < options.parallel_jobs_per_rank; ++t) {
    threads.emplace_back([&] {
      for (;;) {
        int index = -1;
        {
          std::unique_lock<std::mutex> lock(mutex);
          changed.wait(lock, [&] { return !assigned.empty() || no_more_jobs; });
          if (assigned.empty()) return;
          index = assigned.front();
          assigned.pop_front();
        }
        JobRecord record = RunPlannedJob(plan, plan.jobs[static_cast<std::size_t>(index)], runner);
        std::lock_guard<std::mutex> lock(mutex);
        finished.push_back(std::move(record));
        changed.notify_all();
      }
    });
  }
  const auto longest_pause = std::chrono::duration<double>(options.poll_interval_s);
  auto start_job = [&](int index) {
    std::lock_guard<std::mutex> lock(mutex);
    assigned.push_back(index);
    changed.notify_all();
  };
  auto valid = [&](int index) { return index >= 0 && index < static_cast<int>(plan.jobs.size()); };
  int in_flight = 0;
  bool stop_asking = false;
  // Fill the slots; afterwards each record goes back with the request for the next job.
  while (!stop_asking && in_flight < options.parallel_jobs_per_rank) {
    int request = 0;
    MPI_Send(&request, 1, MPI_INT, 0, kTagRequest, MPI_COMM_WORLD);
    const int index = ReceiveAssignment(longest_pause);
    if (!valid(index)) {
      stop_asking = true;
    } else {
      ++in_flight;
      start_job(index);
    }
  }
  while (in_flight > 0) {
    std::unique_lock<std::mutex> lock(mutex);
    changed.wait(lock, [&] { return !finished.empty(); });
    JobRecord record = std::move(finished.front());
    finished.pop_front();
    lock.unlock();
    const std::string message = EncodeJobOutcome(record);
    MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0,
             stop_asking ? kTagResult : kTagResultAndRequest, MPI_COMM_WORLD);
    int index = -1;
    if (!stop_asking) index = ReceiveAssignment(longest_pause);
    if (valid(index)) {
      start_job(index);  // the slot stays busy
    } else {
      stop_asking = true;
      --in_flight;
    }
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    no_more_jobs = true;
    changed.notify_all();
  }
  for (auto& thread : threads) thread.join();
  int done = 0;
  MPI_Send(&done, 1, MPI_INT, 0, kTagDone, MPI_COMM_WORLD);
}

}  // namespace

bool MpiSupportBuilt() { return true; }

MpiSession::MpiSession() {
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    throw std::runtime_error("MPI_Init_thread failed");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  // Guard against a stub MPI library resolving the MPI symbols (seen with the full frlq program:
  // every rank then believes it is the coordinator and waits for workers forever).
  const MpiLaunch launch = DetectMpiLaunch();
  if (launch.under_mpirun && (launch.world_size != size_ || launch.world_rank != rank_)) {
    throw std::runtime_error(
        "MPI reports rank " + std::to_string(rank_) + " of " + std::to_string(size_) +
        " but mpirun started rank " + std::to_string(launch.world_rank) + " of " +
        std::to_string(launch.world_size) +
        ": the MPI calls do not reach Open MPI (a stub MPI library such as MUMPS's libmpiseq "
        "linked into the program?)");
  }
}

MpiSession::~MpiSession() { MPI_Finalize(); }

int MpiSession::BroadcastFromCoordinator(int value) const {
  // Workers wait here while the coordinator writes the outputs: no busy wait.
  MPI_Request request;
  MPI_Ibcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD, &request);
  WaitWithoutSpinning(&request, std::chrono::milliseconds(10));
  return value;
}

std::optional<BatchSummary> RunBatchWithMpi(const MpiSession& session, const BatchPlan& plan,
                                            const MpiRunOptions& options, JobRunner& runner) {
  std::string error;
  Require(options.IsValid(&error), "MpiRunOptions: " + error);
  if (session.rank() == 0) return Coordinate(session, plan, options, runner);
  Work(plan, options, runner);
  return std::nullopt;
}

#endif

}  // namespace frlq::batch
