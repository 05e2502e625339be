// Ipopt adapter. The TNLP below is the boundary between Ipopt and user code:
// every method is wrapped in try/catch, because an exception escaping into
// Ipopt would be caught there as a "NonIpopt_Exception_Thrown" at best and lose
// its message. Failures are reported by returning false; since Ipopt treats a
// false eval_f/eval_g at a trial point as an evaluation error and merely cuts
// the step back, intermediate_callback() returns false as soon as the evaluator
// has a stop request (callback error, evaluation budget, wall-clock limit),
// which stops Ipopt with User_Requested_Stop; RunMultiStart then reports the
// evaluator's reason.
#include "tune/ipopt_optimizer.h"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <cmath>
#include <string>

#include "core/input_error.h"
#include "tune/optimizer_evaluator.h"

namespace frlq {
namespace {

using internal::ProblemEvaluator;
using internal::StartOutcome;

// Ipopt treats bounds beyond +-1e19 (nlp_lower/upper_bound_inf) as absent.
constexpr double kIpoptInfinity = 2e19;

const char* ApplicationStatusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "Unknown_Status";
}

const char* SolverReturnName(Ipopt::SolverReturn status) {
  switch (status) {
    case Ipopt::SUCCESS:
      return "SUCCESS";
    case Ipopt::MAXITER_EXCEEDED:
      return "MAXITER_EXCEEDED";
    case Ipopt::CPUTIME_EXCEEDED:
      return "CPUTIME_EXCEEDED";
    case Ipopt::STOP_AT_TINY_STEP:
      return "STOP_AT_TINY_STEP";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return "STOP_AT_ACCEPTABLE_POINT";
    case Ipopt::LOCAL_INFEASIBILITY:
      return "LOCAL_INFEASIBILITY";
    case Ipopt::USER_REQUESTED_STOP:
      return "USER_REQUESTED_STOP";
    case Ipopt::FEASIBLE_POINT_FOUND:
      return "FEASIBLE_POINT_FOUND";
    case Ipopt::DIVERGING_ITERATES:
      return "DIVERGING_ITERATES";
    case Ipopt::RESTORATION_FAILURE:
      return "RESTORATION_FAILURE";
    case Ipopt::ERROR_IN_STEP_COMPUTATION:
      return "ERROR_IN_STEP_COMPUTATION";
    case Ipopt::INVALID_NUMBER_DETECTED:
      return "INVALID_NUMBER_DETECTED";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM:
      return "TOO_FEW_DEGREES_OF_FREEDOM";
    case Ipopt::INVALID_OPTION:
      return "INVALID_OPTION";
    case Ipopt::OUT_OF_MEMORY:
      return "OUT_OF_MEMORY";
    case Ipopt::INTERNAL_ERROR:
      return "INTERNAL_ERROR";
    case Ipopt::UNASSIGNED:
      return "UNASSIGNED";
  }
  return "UNKNOWN";
}

TerminationType Translate(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Feasible_Point_Found:
      return TerminationType::kConverged;
    case Ipopt::Infeasible_Problem_Detected:
      return TerminationType::kInfeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return TerminationType::kMaxEvaluations;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return TerminationType::kMaxTime;
    // A tiny search direction usually means the (finite-difference) gradient
    // cannot resolve further progress; the point may be fine but convergence was
    // not shown, so not kConverged.
    case Ipopt::Search_Direction_Becomes_Too_Small:
    case Ipopt::Diverging_Iterates:
    case Ipopt::Restoration_Failed:
    case Ipopt::Error_In_Step_Computation:
    case Ipopt::Invalid_Number_Detected:
      return TerminationType::kNumericalFailure;
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
    case Ipopt::Invalid_Problem_Definition:
      return TerminationType::kInvalidProblem;
    case Ipopt::User_Requested_Stop:  // the evaluator knows why; RunMultiStart
                                      // uses its reason
    default:
      return TerminationType::kFailure;
  }
}

