// NLopt adapter. Why the C API rather than nlopt.hpp: the C++ wrapper catches
// exceptions thrown by callbacks itself and keeps only an error code, losing
// the message; it also throws its own exceptions (nlopt::forced_stop,
// nlopt::roundoff_limited) out of optimize(). With the C API every callback is
// a noexcept boundary written here: it catches everything, hands the message to
// the ProblemEvaluator and calls nlopt_force_stop(), and nlopt_optimize()
// returns a code that is translated below.
#include "tune/nlopt_optimizer.h"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "tune/optimizer_evaluator.h"

namespace frlq {
namespace {

using internal::BestPoint;
using internal::ProblemEvaluator;
using internal::StartOutcome;

struct CallbackData {
  ProblemEvaluator* evaluator = nullptr;
  nlopt_opt outer = nullptr;  // the optimizer whose nlopt_optimize() is running
  int block = 1;              // NLopt's constraint i = max of the problem's [i*block, (i+1)*block)
};

// Objective callback. `gradient` is non-null for the gradient-based local algorithms (SLSQP,
// MMA, CCSAQ) and filled from the evaluator (the problem's gradients or finite differences).
double ObjectiveCallback(unsigned n, const double* x, double* gradient, void* data) noexcept {
  auto* d = static_cast<CallbackData*>(data);
  try {
    const Eigen::VectorXd point = Eigen::Map<const Eigen::VectorXd>(x, n);
    d->evaluator->CountObjectiveRequest();
    const ProblemEvaluation* evaluation = d->evaluator->Evaluate(point);
    if (evaluation == nullptr) {
      nlopt_force_stop(d->outer);
      return HUGE_VAL;
    }
    const double objective = evaluation->objective;  // copy: Gradients() may re-evaluate
    if (gradient != nullptr) {
      const internal::GradientEvaluation* gradients = d->evaluator->Gradients(point);
      if (gradients == nullptr) {
        nlopt_force_stop(d->outer);
        return HUGE_VAL;
      }
      Eigen::Map<Eigen::VectorXd>(gradient, n) = gradients->objective_gradient;
    }
    return std::isfinite(objective) ? objective : HUGE_VAL;
  } catch (...) {
    d->evaluator->RequestStop(internal::StopReason::kCallbackError,
                              "exception in the NLopt objective callback");
    nlopt_force_stop(d->outer);
    return HUGE_VAL;
  }
}

// All m inequality constraints at once (nlopt_add_inequality_mconstraint).
void ConstraintCallback(unsigned m, double* result, unsigned n, const double* x, double* gradient,
                        void* data) noexcept {
  auto* d = static_cast<CallbackData*>(data);
  try {
    const Eigen::VectorXd point = Eigen::Map<const Eigen::VectorXd>(x, n);
    d->evaluator->CountConstraintRequest();
    const ProblemEvaluation* evaluation = d->evaluator->Evaluate(point);
    if (evaluation == nullptr) {
      std::fill(result, result + m, HUGE_VAL);
      nlopt_force_stop(d->outer);
      return;
    }
    // Each of NLopt's m constraints is the largest of a block of the problem's (block 1: the
    // constraint itself); argmax[i] is the problem's row that gave it.
    const Eigen::Index full = evaluation->constraints.size();
    std::vector<Eigen::Index> argmax(m);
    for (unsigned i = 0; i < m; ++i) {
      const Eigen::Index first = static_cast<Eigen::Index>(i) * d->block;
      const Eigen::Index last = std::min<Eigen::Index>(first + d->block, full);
      double largest = -HUGE_VAL;
      argmax[i] = first;
      for (Eigen::Index k = first; k < last; ++k) {
        const double value = evaluation->constraints[k];
        if (!std::isfinite(value)) {
          largest = HUGE_VAL;
          argmax[i] = k;
          break;
        }
        if (value > largest) largest = value, argmax[i] = k;
      }
      result[i] = largest;
    }
    if (gradient != nullptr) {
      const internal::GradientEvaluation* gradients = d->evaluator->Gradients(point);
      if (gradients == nullptr) {
        nlopt_force_stop(d->outer);
        return;
      }
      // NLopt wants gradient[i*n + j] = d c_i / d x_j (row-major); a block's maximum has the
      // gradient of its largest row (a subgradient where rows tie).
      for (unsigned i = 0; i < m; ++i) {
        Eigen::Map<Eigen::RowVectorXd>(gradient + static_cast<std::size_t>(i) * n, n) =
            gradients->constraint_jacobian.row(argmax[i]);
      }
    }
  } catch (...) {
    std::fill(result, result + m, HUGE_VAL);
    d->evaluator->RequestStop(internal::StopReason::kCallbackError,
                              "exception in the NLopt constraint callback");
    nlopt_force_stop(d->outer);
  }
}

struct OptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};
using OptPtr = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

nlopt_algorithm GlobalAlgorithm(const std::string& name) {
  if (name == "ISRES") return NLOPT_GN_ISRES;
  if (name == "DIRECT_L") return NLOPT_GN_DIRECT_L;
  return NLOPT_GN_CRS2_LM;
}

nlopt_algorithm LocalAlgorithm(const std::string& name) {
  if (name == "COBYLA") return NLOPT_LN_COBYLA;
  if (name == "BOBYQA") return NLOPT_LN_BOBYQA;
  if (name == "SLSQP") return NLOPT_LD_SLSQP;
  if (name == "MMA") return NLOPT_LD_MMA;
  if (name == "CCSAQ") return NLOPT_LD_CCSAQ;
  return NLOPT_LN_SBPLX;
}

// NLopt's LD algorithms: they ask the callbacks for gradients (the problem's, or finite
// differences through ProblemEvaluator::Gradients).
bool UsesGradients(const std::string& name) {
  return name == "SLSQP" || name == "MMA" || name == "CCSAQ";
}

// The algorithms that take the inequality constraints themselves; the others are wrapped in
// AUGLAG when the problem has constraints.
bool HandlesConstraints(const std::string& name) {
  return name == "ISRES" || name == "COBYLA" || name == "SLSQP" || name == "MMA" ||
         name == "CCSAQ";
}

bool HandlesConstraints(nlopt_algorithm algorithm) {
  return algorithm == NLOPT_GN_ISRES || algorithm == NLOPT_LN_COBYLA ||
         algorithm == NLOPT_LD_SLSQP || algorithm == NLOPT_LD_MMA || algorithm == NLOPT_LD_CCSAQ;
}

std::string StageName(const std::string& algorithm, int num_constraints) {
  if (num_constraints > 0 && !HandlesConstraints(algorithm)) return "AUGLAG(" + algorithm + ")";
  return algorithm;
}

TerminationType Translate(nlopt_result result) {
  switch (result) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
      return TerminationType::kConverged;
    case NLOPT_MAXEVAL_REACHED:
      return TerminationType::kMaxEvaluations;
    case NLOPT_MAXTIME_REACHED:
      return TerminationType::kMaxTime;
    case NLOPT_ROUNDOFF_LIMITED:
      return TerminationType::kNumericalFailure;
    case NLOPT_INVALID_ARGS:
      return TerminationType::kInvalidProblem;
    case NLOPT_FORCED_STOP:  // the evaluator knows why; RunMultiStart uses its
                             // stop reason
    case NLOPT_OUT_OF_MEMORY:
    case NLOPT_FAILURE:
    default:
      return TerminationType::kFailure;
  }
}

