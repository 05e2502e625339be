#include "tune/optimizer_summary.h"

#include <cstdio>
#include <sstream>

namespace frlq {
namespace {

std::string FormatNumber(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

std::string FormatShort(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

std::string FormatVector(const Eigen::VectorXd& x) {
  std::string text = "[";
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    if (j > 0) text += ", ";
    text += FormatShort(x[j]);
  }
  return text + "]";
}

}  // namespace

const char* ToString(TerminationType type) {
  switch (type) {
    case TerminationType::kConverged:
      return "CONVERGED";
    case TerminationType::kMaxEvaluations:
      return "MAX_EVALUATIONS";
    case TerminationType::kMaxTime:
      return "MAX_TIME";
    case TerminationType::kInfeasible:
      return "INFEASIBLE";
    case TerminationType::kCallbackError:
      return "CALLBACK_ERROR";
    case TerminationType::kNumericalFailure:
      return "NUMERICAL_FAILURE";
    case TerminationType::kInvalidProblem:
      return "INVALID_PROBLEM";
    case TerminationType::kFailure:
      return "FAILURE";
  }
  return "UNKNOWN";
}

bool OptimizationSummary::IsUsable() const {
  return feasible && (termination == TerminationType::kConverged ||
                      termination == TerminationType::kMaxEvaluations ||
                      termination == TerminationType::kMaxTime);
}

std::string OptimizationSummary::BriefReport() const {
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer), "%s %s: %s f=%s viol=%s %s evals=%lld %.3g s",
                backend.c_str(), algorithm.c_str(), ToString(termination),
                FormatShort(objective).c_str(), FormatShort(max_constraint_violation).c_str(),
                feasible ? "feasible" : "infeasible", static_cast<long long>(num_evaluations),
                wall_time_s);
  return buffer;
}

std::string OptimizationSummary::FullReport() const {
  std::ostringstream out;
  out << "Optimization summary (" << backend << ", " << algorithm << ")\n";
  out << "  problem:            " << problem_name << "\n";
  out << "  termination:        " << ToString(termination) << "\n";
  out << "  message:            " << message << "\n";
  out << "  backend status:     " << backend_status.name << " (" << backend_status.code << ")";
  if (!backend_status.message.empty()) out << ": " << backend_status.message;
  out << "\n";
  out << "  objective:          " << FormatNumber(objective) << "\n";
  out << "  max violation:      " << FormatShort(max_constraint_violation)
      << (feasible ? " (feasible)" : " (infeasible)") << "\n";
  out << "  x:                  " << FormatVector(x) << "\n";
  out << "  evaluations:        " << num_evaluations << " (objective requests "
      << num_objective_requests << ", constraint requests " << num_constraint_requests
      << ", gradient sets " << num_gradient_evaluations << ")\n";
  out << "  iterations:         " << num_iterations << "\n";
  out << "  wall time:          " << FormatShort(wall_time_s) << " s\n";
  out << "  starts:             " << starts.size();
  if (num_replacement_starts > 0) {
    out << " (" << num_replacement_starts << " in place of failed ones)";
  }
  out << " (best " << best_start << ", "
      << num_converged_starts << " converged; spread of the feasible optima: x " << start_spread
      << ", f " << start_objective_spread << ")\n";
  for (const StartResult& start : starts) {
    out << "    start " << start.start_index << " seed " << start.seed << ": "
        << ToString(start.termination) << " f=" << FormatShort(start.objective)
        << " viol=" << FormatShort(start.max_constraint_violation) << " evals=" << start.evaluations
        << " " << FormatShort(start.wall_time_s) << " s [" << start.backend_status.name << "]";
    if (!start.message.empty()) out << " " << start.message;
    out << "\n";
  }
  return out.str();
}

std::string OptimizationSummary::HistoryCsv() const {
  std::string csv =
      "evaluation,start,elapsed_s,objective,constraint_violation,"
      "best_feasible_objective\n";
  for (const HistoryEntry& entry : history) {
    csv += std::to_string(entry.evaluation) + "," + std::to_string(entry.start_index) + "," +
           FormatNumber(entry.elapsed_s) + "," + FormatNumber(entry.objective) + "," +
           FormatNumber(entry.constraint_violation) + "," +
           FormatNumber(entry.best_feasible_objective) + "\n";
  }
  return csv;
}

}  // namespace frlq
