#include "pipeline/nonlinear_evaluation_result.h"

#include "core/input_error.h"
#include "model/problem.h"
#include "tune/nonlinear_verification.h"
#include "tune/result_json.h"
#include "tune/tuning_problem.h"

namespace frlq {

namespace {
ControllerDiscretization Method(const EvaluationConfig& config) {
  return config.evaluation.discretization == "tustin" ? ControllerDiscretization::kTustin
                                                      : ControllerDiscretization::kZeroOrderHold;
}
}  // namespace

nlohmann::json NonlinearVerificationOfEvaluation(const EvaluationConfig& config,
                                                 const EvaluationOutcome& outcome) {
  if (!config.nonlinear.enabled) return nullptr;
  nlohmann::json models = nlohmann::json::object();
  bool all = true, failed = false;
  for (const EvaluatedModel& m : outcome.models) {
    if (m.name != "truth" && m.name != "truth_calibrated") continue;
    const Problem problem = m.name == "truth"
                                ? LoadProblem(config.problem_directory)
                                : LoadProblem(config.problem_directory, config.parameters_file);
    const EvaluationOptions options = MakeEvaluationOptions(config.evaluation, problem.spec);
    nlohmann::json designs = nlohmann::json::object();
    for (const EvaluatedDesign& d : m.designs) {
      if (d.evaluation.controller.D.size() == 0) continue;
      nlohmann::json entry;
      try {
        entry = VerifyNonlinear(config.nonlinear, problem.truth, Eigen::VectorXd(), m.plant,
                                d.evaluation.controller, problem.spec, options.signals,
                                config.evaluation.servo_rate_hz, config.evaluation.sample_time_s,
                                Method(config), config.evaluation.horizon_s);
      } catch (const InputError& error) {
        throw InputError(config.path, "nonlinear.friction_between",
                         config.nonlinear.friction_moving + ", " + config.nonlinear.friction_support,
                         std::string("coordinates of the problem's model (") + error.what() + ")");
      }
      all = all && entry.value("spec_met", false);
      failed = failed || entry.value("status", "") == "failed";
      designs[d.name] = entry;
    }
    models[m.name] = {{"designs", designs}};
  }
  return {{"status", failed ? "failed" : (all ? "spec_met" : "spec_not_met")},
          {"spec_met_on_all_models", all && !failed},
          {"anti_windup", ToString(config.nonlinear.anti_windup)},
          {"models", models}};
}

nlohmann::json EvaluationControllersJson(const EvaluationConfig& config,
                                         const EvaluationOutcome& outcome) {
  nlohmann::json list = nlohmann::json::array();
  if (outcome.models.empty()) return list;
  const EvaluatedModel& m = outcome.models.front();
  const double rate = config.evaluation.servo_rate_hz > 0.0 ? config.evaluation.servo_rate_hz
                                                            : 1.0 / config.evaluation.sample_time_s;
  for (const EvaluatedDesign& d : m.designs) {
    const StateSpace& k = d.evaluation.controller;
    if (k.D.size() == 0) continue;
    list.push_back({{"design", d.name},
                    {"model", m.name},
                    {"continuous", ToJson(k)},
                    {"sampled", ToJson(DiscretizeController(k, rate, Method(config)))}});
  }
  return list;
}

}  // namespace frlq
