// A tuning problem built once from a config, shared by the tuning benchmarks.
#pragma once

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "model/problem.h"
#include "tune/tuning_config.h"
#include "tune/tuning_problem.h"

namespace frlq::benchmarks {

struct TuningProblemFixture {
  TuningConfig config;
  std::vector<TruthModel> models;
  std::unique_ptr<TuningProblem> problem;
};

/// The config named by the environment variable FRLQ_TUNE_CONFIG, else `default_config` (a
/// path relative to the source directory, where the benchmarks are run from), with its truth
/// models and design model. Throws what the loaders throw.
inline std::unique_ptr<TuningProblemFixture> MakeTuningProblemFixture(
    const std::string& default_config) {
  auto f = std::make_unique<TuningProblemFixture>();
  const char* env = std::getenv("FRLQ_TUNE_CONFIG");
  f->config = LoadTuningConfig(env ? env : default_config);
  f->models = BuildTruthModels(f->config);
  const Problem problem = LoadProblem(f->config.problem_directory, f->config.parameters_file);
  const std::string design =
      f->config.design_model.empty() ? problem.default_design_model : f->config.design_model;
  f->problem = std::make_unique<TuningProblem>(f->config, f->models,
                                               problem.design_models.at(design), problem.spec);
  return f;
}

}  // namespace frlq::benchmarks