struct StageResult {
  nlopt_result result = NLOPT_FAILURE;
  std::string error_message;
};

class NLoptStartRunner {
 public:
  NLoptStartRunner(const OptimizerOptions& options, const NLoptOptions& nlopt_options)
      : options_(options), nlopt_options_(nlopt_options) {}

  StartOutcome Run(const Eigen::VectorXd& start_point, std::uint64_t seed,
                   ProblemEvaluator& evaluator) {
    // ISRES and CRS2 draw from NLopt's global generator; seeding it per start
    // makes every start (and so the run) reproducible whatever ran before.
    nlopt_srand(static_cast<unsigned long>(seed));
    Eigen::VectorXd x = start_point;
    StageResult last;
    std::string stage_name;
    if (nlopt_options_.global_algorithm != "none") {
      stage_name = StageName(nlopt_options_.global_algorithm, evaluator.num_constraints());
      last = RunStage(GlobalAlgorithm(nlopt_options_.global_algorithm),
                      nlopt_options_.global_max_evaluations, /*is_global=*/true, x, evaluator);
      if (evaluator.StopRequested() || last.result < 0) return Outcome(last, stage_name);
      if (!evaluator.start_best().empty()) x = evaluator.start_best().x;
    }
    if (nlopt_options_.local_algorithm != "none") {
      stage_name = StageName(nlopt_options_.local_algorithm, evaluator.num_constraints());
      last = RunStage(LocalAlgorithm(nlopt_options_.local_algorithm),
                      nlopt_options_.local_max_evaluations, /*is_global=*/false, x, evaluator);
      // A stop value reached is the target met: nothing for a restart to confirm.
      if (Translate(last.result) == TerminationType::kConverged && !evaluator.StopRequested() &&
          last.result != NLOPT_STOPVAL_REACHED) {
        return Polish(stage_name, last, evaluator);
      }
    }
    return Outcome(last, stage_name);
  }

