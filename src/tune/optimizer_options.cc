#include "tune/optimizer_options.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace frlq {
namespace {

// Builds "<struct>.<field> = <value>: <constraint>" into *error and returns
// false.
template <typename T>
bool Invalid(std::string* error, const char* owner, const char* field, const T& value,
             const char* constraint) {
  if (error != nullptr) {
    std::ostringstream out;
    out << owner << "." << field << " = " << value << ": " << constraint;
    *error = out.str();
  }
  return false;
}

}  // namespace

std::string FormatProgressLine(const ProgressReport& report) {
  char buffer[256];
  char remaining[48] = "";
  if (std::isfinite(report.estimated_remaining_s)) {
    std::snprintf(remaining, sizeof(remaining), "  ~%.0f s left", report.estimated_remaining_s);
  }
  std::snprintf(buffer, sizeof(buffer),
                "%s start %d/%d  eval %lld (%.0f/s)  best %.6g  viol %.3g  %.1f s%s",
                report.backend.c_str(), report.start_index + 1, report.num_starts,
                static_cast<long long>(report.evaluations), report.evaluations_per_second,
                report.best_feasible_objective, report.best_violation, report.elapsed_s, remaining);
  return buffer;
}

bool OptimizerOptions::IsValid(std::string* error) const {
  const char* o = "OptimizerOptions";
  if (max_evaluations < 1)
    return Invalid(error, o, "max_evaluations", max_evaluations, "must be >= 1");
  if (!(max_time_s >= 0.0) || !std::isfinite(max_time_s))
    return Invalid(error, o, "max_time_s", max_time_s, "must be finite and >= 0 (0 = no limit)");
  if (!(x_relative_tolerance >= 0.0))
    return Invalid(error, o, "x_relative_tolerance", x_relative_tolerance, "must be >= 0");
  if (!(x_absolute_tolerance >= 0.0))
    return Invalid(error, o, "x_absolute_tolerance", x_absolute_tolerance, "must be >= 0");
  if (!(f_relative_tolerance >= 0.0))
    return Invalid(error, o, "f_relative_tolerance", f_relative_tolerance, "must be >= 0");
  if (!(f_absolute_tolerance >= 0.0))
    return Invalid(error, o, "f_absolute_tolerance", f_absolute_tolerance, "must be >= 0");
  if (std::isnan(objective_stop_value) || objective_stop_value == HUGE_VAL)
    return Invalid(error, o, "objective_stop_value", objective_stop_value,
                   "must be a number < +inf (-inf disables)");
  if (!(constraint_tolerance > 0.0 && constraint_tolerance < 1.0))
    return Invalid(error, o, "constraint_tolerance", constraint_tolerance, "must be in (0, 1)");
  if (num_starts < 1 || num_starts > 10000)
    return Invalid(error, o, "num_starts", num_starts, "must be in [1, 10000]");
  if (replacement_starts < 0 || replacement_starts > 10000)
    return Invalid(error, o, "replacement_starts", replacement_starts, "must be in [0, 10000]");
  if (!(progress_interval_s >= 0.0) || !std::isfinite(progress_interval_s))
    return Invalid(error, o, "progress_interval_s", progress_interval_s, "must be finite and >= 0");
  return true;
}

bool NLoptOptions::IsValid(std::string* error) const {
  const char* o = "NLoptOptions";
  if (global_algorithm != "ISRES" && global_algorithm != "DIRECT_L" &&
      global_algorithm != "CRS2_LM" && global_algorithm != "none")
    return Invalid(error, o, "global_algorithm", global_algorithm,
                   "must be one of: ISRES, DIRECT_L, CRS2_LM, none");
  if (local_algorithm != "COBYLA" && local_algorithm != "BOBYQA" && local_algorithm != "SBPLX" &&
      local_algorithm != "SLSQP" && local_algorithm != "MMA" && local_algorithm != "CCSAQ" &&
      local_algorithm != "none")
    return Invalid(error, o, "local_algorithm", local_algorithm,
                   "must be one of: COBYLA, BOBYQA, SBPLX, SLSQP, MMA, CCSAQ, none");
  if (global_algorithm == "none" && local_algorithm == "none")
    return Invalid(error, o, "local_algorithm", local_algorithm,
                   "must not be none when global_algorithm is none too");
  if (global_max_evaluations < 1)
    return Invalid(error, o, "global_max_evaluations", global_max_evaluations, "must be >= 1");
  if (local_max_evaluations < 1)
    return Invalid(error, o, "local_max_evaluations", local_max_evaluations, "must be >= 1");
  if (population < 0)
    return Invalid(error, o, "population", population, "must be >= 0 (0 = NLopt default)");
  if (!(local_initial_step_fraction > 0.0 && local_initial_step_fraction <= 1.0))
    return Invalid(error, o, "local_initial_step_fraction", local_initial_step_fraction,
                   "must be in (0, 1]");
  if (!(auglag_subproblem_fraction > 0.0 && auglag_subproblem_fraction <= 1.0))
    return Invalid(error, o, "auglag_subproblem_fraction", auglag_subproblem_fraction,
                   "must be in (0, 1]");
  if (polish_restarts < 0 || polish_restarts > 100)
    return Invalid(error, o, "polish_restarts", polish_restarts, "must be in [0, 100]");
  if (!(polish_tolerance > 0.0 && polish_tolerance < 1.0))
    return Invalid(error, o, "polish_tolerance", polish_tolerance, "must be in (0, 1)");
  if (constraint_block_size < 1 || constraint_block_size > 100000)
    return Invalid(error, o, "constraint_block_size", constraint_block_size,
                   "must be in [1, 100000]");
  return true;
}

bool IpoptOptions::IsValid(std::string* error) const {
  const char* o = "IpoptOptions";
  if (!(tol > 0.0 && tol < 1.0)) return Invalid(error, o, "tol", tol, "must be in (0, 1)");
  if (!(acceptable_tol >= tol && acceptable_tol < 1.0))
    return Invalid(error, o, "acceptable_tol", acceptable_tol, "must be in [tol, 1)");
  if (acceptable_iter < 0)
    return Invalid(error, o, "acceptable_iter", acceptable_iter, "must be >= 0");
  if (max_iter < 0) return Invalid(error, o, "max_iter", max_iter, "must be >= 0");
  if (mu_strategy != "monotone" && mu_strategy != "adaptive")
    return Invalid(error, o, "mu_strategy", mu_strategy, "must be one of: monotone, adaptive");
  if (derivative_test != "none" && derivative_test != "first-order")
    return Invalid(error, o, "derivative_test", derivative_test,
                   "must be one of: none, first-order");
  if (linear_solver != "mumps")
    return Invalid(error, o, "linear_solver", linear_solver,
                   "must be mumps (the only solver in Debian's coinor-libipopt)");
  if (limited_memory_max_history < 0)
    return Invalid(error, o, "limited_memory_max_history", limited_memory_max_history,
                   "must be >= 0");
  if (!(bound_relax_factor >= 0.0) || !std::isfinite(bound_relax_factor))
    return Invalid(error, o, "bound_relax_factor", bound_relax_factor, "must be finite and >= 0");
  if (print_level < 0 || print_level > 12)
    return Invalid(error, o, "print_level", print_level, "must be in [0, 12]");
  return true;
}

}  // namespace frlq
