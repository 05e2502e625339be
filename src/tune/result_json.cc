#include "tune/result_json.h"

#include <cmath>

namespace frlq {

using nlohmann::json;

json JsonNumber(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

namespace {
json Optional(const std::optional<double>& value) {
  return value ? JsonNumber(*value) : json(nullptr);
}
json Matrix(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(JsonNumber(m(i, j)));
    rows.push_back(row);
  }
  return rows;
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
              {"peak_command", JsonNumber(m.peak_input)},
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
  json out{{"status", ToString(e.status)},
           {"message", e.message},
           {"controller", e.controller_kind},
           {"stability", ToString(e.stability)},
           {"spectral_abscissa", JsonNumber(e.spectral_abscissa)},
           {"gain_K", Vector(e.K.transpose())}};
  if (e.paper_gains) {
    const PaperGains& p = *e.paper_gains;
    out["paper_gains"] = {{"Kz", p.Kz}, {"Kx", p.Kx}, {"Kv", p.Kv},
                          {"Uz", p.Uz}, {"Ux", p.Ux}, {"Uv", p.Uv}};
  }
  if (e.controller_kind == "pd") {
    out["pd_gains"] = {{"kp_per_m", e.pd.kp_per_m}, {"kd_per_m_s", e.pd.kd_per_m_s}};
  }
  if (e.evaluated()) {
    out["step"] = ToJson(e.step);
    out["spec_check"] = {{"settled_in_time", e.spec.settled_in_time},
                         {"overshoot_ok", e.spec.overshoot_ok},
                         {"steady_state_ok", e.spec.steady_state_ok},
                         {"command_limit_ok", e.spec.command_limit_ok},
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

json ToJson(const StateSpace& s) {
  return json{{"A", Matrix(s.A)},
              {"B", Matrix(s.B)},
              {"C", Matrix(s.C)},
              {"D", Matrix(s.D)},
              {"sample_time_s", s.sample_time_s},
              {"state_names", s.state_names},
              {"input_names", s.input_names},
              {"output_names", s.output_names}};
}

json ToJson(const OptimizationSummary& s) {
  json starts = json::array();
  for (const StartResult& r : s.starts) {
    starts.push_back({{"start", r.start_index},
                      {"seed", r.seed},
                      {"objective", JsonNumber(r.objective)},
                      {"max_constraint_violation", JsonNumber(r.max_constraint_violation)},
                      {"feasible", r.feasible},
                      {"termination", ToString(r.termination)},
                      {"backend_status", r.backend_status.name},
                      {"evaluations", r.evaluations},
                      {"wall_time_s", r.wall_time_s}});
  }
  return json{{"backend", s.backend},
              {"algorithm", s.algorithm},
              {"termination", ToString(s.termination)},
              {"message", s.message},
              {"backend_status",
               {{"code", s.backend_status.code},
                {"name", s.backend_status.name},
                {"message", s.backend_status.message}}},
              {"best_objective", JsonNumber(s.objective)},
              {"max_constraint_violation", JsonNumber(s.max_constraint_violation)},
              {"feasible", s.feasible},
              {"evaluations", s.num_evaluations},
              {"gradient_evaluations", s.num_gradient_evaluations},
              {"iterations", s.num_iterations},
              {"wall_time_s", s.wall_time_s},
              {"best_start", s.best_start},
              {"starts", starts}};
}

}  // namespace frlq
