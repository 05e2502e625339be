// Test double of the frlq program for batch tests: `fake_frlq_job <kind> <config.yaml>`.
//
// Reads the job config the batch generated and behaves as its `fake:` block says, so that the
// batch engine can be tested end to end (subprocesses, MPI, kill and resume) independently of
// the real subcommands:
//   output_directory: ...        (set by the batch) result directory, written atomically
//   fake:
//     value: 2.5                 result.json {"kind", "value", "nested": {"list": [v, 2v]},
//                                "spec_met": exit_code == 0}
//     exit_code: 0               0 ok, 1 spec not met (result written), 2/3 (nothing written)
//     crash: false               true: abort() (SIGABRT) before writing anything
//     sleep_s: 0                 seconds to sleep first (to kill a batch mid-run)
//     spin_s: 0                  seconds of busy CPU work first (scaling benchmark)
//     log: path                  append "<output_directory>" to this file when starting
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "core/result_directory.h"

int main(int argc, char** argv) {
  // The batch runner passes --quiet, as it does to frlq; anything else is a runner bug.
  if (argc != 4 || std::string(argv[3]) != "--quiet") {
    std::cerr << "usage: fake_frlq_job <kind> <config.yaml> --quiet\n";
    return 2;
  }
  YAML::Node config;
  try {
    config = YAML::LoadFile(argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "fake_frlq_job: cannot read " << argv[2] << ": " << e.what() << "\n";
    return 2;
  }
  const std::string output = config["output_directory"].as<std::string>("");
  if (output.empty()) {
    std::cerr << "fake_frlq_job: " << argv[2] << ": missing output_directory\n";
    return 2;
  }
  const YAML::Node fake = config["fake"];
  const double value = fake ? fake["value"].as<double>(0.0) : 0.0;
  const int exit_code = fake ? fake["exit_code"].as<int>(0) : 0;
  const bool crash = fake ? fake["crash"].as<bool>(false) : false;
  const double sleep_s = fake ? fake["sleep_s"].as<double>(0.0) : 0.0;
  const double spin_s = fake ? fake["spin_s"].as<double>(0.0) : 0.0;
  const std::string log = fake ? fake["log"].as<std::string>("") : "";
  if (!log.empty()) {
    std::ofstream(log, std::ios::app) << output << "\n";
  }
  if (sleep_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(sleep_s));
  if (spin_s > 0) {
    // CPU-bound work, so that running jobs in parallel only helps with free cores.
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(spin_s);
    volatile double sink = 0.0;
    while (std::chrono::steady_clock::now() < end) {
      for (int i = 0; i < 10000; ++i) sink = sink + 1e-9 * i;
    }
  }
  if (crash) {
    std::cerr << "fake_frlq_job: crashing on purpose\n";
    std::abort();
  }
  if (exit_code >= 2) {
    std::cerr << "fake_frlq_job: error: failing on purpose with exit code " << exit_code << "\n";
    return exit_code;
  }
  nlohmann::json result{{"kind", argv[1]},
                        {"value", value},
                        {"nested", {{"list", {value, 2 * value}}}},
                        {"spec_met", exit_code == 0}};
  frlq::ResultDirectory directory(output);
  directory.Write("result.json", result.dump(2) + "\n");
  directory.Commit();
  if (exit_code == 1) std::cerr << "fake_frlq_job: spec not met\n";
  return exit_code;
}