class AdapterNlp : public Ipopt::TNLP {
 public:
  AdapterNlp(ProblemEvaluator& evaluator, const Eigen::VectorXd& start_point)
      : evaluator_(evaluator), start_point_(start_point) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = evaluator_.num_variables();
    m = evaluator_.num_constraints();
    nnz_jac_g = n * m;  // dense Jacobian
    nnz_h_lag = 0;      // limited-memory Hessian: eval_h is never called
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    for (Ipopt::Index j = 0; j < n; ++j) {
      x_l[j] = std::isfinite(evaluator_.lower()[j]) ? evaluator_.lower()[j] : -kIpoptInfinity;
      x_u[j] = std::isfinite(evaluator_.upper()[j]) ? evaluator_.upper()[j] : kIpoptInfinity;
    }
    for (Ipopt::Index i = 0; i < m; ++i) {
      g_l[i] = -kIpoptInfinity;
      g_u[i] = 0.0;
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* /*z_L*/, Ipopt::Number* /*z_U*/, Ipopt::Index /*m*/,
                          bool init_lambda, Ipopt::Number* /*lambda*/) override {
    if (init_z || init_lambda) return false;  // warm starts are not used
    if (init_x) Eigen::Map<Eigen::VectorXd>(x, n) = start_point_;
    return true;
  }

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool /*new_x*/,
              Ipopt::Number& obj_value) override {
    try {
      evaluator_.CountObjectiveRequest();
      const ProblemEvaluation* evaluation = evaluator_.Evaluate(Point(n, x));
      if (evaluation == nullptr || !std::isfinite(evaluation->objective)) return false;
      obj_value = evaluation->objective;
      return true;
    } catch (...) {
      return Fail("eval_f");
    }
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool /*new_x*/,
                   Ipopt::Number* grad_f) override {
    try {
      const internal::GradientEvaluation* gradients = evaluator_.Gradients(Point(n, x));
      if (gradients == nullptr || !gradients->objective_gradient.allFinite()) return false;
      Eigen::Map<Eigen::VectorXd>(grad_f, n) = gradients->objective_gradient;
      return true;
    } catch (...) {
      return Fail("eval_grad_f");
    }
  }

  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool /*new_x*/, Ipopt::Index m,
              Ipopt::Number* g) override {
    try {
      evaluator_.CountConstraintRequest();
      const ProblemEvaluation* evaluation = evaluator_.Evaluate(Point(n, x));
      if (evaluation == nullptr || !evaluation->constraints.allFinite()) return false;
      Eigen::Map<Eigen::VectorXd>(g, m) = evaluation->constraints;
      return true;
    } catch (...) {
      return Fail("eval_g");
    }
  }

  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool /*new_x*/, Ipopt::Index m,
                  Ipopt::Index /*nele_jac*/, Ipopt::Index* iRow, Ipopt::Index* jCol,
                  Ipopt::Number* values) override {
    try {
      if (values == nullptr) {
        // Structure: dense, row-major (entry i*n + j is d g_i / d x_j).
        for (Ipopt::Index i = 0; i < m; ++i) {
          for (Ipopt::Index j = 0; j < n; ++j) {
            iRow[i * n + j] = i;
            jCol[i * n + j] = j;
          }
        }
        return true;
      }
      const internal::GradientEvaluation* gradients = evaluator_.Gradients(Point(n, x));
      if (gradients == nullptr || !gradients->constraint_jacobian.allFinite()) return false;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          values, m, n) = gradients->constraint_jacobian;
      return true;
    } catch (...) {
      return Fail("eval_jac_g");
    }
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index /*n*/, const Ipopt::Number* /*x*/,
                         const Ipopt::Number* /*z_L*/, const Ipopt::Number* /*z_U*/,
                         Ipopt::Index /*m*/, const Ipopt::Number* /*g*/,
                         const Ipopt::Number* /*lambda*/, Ipopt::Number /*obj_value*/,
                         const Ipopt::IpoptData* /*ip_data*/,
                         Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    // The final iterate was evaluated by eval_f/eval_g, so the evaluator
    // already holds it.
    solver_return_ = status;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode /*mode*/, Ipopt::Index iter,
                             Ipopt::Number /*obj_value*/, Ipopt::Number /*inf_pr*/,
                             Ipopt::Number /*inf_du*/, Ipopt::Number /*mu*/,
                             Ipopt::Number /*d_norm*/, Ipopt::Number /*regularization_size*/,
                             Ipopt::Number /*alpha_du*/, Ipopt::Number /*alpha_pr*/,
                             Ipopt::Index /*ls_trials*/, const Ipopt::IpoptData* /*ip_data*/,
                             Ipopt::IpoptCalculatedQuantities* /*ip_cq*/) override {
    try {
      evaluator_.SetIterations(iter);
      return !evaluator_.StopRequested();
    } catch (...) {
      return Fail("intermediate_callback");
    }
  }

  Ipopt::SolverReturn solver_return() const { return solver_return_; }

 private:
  static Eigen::VectorXd Point(Ipopt::Index n, const Ipopt::Number* x) {
    return Eigen::Map<const Eigen::VectorXd>(x, n);
  }
  bool Fail(const char* where) {
    evaluator_.RequestStop(internal::StopReason::kCallbackError,
                           std::string("exception in the Ipopt ") + where + " callback");
    return false;
  }

  ProblemEvaluator& evaluator_;
  Eigen::VectorXd start_point_;
  Ipopt::SolverReturn solver_return_ = Ipopt::UNASSIGNED;
};

}  // namespace

