#include "control/design_evaluation_json.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace frlq {

using nlohmann::json;

json JsonNumber(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

namespace {

json Optional(const std::optional<double>& value) {
  return value ? JsonNumber(*value) : json(nullptr);
}

json Vector(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(JsonNumber(v[i]));
  return out;
}

}  // namespace

json ToJson(const StepMetrics& m) {
  return json{{"target_m", JsonNumber(m.target)},
              {"final_value_m", JsonNumber(m.final_value)},
              {"peak_value_m", JsonNumber(m.peak_value)},
              {"peak_time_s", JsonNumber(m.peak_time_s)},
              {"overshoot_fraction", JsonNumber(m.overshoot_fraction)},
              {"undershoot_fraction", JsonNumber(m.undershoot_fraction)},
              {"steady_state_error_m", JsonNumber(m.steady_state_error)},
              {"absolute_status", ToString(m.absolute_status)},
              {"settling_time_absolute_s", Optional(m.settling_time_absolute_s)},
              {"relative_status", ToString(m.relative_status)},
              {"settling_time_relative_s", Optional(m.settling_time_relative_s)},
              {"rise_time_s", Optional(m.rise_time_s)},
              {"peak_command_v", JsonNumber(m.peak_input)},
              {"horizon_s", JsonNumber(m.horizon_s)}};
}

json ToJson(const LoopMargins& g) {
  return json{{"closed_loop_stability", ToString(g.closed_loop_stability)},
              {"gain_margin_db", JsonNumber(g.gain_margin_db)},
              {"phase_crossover_rad_s", JsonNumber(g.phase_crossover_rad_s)},
              {"lower_gain_margin", JsonNumber(g.lower_gain_margin)},
              {"phase_margin_deg", JsonNumber(g.phase_margin_deg)},
              {"gain_crossover_rad_s", JsonNumber(g.gain_crossover_rad_s)},
              {"delay_margin_s", JsonNumber(g.delay_margin_s)},
              {"peak_sensitivity", JsonNumber(g.peak_sensitivity)},
              {"peak_sensitivity_rad_s", JsonNumber(g.peak_sensitivity_rad_s)},
              {"disk_margin", JsonNumber(g.disk_margin)},
              {"disk_gain_range", {JsonNumber(g.disk_gain_low), JsonNumber(g.disk_gain_high)}},
              {"disk_phase_deg", JsonNumber(g.disk_phase_deg)}};
}

json ToJson(const DesignEvaluation& e) {
  json out{{"schema", "frlq.design_evaluation"},
           {"schema_version", kDesignEvaluationSchemaVersion},
           {"status", ToString(e.status)},
           {"spec_met", e.ok()},
           {"message", e.message},
           {"controller", e.controller_kind},
           {"stability", ToString(e.stability)},
           {"spectral_abscissa", JsonNumber(e.spectral_abscissa)},
           {"gain_K", Vector(e.K.transpose())}};
  if (e.controller_kind == "pd") {
    out["pd_gains"] = {{"kp_per_m", e.pd.kp_per_m}, {"kd_per_m_s", e.pd.kd_per_m_s}};
  }
  if (e.evaluated()) {
    out["step"] = ToJson(e.step);
    out["spec_check"] = {{"settled_in_time", e.spec.settled_in_time},
                         {"overshoot_ok", e.spec.overshoot_ok},
                         {"steady_state_ok", e.spec.steady_state_ok},
                         {"command_limit_ok", e.spec.command_limit_ok},
                         {"phase_margin_ok", e.spec.phase_margin_ok},
                         {"gain_margin_ok", e.spec.gain_margin_ok},
                         {"met", e.spec.met()}};
    out["disturbance"] = {
        {"feedback_response_m", JsonNumber(e.position_disturbance_response_m)},
        {"feedback_response_counts", JsonNumber(e.position_disturbance_response_counts)},
        {"forward_response_m", JsonNumber(e.forward_disturbance_response_m)},
        {"forward_response_counts", JsonNumber(e.forward_disturbance_response_counts)}};
  }
  if (e.margins) out["margins"] = ToJson(*e.margins);
  if (e.closed_loop_poles.size() > 0) {
    json poles = json::array();
    for (Eigen::Index i = 0; i < e.closed_loop_poles.size(); ++i) {
      poles.push_back(
          {JsonNumber(e.closed_loop_poles[i].real()), JsonNumber(e.closed_loop_poles[i].imag())});
    }
    out["closed_loop_poles"] = poles;
  }
  return out;
}

json WorstCaseJson(const std::vector<DesignEvaluation>& evaluations) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double settling = 0.0, overshoot = 0.0, sse = 0.0, peak = 0.0, feedback = 0.0, forward = 0.0;
  double phase = kInf, gain = kInf;
  bool settled = !evaluations.empty(), all_met = !evaluations.empty();
  for (const DesignEvaluation& e : evaluations) {
    all_met = all_met && e.ok();
    if (!e.evaluated()) {
      settled = false;
      continue;
    }
    if (e.step.settling_time_absolute_s) {
      settling = std::max(settling, *e.step.settling_time_absolute_s);
    } else {
      settled = false;
    }
    overshoot = std::max(overshoot, e.step.overshoot_fraction);
    sse = std::max(sse, e.step.steady_state_error);
    peak = std::max(peak, e.step.peak_input);
    if (std::isfinite(e.position_disturbance_response_counts)) {
      feedback = std::max(feedback, e.position_disturbance_response_counts);
    }
    if (std::isfinite(e.forward_disturbance_response_counts)) {
      forward = std::max(forward, e.forward_disturbance_response_counts);
    }
    if (e.margins) {
      phase = std::min(phase, e.margins->phase_margin_deg);
      gain = std::min(gain, e.margins->gain_margin_db);
    }
  }
  return json{{"spec_met", all_met},
              {"settling_time_s", settled ? JsonNumber(settling) : json(nullptr)},
              {"overshoot_fraction", JsonNumber(overshoot)},
              {"steady_state_error_m", JsonNumber(sse)},
              {"peak_command_v", JsonNumber(peak)},
              {"feedback_disturbance_counts", JsonNumber(feedback)},
              {"forward_disturbance_counts", JsonNumber(forward)},
              {"phase_margin_deg", JsonNumber(phase)},
              {"gain_margin_db", JsonNumber(gain)}};
}

}  // namespace frlq