 private:
  // The derivative-free local algorithms stop on their own x/f tests when a step of their
  // linear (COBYLA) or quadratic models stops paying, which on a curved active constraint
  // happens far from the optimum (on the canonical FRLQ problem COBYLA ended 28 % above it on
  // FTOL_REACHED). A fresh local run from the best point rebuilds the model with a full-size
  // initial step; the start counts as converged only when such a restart confirms the point
  // (improves the best objective by less than polish_tolerance, relative).
  StartOutcome Polish(const std::string& stage_name, StageResult last,
                      ProblemEvaluator& evaluator) {
    int restarts = 0;
    bool confirmed = nlopt_options_.polish_restarts == 0;
    while (!confirmed && restarts < nlopt_options_.polish_restarts) {
      const BestPoint before = evaluator.start_best();
      if (before.empty()) break;
      Eigen::VectorXd x = before.x;
      last = RunStage(LocalAlgorithm(nlopt_options_.local_algorithm),
                      nlopt_options_.local_max_evaluations, /*is_global=*/false, x, evaluator);
      ++restarts;
      if (evaluator.StopRequested() || Translate(last.result) != TerminationType::kConverged) {
        break;
      }
      const BestPoint& after = evaluator.start_best();
      const bool same_status = before.feasible == after.feasible;
      const double reference = before.feasible ? before.objective : before.violation;
      const double now = after.feasible ? after.objective : after.violation;
      // Relative to max(|f|, 1): an objective converging to 0 (a least-squares fit) is
      // confirmed by a tiny absolute change, not by ever-larger relative ones.
      confirmed = same_status && reference - now <= nlopt_options_.polish_tolerance *
                                                        std::max(std::abs(reference), 1.0);
    }
    StartOutcome outcome = Outcome(last, stage_name);
    outcome.message += "; " + std::to_string(restarts) + " polishing restart" +
                       (restarts == 1 ? "" : "s");
    if (!confirmed && outcome.termination == TerminationType::kConverged) {
      // Every restart still improved the point: not a verified optimum.
      outcome.termination = TerminationType::kMaxEvaluations;
      outcome.message += ", each still improving by more than polish_tolerance = " +
                         FormatNumber(nlopt_options_.polish_tolerance) +
                         " (polish_restarts used up)";
    } else if (confirmed && restarts > 0) {
      outcome.message += ", the last confirmed the point";
    }
    return outcome;
  }

