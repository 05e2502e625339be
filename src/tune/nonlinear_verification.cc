// Nonlinear verification (see the header). The verdict uses the spec's step items only
// (settling into the band by the settling time, overshoot, steady-state error): the command
// limit holds by construction (the command is saturated), and the margins are linear notions.
#include "tune/nonlinear_verification.h"

#include <cmath>

#include "control/design_evaluation_json.h"
#include "core/input_error.h"
#include "linear/step_metrics.h"

namespace frlq {

NonlinearVerificationSettings LoadNonlinearVerificationSettings(const YamlView& node) {
  NonlinearVerificationSettings s;
  s.enabled = true;
  if (!node.IsMap()) node.Fail("a mapping of nonlinear-verification settings");
  node.CheckKeys({"command_limit", "coulomb_friction_n", "friction_between",
                  "friction_smoothing_m_s", "counts_per_metre", "velocity", "anti_windup",
                  "substeps"});
  if (auto v = node.Optional("command_limit")) {
    if (!(v->node().IsScalar() && v->AsString() == "spec")) s.command_limit = v->AsPositiveDouble();
  }
  s.coulomb_friction_n = node.Optional("coulomb_friction_n")
                             ? node.Required("coulomb_friction_n").AsNonNegativeDouble()
                             : 0.0;
  if (auto v = node.Optional("friction_between")) {
    const std::vector<YamlView> names = v->Elements();
    if (names.size() != 2) v->Fail("two coordinate names [moving, support]");
    s.friction_moving = names[0].AsString();
    s.friction_support = names[1].AsString();
  } else if (s.coulomb_friction_n > 0.0) {
    node.Required("friction_between");
  }
  s.friction_smoothing_m_s = node.GetPositiveDouble("friction_smoothing_m_s", s.friction_smoothing_m_s);
  if (auto v = node.Optional("counts_per_metre")) {
    if (!(v->node().IsScalar() && v->AsString() == "spec")) s.counts_per_metre = v->AsNonNegativeDouble();
  }
  if (auto v = node.Optional("velocity")) {
    s.velocity = v->AsChoice({"plant_output", "encoder_difference"}) == "plant_output"
                     ? VelocityMeasurement::kPlantOutput
                     : VelocityMeasurement::kEncoderDifference;
  }
  if (auto v = node.Optional("anti_windup")) {
    s.anti_windup = *ParseAntiWindup(v->AsChoice({"none", "clamping", "back_calculation"}));
  }
  if (auto v = node.Optional("substeps")) {
    s.substeps = v->AsInt();
    if (s.substeps < 1 || s.substeps > 1000) v->Fail("an integer in [1, 1000]");
  }
  return s;
}

namespace {

struct Verdict {
  StepMetrics metrics;
  bool settled = false, overshoot_ok = false, steady_state_ok = false;
  bool met() const { return settled && overshoot_ok && steady_state_ok; }
};

Verdict Judge(const NonlinearSimulationResult& r, const Spec& spec) {
  Verdict v;
  StepMetricsOptions mo;
  mo.absolute_band = spec.settling_band_m;
  v.metrics = ComputeStepMetrics(r.time_s, r.position_m, spec.travel_m, r.command, mo);
  v.settled = v.metrics.settling_time_absolute_s.has_value() &&
              *v.metrics.settling_time_absolute_s <= spec.settling_time_s;
  v.overshoot_ok = v.metrics.overshoot_fraction <= spec.overshoot_fraction_max;
  v.steady_state_ok = v.metrics.steady_state_error <= spec.steady_state_error_max_m;
  return v;
}

}  // namespace

nlohmann::json VerifyNonlinear(const NonlinearVerificationSettings& settings,
                               const MechanicalNetwork& network, const Eigen::VectorXd& parameters,
                               const StateSpace& plant, const StateSpace& continuous_controller,
                               const Spec& spec, const FeedbackSignals& signals,
                               double servo_rate_hz, double sample_time_s,
                               ControllerDiscretization discretization, double horizon_s) {
  NonlinearSimulationOptions o;
  o.command_limit = settings.command_limit ? *settings.command_limit
                    : spec.command_limit_v ? *spec.command_limit_v
                                           : std::numeric_limits<double>::infinity();
  const double counts = settings.counts_per_metre ? *settings.counts_per_metre : spec.counts_per_metre;
  o.counts_per_metre = std::isfinite(counts) ? counts : 0.0;
  o.velocity = settings.velocity;
  o.substeps = settings.substeps;
  o.horizon_s = horizon_s;
  o.anti_windup = settings.anti_windup;
  nlohmann::json out{{"settings",
                      {{"command_limit", JsonNumber(o.command_limit)},
                       {"coulomb_friction_n", settings.coulomb_friction_n},
                       {"friction_between", {settings.friction_moving, settings.friction_support}},
                       {"friction_smoothing_m_s", settings.friction_smoothing_m_s},
                       {"counts_per_metre", o.counts_per_metre},
                       {"velocity", settings.velocity == VelocityMeasurement::kPlantOutput ? "plant_output" : "encoder_difference"},
                       {"anti_windup", ToString(settings.anti_windup)},
                       {"substeps", settings.substeps}}}};
  try {
    if (settings.coulomb_friction_n > 0.0) {
      o.friction = MakeBearingFriction(network, parameters, settings.friction_moving,
                                       settings.friction_support, settings.coulomb_friction_n,
                                       settings.friction_smoothing_m_s);
    }
    const double rate = servo_rate_hz > 0.0 ? servo_rate_hz : 1.0 / sample_time_s;
    const StateSpace controller = DiscretizeController(continuous_controller, rate, discretization);
    const Eigen::VectorXd L = controller.num_states()
                                  ? BackCalculationGain(continuous_controller, rate, discretization)
                                  : Eigen::VectorXd();
    nlohmann::json comparison = nlohmann::json::object();
    for (AntiWindup a : {AntiWindup::kNone, AntiWindup::kClamping, AntiWindup::kBackCalculation}) {
      NonlinearSimulationOptions oa = o;
      oa.anti_windup = a;
      oa.back_calculation_gain = L;
      if (a == AntiWindup::kBackCalculation && L.size() != controller.num_states()) continue;
      std::string error;
      if (!oa.IsValid(plant.num_states(), controller.sample_time_s, &error)) {
        out["status"] = "failed";
        out["message"] = error;
        return out;
      }
      const NonlinearSimulationResult r = SimulateNonlinearLoop(plant, controller, signals, spec.travel_m, oa);
      if (!r.position_m.allFinite()) {
        out["status"] = "failed";
        out["message"] = std::string("non-finite response with anti-windup ") + ToString(a);
        return out;
      }
      const Verdict v = Judge(r, spec);
      comparison[ToString(a)] = {{"overshoot_fraction", v.metrics.overshoot_fraction},
                                 {"settling_time_absolute_s", v.metrics.settling_time_absolute_s
                                                                  ? nlohmann::json(*v.metrics.settling_time_absolute_s)
                                                                  : nlohmann::json(nullptr)},
                                 {"saturated_samples", r.saturated_samples},
                                 {"spec_met", v.met()}};
      if (a == settings.anti_windup) {
        out["step"] = ToJson(v.metrics);
        out["saturated_samples"] = r.saturated_samples;
        out["spec_check"] = {{"settled_in_time", v.settled},
                             {"overshoot_ok", v.overshoot_ok},
                             {"steady_state_ok", v.steady_state_ok}};
        out["spec_met"] = v.met();
        out["status"] = v.met() ? "spec_met" : "spec_not_met";
        std::string message = v.met() ? "spec met (nonlinear)" : "spec not met (nonlinear):";
        if (!v.settled) message += " settling";
        if (!v.overshoot_ok) message += " overshoot";
        if (!v.steady_state_ok) message += " steady_state_error";
        out["message"] = message;
      }
    }
    out["anti_windup_comparison"] = comparison;
  } catch (const InputError&) {
    throw;  // a coordinate the network does not have: bad input
  } catch (const std::exception& e) {
    out["status"] = "failed";
    out["message"] = e.what();
  }
  return out;
}

}  // namespace frlq
