#include "tune/nonlinear_tuning_result.h"

#include "core/input_error.h"
#include "model/problem.h"
#include "tune/nonlinear_verification.h"

namespace frlq {

nlohmann::json NonlinearVerificationOfTuning(const TuningConfig& config,
                                             const std::vector<TruthModel>& models,
                                             const std::vector<DesignEvaluation>& evaluations) {
  if (!config.nonlinear.enabled) return nullptr;
  const Problem problem = LoadProblem(config.problem_directory, config.parameters_file);
  const EvaluationOptions options = MakeEvaluationOptions(config, problem.spec);
  nlohmann::json list = nlohmann::json::array();
  bool all = true, failed = false;
  for (std::size_t i = 0; i < models.size() && i < evaluations.size(); ++i) {
    const DesignEvaluation& e = evaluations[i];
    if (e.controller.D.size() == 0) continue;
    nlohmann::json entry;
    try {
      entry = VerifyNonlinear(config.nonlinear, problem.truth, Eigen::VectorXd(), models[i].plant,
                              e.controller, problem.spec, options.signals,
                              config.evaluation.servo_rate_hz, config.evaluation.sample_time_s,
                              config.evaluation.discretization == "tustin"
                                  ? ControllerDiscretization::kTustin
                                  : ControllerDiscretization::kZeroOrderHold,
                              config.evaluation.horizon_s);
    } catch (const InputError& error) {
      throw InputError(config.path, "nonlinear.friction_between",
                       config.nonlinear.friction_moving + ", " + config.nonlinear.friction_support,
                       std::string("coordinates of the problem's model (") + error.what() + ")");
    }
    entry["model"] = models[i].label;
    all = all && entry.value("spec_met", false);
    failed = failed || entry.value("status", "") == "failed";
    list.push_back(entry);
  }
  return {{"status", failed ? "failed" : (all ? "spec_met" : "spec_not_met")},
          {"spec_met_on_all_models", all && !failed},
          {"anti_windup", ToString(config.nonlinear.anti_windup)},
          {"models", list}};
}

}  // namespace frlq