IpoptOptimizer::IpoptOptimizer(const OptimizerOptions& options, const IpoptOptions& ipopt_options)
    : options_(options), ipopt_options_(ipopt_options) {
  std::string error;
  Require(options_.IsValid(&error), "IpoptOptimizer: " + error);
  Require(ipopt_options_.IsValid(&error), "IpoptOptimizer: " + error);
}

OptimizationSummary IpoptOptimizer::Minimize(OptimizationProblem& problem) {
  const std::string algorithm = "ipopt(limited-memory," + ipopt_options_.linear_solver + "," +
                                (problem.HasGradients() ? "exact" : "finite-difference") +
                                " gradients)";
  const auto run_start = [this](const Eigen::VectorXd& start_point, std::uint64_t /*seed*/,
                                ProblemEvaluator& evaluator) {
    StartOutcome outcome;
    // No console journal unless printing was asked for: with print_level 0
    // Ipopt 3.11 still prints its banner otherwise (suppressed by "sb").
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(
        /*create_console_out=*/ipopt_options_.print_level > 0);
    Ipopt::OptionsList& list = *app->Options();
    bool ok = true;
    ok &= list.SetStringValue("sb", "yes");
    ok &= list.SetIntegerValue("print_level", ipopt_options_.print_level);
    ok &= list.SetStringValue("hessian_approximation", "limited-memory");
    ok &= list.SetIntegerValue("limited_memory_max_history",
                               ipopt_options_.limited_memory_max_history);
    ok &= list.SetNumericValue("tol", ipopt_options_.tol);
    ok &= list.SetNumericValue("acceptable_tol", ipopt_options_.acceptable_tol);
    ok &= list.SetIntegerValue("acceptable_iter", ipopt_options_.acceptable_iter);
    ok &= list.SetIntegerValue("max_iter", ipopt_options_.max_iter);
    ok &= list.SetStringValue("mu_strategy", ipopt_options_.mu_strategy);
    ok &= list.SetStringValue("derivative_test", ipopt_options_.derivative_test);
    ok &= list.SetStringValue("linear_solver", ipopt_options_.linear_solver);
    ok &= list.SetNumericValue("bound_relax_factor", ipopt_options_.bound_relax_factor);
    ok &= list.SetNumericValue("constr_viol_tol", options_.constraint_tolerance);
    ok &= list.SetNumericValue("acceptable_constr_viol_tol", options_.constraint_tolerance);
    if (options_.max_time_s > 0.0) {
      ok &= list.SetNumericValue("max_cpu_time", std::max(1e-3, evaluator.remaining_time_s()));
    }
    // "" = do not read an ipopt.opt file from the working directory.
    Ipopt::ApplicationReturnStatus status = app->Initialize("");
    if (!ok || status != Ipopt::Solve_Succeeded) {
      outcome.termination = TerminationType::kFailure;
      outcome.backend_status.code = static_cast<int>(status);
      outcome.backend_status.name = ApplicationStatusName(status);
      outcome.message = "Ipopt rejected an option or failed to initialize";
      return outcome;
    }
    Ipopt::SmartPtr<AdapterNlp> nlp = new AdapterNlp(evaluator, start_point);
    status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(nlp)));
    outcome.termination = Translate(status);
    outcome.backend_status.code = static_cast<int>(status);
    outcome.backend_status.name = ApplicationStatusName(status);
    outcome.backend_status.message =
        std::string("SolverReturn ") + SolverReturnName(nlp->solver_return());
    outcome.message = std::string("Ipopt returned ") + ApplicationStatusName(status);
    return outcome;
  };
  return internal::RunMultiStart(problem, options_, backend(), algorithm,
                                 /*require_finite_bounds=*/false, run_start);
}

}  // namespace frlq
