// The options of MPI batches that need no MPI run: the rule for how many jobs rank 0 runs itself
// (a coordinate-only rank 0 from kCoordinateOnlyFromRanks ranks on) and option validation. The
// distributed runs themselves are tested end to end under mpirun (batch_cli_test.sh mpi).
#include "batch/mpi_batch.h"

#include <gtest/gtest.h>

namespace frlq::batch {
namespace {

TEST(CoordinatorJobs, RankZeroRunsJobsBelowTheThresholdAndOnlyCoordinatesFromIt) {
  MpiRunOptions options;
  for (int parallel : {1, 3}) {
    options.parallel_jobs_per_rank = parallel;
    for (int ranks = 2; ranks < kCoordinateOnlyFromRanks; ++ranks) {
      EXPECT_EQ(CoordinatorJobs(options, ranks), parallel) << ranks << " ranks";
    }
    for (int ranks : {kCoordinateOnlyFromRanks, kCoordinateOnlyFromRanks + 1, 1000}) {
      EXPECT_EQ(CoordinatorJobs(options, ranks), 0) << ranks << " ranks";
    }
  }
}

TEST(CoordinatorJobs, AnExplicitCountWinsExceptThatASingleRankRunsJobs) {
  MpiRunOptions options;
  options.parallel_jobs_per_rank = 2;
  options.coordinator_jobs = 0;
  EXPECT_EQ(CoordinatorJobs(options, 2), 0);
  EXPECT_EQ(CoordinatorJobs(options, 1), 1);  // nobody else would run the jobs
  options.coordinator_jobs = 3;
  EXPECT_EQ(CoordinatorJobs(options, 500), 3);
  EXPECT_EQ(CoordinatorJobs(options, 1), 3);
  options.coordinator_jobs = -1;
  EXPECT_EQ(CoordinatorJobs(options, 1), 2);
}

TEST(MpiRunOptions, CoordinatorJobsBelowMinusOneIsInvalid) {
  MpiRunOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.coordinator_jobs = -2;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("coordinator_jobs = -2"), std::string::npos) << error;
  options.coordinator_jobs = 0;
  options.poll_interval_s = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
}

}  // namespace
}  // namespace frlq::batch
