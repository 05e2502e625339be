// The global verification of a tuning run (`verification:` / `frlq tune --verify N`, issue 10
// item 5): the generic sample-and-compare of global_verification.h on the tuning problem's design
// part, in physical units, for result.json, summary.txt and landscape.csv.
//
// What is sampled: the free design variables in the optimizer's [0, 1] coordinates (design_
// space.h), so a log-scaled variable is sampled uniformly in its logarithm; the epigraph variable
// of a multi-model run is not a design variable and is left out (TuningProblem::EvaluateDesign:
// objective = worst case over the truth models relative to the initial design, constraints = the
// spec rows the optimizer saw). Feasible = the optimizer's own test, max violation <=
// optimizer.constraint_tolerance.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tune/global_verification.h"
#include "tune/tuning_config.h"
#include "tune/tuning_problem.h"

namespace frlq {

/// Below this many feasible samples BriefReport calls the evidence weak (a verdict from one or
/// two feasible points says little about a design space; the canonical first-order problem has
/// 1 feasible point in 256, its feasible set being a thin ridge).
inline constexpr int kFewFeasibleSamples = 10;

struct TuningVerification {
  GlobalVerificationSummary summary;  ///< relative objectives (f / objective_reference)
  double objective_reference = 1.0;   ///< physical value = relative * objective_reference
  std::string objective_unit;         ///< "m", "s", ...
  std::map<std::string, double> optimizer_design;    ///< free variables, physical units
  std::map<std::string, double> best_sample_design;  ///< empty when no sample is feasible
  /// Over config.verification.landscape (absent with landscape_points 0 or < 2 free variables).
  std::optional<Landscape> landscape;
  std::vector<std::string> landscape_variables;  ///< the two names, axis a then b
  std::vector<VariableScale> landscape_scales;   ///< their search scales
  std::vector<double> landscape_a_physical;      ///< the grid of axis a in physical units
  std::vector<double> landscape_b_physical;
  double landscape_wall_time_s = 0.0;  ///< of the landscape grid's evaluations

  /// result.json's `verification` object (docs/results.md).
  nlohmann::json ToJson() const;
  /// landscape.csv: header "<a>,<b>,objective_relative,objective_value,max_constraint_violation,
  /// feasible", one row per grid point (a slowest), physical units, full precision; "" without
  /// a landscape.
  std::string LandscapeCsv() const;
  /// One line for summary.txt and the CLI, in physical units.
  std::string BriefReport() const;
};

/// Runs the verification of `optimizer_x` (the optimizer's best point, TuningProblem
/// coordinates, epigraph included when the problem has one) with config.verification and the
/// optimizer's constraint tolerance. Requires config.verification.enabled (ContractError).
TuningVerification VerifyTuning(const TuningConfig& config, TuningProblem& problem,
                                const Eigen::VectorXd& optimizer_x);

}  // namespace frlq