  static std::string FormatNumber(double value) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.3g", value);
    return buffer;
  }

  static StartOutcome Outcome(const StageResult& stage, const std::string& stage_name) {
    StartOutcome outcome;
    outcome.termination = Translate(stage.result);
    outcome.backend_status.code = static_cast<int>(stage.result);
    outcome.backend_status.name = std::string("NLOPT_") + nlopt_result_to_string(stage.result);
    outcome.backend_status.message = stage.error_message;
    outcome.message = stage_name + " returned " + outcome.backend_status.name;
    if (!stage.error_message.empty()) outcome.message += ": " + stage.error_message;
    return outcome;
  }

  // One nlopt_optimize() from x (updated in place to NLopt's returned point).
  StageResult RunStage(nlopt_algorithm algorithm, int stage_budget, bool is_global,
                       Eigen::VectorXd& x, ProblemEvaluator& evaluator) {
    const unsigned n = static_cast<unsigned>(evaluator.num_variables());
    // NLopt's constraints: blocks of the problem's (NLoptOptions::constraint_block_size).
    const int block = nlopt_options_.constraint_block_size;
    const unsigned m = static_cast<unsigned>((evaluator.num_constraints() + block - 1) / block);
    const int budget =
        static_cast<int>(std::min<std::int64_t>(stage_budget, evaluator.remaining_evaluations()));
    const bool wrap = m > 0 && !HandlesConstraints(algorithm);

    OptPtr inner(nlopt_create(algorithm, n));
    OptPtr outer(wrap ? nlopt_create(NLOPT_AUGLAG, n) : nullptr);
    nlopt_opt main = wrap ? outer.get() : inner.get();
    CallbackData data{&evaluator, main, block};

    nlopt_set_lower_bounds(main, evaluator.lower().data());
    nlopt_set_upper_bounds(main, evaluator.upper().data());
    nlopt_set_min_objective(main, ObjectiveCallback, &data);
    if (m > 0) {
      const std::vector<double> tolerances(m, options_.constraint_tolerance);
      nlopt_add_inequality_mconstraint(main, m, ConstraintCallback, &data, tolerances.data());
    }
    nlopt_set_maxeval(main, std::max(1, budget));
    if (std::isfinite(options_.objective_stop_value)) {
      nlopt_set_stopval(main, options_.objective_stop_value);
    }
    if (options_.max_time_s > 0.0) nlopt_set_maxtime(main, evaluator.remaining_time_s());

    // The algorithm proper (the AUGLAG subproblem solver when wrapped).
    nlopt_opt algo = inner.get();
    if (nlopt_options_.population > 0 &&
        (algorithm == NLOPT_GN_ISRES || algorithm == NLOPT_GN_CRS2_LM)) {
      nlopt_set_population(algo, static_cast<unsigned>(nlopt_options_.population));
    }
    if (!is_global) {
      // Global stages run to their budget: their f/x tolerance tests would stop
      // them on a stagnant generation long before the basin is found.
      for (nlopt_opt o : {main, algo}) {
        nlopt_set_xtol_rel(o, options_.x_relative_tolerance);
        nlopt_set_xtol_abs1(o, options_.x_absolute_tolerance);
        nlopt_set_ftol_rel(o, options_.f_relative_tolerance);
        nlopt_set_ftol_abs(o, options_.f_absolute_tolerance);
      }
      std::vector<double> step(n);
      for (unsigned j = 0; j < n; ++j) {
        const double range = evaluator.upper()[j] - evaluator.lower()[j];
        step[j] = nlopt_options_.local_initial_step_fraction *
                  (std::isfinite(range) && range > 0.0 ? range : std::max(1.0, std::abs(x[j])));
      }
      nlopt_set_initial_step(algo, step.data());
    }
    if (wrap) {
      nlopt_set_maxeval(
          algo, std::max(1, static_cast<int>(
                                std::ceil(nlopt_options_.auglag_subproblem_fraction * budget))));
      nlopt_set_local_optimizer(main, algo);
    }

    StageResult stage;
    if (budget < 1) {
      evaluator.RequestStop(internal::StopReason::kMaxEvaluations,
                            "evaluation budget max_evaluations = " +
                                std::to_string(options_.max_evaluations) + " used up");
      stage.result = NLOPT_MAXEVAL_REACHED;
      return stage;
    }
    double objective = 0.0;
    stage.result = nlopt_optimize(main, x.data(), &objective);
    if (stage.result < 0) {
      const char* message = nlopt_get_errmsg(main);
      if (message != nullptr) stage.error_message = message;
    }
    return stage;
  }

  const OptimizerOptions& options_;
  const NLoptOptions& nlopt_options_;
};

}  // namespace

NLoptOptimizer::NLoptOptimizer(const OptimizerOptions& options, const NLoptOptions& nlopt_options)
    : options_(options), nlopt_options_(nlopt_options) {
  std::string error;
  Require(options_.IsValid(&error), "NLoptOptimizer: " + error);
  Require(nlopt_options_.IsValid(&error), "NLoptOptimizer: " + error);
}

OptimizationSummary NLoptOptimizer::Minimize(OptimizationProblem& problem) {
  int m = 0;
  try {
    m = problem.num_constraints();
  } catch (...) {
  }
  std::string algorithm;
  if (nlopt_options_.global_algorithm != "none") {
    algorithm = StageName(nlopt_options_.global_algorithm, m);
  }
  if (nlopt_options_.local_algorithm != "none") {
    if (!algorithm.empty()) algorithm += "+";
    algorithm += StageName(nlopt_options_.local_algorithm, m);
    if (UsesGradients(nlopt_options_.local_algorithm)) {
      bool exact = false;
      try {
        exact = problem.HasGradients();
      } catch (...) {
      }
      algorithm += exact ? "(exact gradients)" : "(finite-difference gradients)";
    }
  }
  NLoptStartRunner runner(options_, nlopt_options_);
  return internal::RunMultiStart(
      problem, options_, backend(), algorithm,
      /*require_finite_bounds=*/nlopt_options_.global_algorithm != "none",
      [&runner](const Eigen::VectorXd& start, std::uint64_t seed, ProblemEvaluator& evaluator) {
        return runner.Run(start, seed, evaluator);
      });
}

}  // namespace frlq
