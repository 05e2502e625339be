// `frlq evaluate CONFIG [--designs CSV] [--output DIR]`: evaluates FRLQ designs and a PD
// baseline on the design model and on the 13th-order truth model (raw, and calibrated when the
// config names a parameter-override file), and writes gains, metrics (JSON + CSV), time series
// and a NOTE.md comparing with the paper (Lee & Rutherford 1999, Table 2, Figs. 8, 10, 11).
//
// Config keys (all validated; unknown keys are errors):
//   problem: problems/iibm_axis1          # problem directory (model.yaml, design_model.yaml, spec)
//   parameter_overrides: null             # optional override file (calibrated truth model)
//   design_model: rounded                 # key of design_model.yaml (default: its default)
//   output: results/paper_reproduction
//   feedback: {position: ..., velocity: ..., performance: ...}
//   controller: {implementation: sampled_data|continuous, servo_rate_hz: 1000,
//                discretization: zoh|tustin}
//   simulation: {horizon_s: 1.5}
//   disturbances: {frequency_rad_s: 36, position_amplitude_counts: 10000,
//                  forward_amplitude_counts: 10000}
//   margins: {omega_min_rad_s: 0.01, omega_max_rad_s: 1e5, num_points: 3000}
//   pd: {kp: [..], kd: [..], target_settling_s: 0.4, max_overshoot: 0.001}   # grid tuning, or
//   pd: {gains: {kp: .., kd: ..}}
//   designs: [{name: paper_table2, alpha: 0.02, beta: 0.2, r: 1, q: 1000}]
//
// DECISION (forward-path disturbance units): the paper's forward-path sinusoid of "10,000
// encoder counts" is in PMAC controller units. We convert it to a command amplitude through the
// PD's proportional gain: A_u = Kp · (10,000 / counts_per_metre), i.e. the command the PD would
// produce for a 10,000-count position error. The same A_u is applied to every controller on a
// model, so the FRLQ/PD ratio does not depend on the conversion (the loop is linear).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.h"
#include "control/closed_loop.h"
#include "control/design_evaluator.h"
#include "control/frlq_synthesis.h"
#include "core/input_error.h"
#include "core/provenance.h"
#include "core/result_directory.h"
#include "core/yaml_view.h"
#include "linear/simulation.h"
#include "model/modes.h"
#include "model/problem.h"

namespace frlq::cli {
namespace {

struct DesignEntry {
  std::string name;
  double alpha = 0.02, beta = 0.2, r = 1.0, q = 1000.0;
};

struct EvaluateConfig {
  std::string path, text;
  std::string problem_dir;
  std::string overrides_path;
  std::string design_model;
  std::string output = "results/paper_reproduction";
  EvaluationOptions options;
  double position_amplitude_counts = 10000.0;
  double forward_amplitude_counts = 10000.0;
  std::vector<double> pd_kp_grid, pd_kd_grid;
  double pd_target_settling_s = 0.4;
  double pd_max_overshoot = 1e-3;
  bool pd_fixed = false;
  double pd_kp = 0.0, pd_kd = 0.0;
  std::vector<DesignEntry> designs;
};

std::vector<double> Grid(const YamlView& view) {
  if (view.IsSequence()) return view.AsDoubleVector();
  view.CheckKeys({"min", "max", "count"});
  const double lo = view.Required("min").AsPositiveDouble();
  const double hi = view.Required("max").AsPositiveDouble();
  const int count = view.Required("count").AsInt();
  if (count < 2 || hi <= lo) view.Fail("min < max and count >= 2");
  std::vector<double> grid;
  for (int i = 0; i < count; ++i) grid.push_back(lo * std::pow(hi / lo, i / (count - 1.0)));
  return grid;
}

EvaluateConfig LoadConfig(const std::string& path) {
  EvaluateConfig config;
  config.path = path;
  config.text = ReadWholeFile(path);
  const YamlView root = YamlView::LoadFile(path);
  root.CheckKeys({"problem", "parameter_overrides", "design_model", "output", "feedback",
                  "controller", "simulation", "disturbances", "margins", "pd", "designs"});
  config.problem_dir = root.Required("problem").AsString();
  if (auto v = root.Optional("parameter_overrides")) config.overrides_path = v->AsString();
  config.design_model = root.GetString("design_model", "");
  config.output = root.GetString("output", config.output);
  EvaluationOptions& o = config.options;
  if (auto f = root.Optional("feedback")) {
    f->CheckKeys({"position", "velocity", "performance"});
    o.signals.position_output = f->GetString("position", o.signals.position_output);
    o.signals.velocity_output = f->GetString("velocity", o.signals.velocity_output);
    o.signals.performance_output = f->GetString("performance", o.signals.performance_output);
  }
  if (auto c = root.Optional("controller")) {
    c->CheckKeys({"implementation", "servo_rate_hz", "discretization"});
    if (auto i = c->Optional("implementation")) {
      o.implementation = i->AsChoice({"sampled_data", "continuous"}) == "continuous"
                             ? ControllerImplementation::kContinuous
                             : ControllerImplementation::kSampledData;
    }
    o.servo_rate_hz = c->GetPositiveDouble("servo_rate_hz", o.servo_rate_hz);
    if (auto d = c->Optional("discretization")) {
      o.discretization = d->AsChoice({"zoh", "tustin"}) == "tustin"
                             ? ControllerDiscretization::kTustin
                             : ControllerDiscretization::kZeroOrderHold;
    }
  }
  if (auto s = root.Optional("simulation")) {
    s->CheckKeys({"horizon_s"});
    o.horizon_s = s->GetPositiveDouble("horizon_s", o.horizon_s);
  }
  if (auto d = root.Optional("disturbances")) {
    d->CheckKeys({"frequency_rad_s", "position_amplitude_counts", "forward_amplitude_counts"});
    o.disturbance_frequency_rad_s = d->GetPositiveDouble("frequency_rad_s", 36.0);
    config.position_amplitude_counts = d->GetPositiveDouble("position_amplitude_counts", 10000.0);
    config.forward_amplitude_counts = d->GetPositiveDouble("forward_amplitude_counts", 10000.0);
  }
  if (auto m = root.Optional("margins")) {
    m->CheckKeys({"omega_min_rad_s", "omega_max_rad_s", "num_points"});
    o.margins.omega_min_rad_s = m->GetPositiveDouble("omega_min_rad_s", o.margins.omega_min_rad_s);
    o.margins.omega_max_rad_s = m->GetPositiveDouble("omega_max_rad_s", o.margins.omega_max_rad_s);
    o.margins.num_points = m->GetInt("num_points", o.margins.num_points);
  }
  const YamlView pd = root.Required("pd");
  pd.CheckKeys({"gains", "kp", "kd", "target_settling_s", "max_overshoot"});
  if (auto g = pd.Optional("gains")) {
    g->CheckKeys({"kp", "kd"});
    config.pd_fixed = true;
    config.pd_kp = g->Required("kp").AsPositiveDouble();
    config.pd_kd = g->Required("kd").AsNonNegativeDouble();
  } else {
    config.pd_kp_grid = Grid(pd.Required("kp"));
    config.pd_kd_grid = Grid(pd.Required("kd"));
    config.pd_target_settling_s = pd.GetPositiveDouble("target_settling_s", 0.4);
    config.pd_max_overshoot = pd.GetDouble("max_overshoot", 1e-3);
  }
  if (auto designs = root.Optional("designs")) {
    for (const YamlView& d : designs->Elements()) {
      d.CheckKeys({"name", "alpha", "beta", "r", "q"});
      DesignEntry e;
      e.name = d.GetString("name", "design_" + std::to_string(config.designs.size() + 1));
      e.alpha = d.Required("alpha").AsPositiveDouble();
      e.beta = d.Required("beta").AsPositiveDouble();
      e.r = d.Required("r").AsPositiveDouble();
      e.q = d.Required("q").AsPositiveDouble();
      config.designs.push_back(e);
    }
  }
  std::string error;
  if (!o.IsValid(&error))
    throw InputError(path, "controller/simulation/disturbances/margins", "", error);
  return config;
}

std::vector<DesignEntry> LoadDesignsCsv(const std::string& path) {
  std::istringstream in(ReadWholeFile(path));
  std::string line;
  auto split = [](const std::string& text) {
    std::vector<std::string> cells;
    std::stringstream stream(text);
    std::string cell;
    while (std::getline(stream, cell, ',')) {
      cell.erase(0, cell.find_first_not_of(" \t\r"));
      cell.erase(cell.find_last_not_of(" \t\r") + 1);
      cells.push_back(cell);
    }
    return cells;
  };
  if (!std::getline(in, line)) throw InputError(path, "line 1", "", "a header row alpha,beta,r,q");
  const std::vector<std::string> header = split(line);
  int column[5] = {-1, -1, -1, -1, -1};  // name, alpha, beta, r, q
  const char* names[5] = {"name", "alpha", "beta", "r", "q"};
  for (int c = 0; c < static_cast<int>(header.size()); ++c) {
    bool known = false;
    for (int k = 0; k < 5; ++k) {
      if (header[c] == names[k]) column[k] = c, known = true;
    }
    if (!known) {
      throw InputError(path, "line 1, column " + std::to_string(c + 1), header[c],
                       "one of: name, alpha, beta, r, q", 1);
    }
  }
  for (int k = 1; k < 5; ++k) {
    if (column[k] < 0)
      throw InputError(path, "line 1", line, std::string("a column ") + names[k], 1);
  }
  std::vector<DesignEntry> designs;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const std::vector<std::string> cells = split(line);
    DesignEntry e;
    double* targets[4] = {&e.alpha, &e.beta, &e.r, &e.q};
    for (int k = 1; k < 5; ++k) {
      const std::string cell =
          column[k] < static_cast<int>(cells.size()) ? cells[column[k]] : std::string();
      try {
        std::size_t used = 0;
        *targets[k - 1] = std::stod(cell, &used);
        if (used != cell.size() || !(*targets[k - 1] > 0.0) || !std::isfinite(*targets[k - 1])) {
          throw std::invalid_argument("bad");
        }
      } catch (const std::exception&) {
        throw InputError(path, "line " + std::to_string(line_number) + ", column " + names[k], cell,
                         "a finite positive number", line_number);
      }
    }
    e.name = column[0] >= 0 && column[0] < static_cast<int>(cells.size())
                 ? cells[column[0]]
                 : "row_" + std::to_string(line_number);
    designs.push_back(e);
  }
  if (designs.empty()) throw InputError(path, "", "", "at least one design row");
  return designs;
}

double OrNan(const std::optional<double>& value) {
  return value ? *value : std::numeric_limits<double>::quiet_NaN();
}
nlohmann::json Number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json ToJson(const DesignEvaluation& e) {
  nlohmann::json j;
  j["controller"] = e.controller_kind;
  j["status"] = ToString(e.status);
  j["message"] = e.message;
  j["stability"] = ToString(e.stability);
  j["K"] = std::vector<double>(e.K.data(), e.K.data() + e.K.size());
  if (e.controller_kind == "pd")
    j["pd"] = {{"kp_per_m", e.pd.kp_per_m}, {"kd_per_m_s", e.pd.kd_per_m_s}};
  if (e.paper_gains) {
    const PaperGains& g = *e.paper_gains;
    j["paper_gains"] = {{"Kz", g.Kz}, {"Kx", g.Kx}, {"Kv", g.Kv},
                        {"Uz", g.Uz}, {"Ux", g.Ux}, {"Uv", g.Uv}};
  }
  if (e.evaluated()) {
    j["step"] = {{"settling_time_s", Number(OrNan(e.step.settling_time_absolute_s))},
                 {"settling_status", ToString(e.step.absolute_status)},
                 {"settling_time_2pct_s", Number(OrNan(e.step.settling_time_relative_s))},
                 {"overshoot_fraction", e.step.overshoot_fraction},
                 {"steady_state_error_m", e.step.steady_state_error},
                 {"rise_time_s", Number(OrNan(e.step.rise_time_s))},
                 {"peak_command", e.step.peak_input},
                 {"final_value_m", e.step.final_value}};
    j["spec"] = {{"met", e.spec.met()},
                 {"settled_in_time", e.spec.settled_in_time},
                 {"overshoot_ok", e.spec.overshoot_ok},
                 {"steady_state_ok", e.spec.steady_state_ok},
                 {"command_limit_ok", e.spec.command_limit_ok}};
    j["disturbance"] = {
        {"feedback_response_m", Number(e.position_disturbance_response_m)},
        {"feedback_response_counts", Number(e.position_disturbance_response_counts)},
        {"forward_response_m", Number(e.forward_disturbance_response_m)},
        {"forward_response_counts", Number(e.forward_disturbance_response_counts)}};
  }
  if (e.margins) {
    const LoopMargins& m = *e.margins;
    j["margins"] = {{"gain_margin_db", Number(m.gain_margin_db)},
                    {"phase_crossover_rad_s", Number(m.phase_crossover_rad_s)},
                    {"phase_margin_deg", Number(m.phase_margin_deg)},
                    {"gain_crossover_rad_s", Number(m.gain_crossover_rad_s)},
                    {"delay_margin_s", Number(m.delay_margin_s)},
                    {"peak_sensitivity", m.peak_sensitivity},
                    {"disk_margin_alpha", Number(m.disk_margin)},
                    {"disk_gain_range", {Number(m.disk_gain_low), Number(m.disk_gain_high)}},
                    {"disk_phase_deg", Number(m.disk_phase_deg)},
                    {"sensitivity_disk_alpha", Number(m.sensitivity_disk_margin)}};
  }
  if (e.closed_loop_poles.size()) {
    nlohmann::json poles = nlohmann::json::array();
    for (const auto& p : e.closed_loop_poles) poles.push_back({p.real(), p.imag()});
    j["closed_loop_poles"] = poles;
  }
  return j;
}

std::string CsvHeader() {
  return "model,controller,name,alpha,beta,r,q,kp,kd,Kz,Kx,Kv,status,stability,settling_s,"
         "overshoot_pct,steady_state_error_m,rise_time_s,peak_command,feedback_dist_counts,"
         "forward_dist_counts,gain_margin_db,phase_margin_deg,gain_crossover_rad_s,disk_alpha,"
         "peak_sensitivity\n";
}

std::string CsvRow(const std::string& model, const std::string& name, const DesignEntry* design,
                   const DesignEvaluation& e) {
  std::ostringstream row;
  row << std::setprecision(8);
  auto num = [&](double v) {
    if (std::isfinite(v)) row << v;
    row << ",";
  };
  row << model << "," << e.controller_kind << "," << name << ",";
  num(design ? design->alpha : NAN);
  num(design ? design->beta : NAN);
  num(design ? design->r : NAN);
  num(design ? design->q : NAN);
  num(e.controller_kind == "pd" ? e.pd.kp_per_m : NAN);
  num(e.controller_kind == "pd" ? e.pd.kd_per_m_s : NAN);
  num(e.paper_gains ? e.paper_gains->Kz : NAN);
  num(e.paper_gains ? e.paper_gains->Kx : NAN);
  num(e.paper_gains ? e.paper_gains->Kv : NAN);
  row << ToString(e.status) << "," << ToString(e.stability) << ",";
  const bool ok = e.evaluated();
  num(ok ? OrNan(e.step.settling_time_absolute_s) : NAN);
  num(ok ? 100.0 * e.step.overshoot_fraction : NAN);
  num(ok ? e.step.steady_state_error : NAN);
  num(ok ? OrNan(e.step.rise_time_s) : NAN);
  num(ok ? e.step.peak_input : NAN);
  num(ok ? e.position_disturbance_response_counts : NAN);
  num(ok ? e.forward_disturbance_response_counts : NAN);
  num(e.margins ? e.margins->gain_margin_db : NAN);
  num(e.margins ? e.margins->phase_margin_deg : NAN);
  num(e.margins ? e.margins->gain_crossover_rad_s : NAN);
  num(e.margins ? e.margins->disk_margin : NAN);
  if (e.margins && std::isfinite(e.margins->peak_sensitivity)) row << e.margins->peak_sensitivity;
  row << "\n";
  return row.str();
}

// Grid search for the PD baseline: among stable gains whose step overshoots at most
// max_overshoot, the one whose settling time is closest to the target (the paper's PD settles in
// about 0.4 s without overshoot; its gains are not printed).
DesignEvaluation TunePd(const DesignEvaluator& evaluator, const EvaluateConfig& config) {
  if (config.pd_fixed) return evaluator.EvaluatePd(config.pd_kp, config.pd_kd);
  DesignEvaluation best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (double kp : config.pd_kp_grid) {
    for (double kd : config.pd_kd_grid) {
      DesignEvaluation e = evaluator.EvaluatePd(kp, kd);
      if (!e.evaluated() || !e.step.settling_time_absolute_s ||
          e.step.overshoot_fraction > config.pd_max_overshoot) {
        continue;
      }
      const double distance =
          std::abs(*e.step.settling_time_absolute_s - config.pd_target_settling_s);
      if (distance < best_distance) {
        best_distance = distance;
        best = std::move(e);
      }
    }
  }
  if (!std::isfinite(best_distance)) {
    best.controller_kind = "pd";
    best.status = EvaluationStatus::kSpecNotMet;
    best.message = "PD grid: no stable gain pair without overshoot settles within the horizon";
  }
  return best;
}

struct ModelResult {
  std::string name, description;
  StateSpace plant;
  double velocity_constant = 0.0;
  DesignEvaluation pd;
  std::vector<DesignEvaluation> designs;
  std::vector<DesignEvaluation> csv_designs;
  double forward_amplitude_command = 0.0;
};

std::string Fmt(double v, int precision = 4) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

std::string WriteNote(const EvaluateConfig& config, const std::vector<ModelResult>& models) {
  std::ostringstream n;
  n << "# Reproduction of Lee & Rutherford (1999), Table 2 and Figs. 8, 10, 11\n\n"
    << "Written by `frlq evaluate " << config.path << "` from the numbers in metrics.json / "
    << "metrics.csv. Controller: " << ToString(config.options.implementation) << " at "
    << config.options.servo_rate_hz << " Hz ("
    << (config.options.discretization == ControllerDiscretization::kTustin ? "Tustin" : "ZOH")
    << "), step of the spec travel, horizon " << config.options.horizon_s
    << " s; disturbances: sinusoid at " << config.options.disturbance_frequency_rad_s
    << " rad/s of " << config.position_amplitude_counts
    << " counts on the position feedback (Fig. 10) and " << config.forward_amplitude_counts
    << " counts-equivalent on the command (Fig. 11; converted through the PD's Kp, see below).\n\n";
  // Table 2 gains.
  const DesignEvaluation* paper = nullptr;
  for (const auto& d : models.front().designs) {
    if (d.paper_gains) {
      paper = &d;
      break;
    }
  }
  n << "## Table 2 gains\n\n";
  if (paper) {
    const PaperGains& g = *paper->paper_gains;
    n << "| gain | paper (as extracted) | computed |\n|---|---|---|\n"
      << "| Kz | -17.595 | " << Fmt(g.Kz, 6) << " |\n| Kx | -1.002 | " << Fmt(g.Kx, 6)
      << " |\n| Kv | -1.002 | " << Fmt(g.Kv, 6) << " |\n\n"
      << "Equivalent gains on u (u = -[Uz Ux Uv][z; x; v]): " << Fmt(g.Uz, 6) << ", "
      << Fmt(g.Ux, 6) << ", " << Fmt(g.Uv, 6) << ".\n"
      << "The printed gains cannot solve eqs. (7)-(10): the (1,1) entry of the Riccati "
         "equation forces Kx = sqrt(q)/r = 31.62 for q = 1000, r = 1, whatever the sign "
         "convention, and no q gives Kx = Kv. The computed gains agree with scipy 1.10.1 to 1e-8 "
         "(tests/data/frlq/).\n\n";
  } else {
    n << "No design with the paper's structure was evaluated.\n\n";
  }
  n << "## Step and disturbance metrics\n\n"
    << "| model | controller | settling (3.175 mm) s | overshoot % | sse mm | peak u | "
       "feedback-dist. counts | forward-dist. counts | PM deg | GM dB | disk alpha |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : models) {
    auto line = [&](const DesignEvaluation& e, const std::string& label) {
      n << "| " << m.name << " | " << label << " | ";
      if (e.evaluated()) {
        n << Fmt(OrNan(e.step.settling_time_absolute_s)) << " | "
          << Fmt(100 * e.step.overshoot_fraction, 3) << " | "
          << Fmt(1e3 * e.step.steady_state_error, 3) << " | " << Fmt(e.step.peak_input) << " | "
          << Fmt(e.position_disturbance_response_counts) << " | "
          << Fmt(e.forward_disturbance_response_counts) << " | "
          << Fmt(e.margins ? e.margins->phase_margin_deg : NAN) << " | "
          << Fmt(e.margins ? e.margins->gain_margin_db : NAN) << " | "
          << Fmt(e.margins ? e.margins->disk_margin : NAN) << " |\n";
      } else {
        n << ToString(e.status) << ": " << e.message << " ||||||||||\n";
      }
    };
    line(m.pd, "PD Kp=" + Fmt(m.pd.pd.kp_per_m) + " Kd=" + Fmt(m.pd.pd.kd_per_m_s));
    for (std::size_t i = 0; i < m.designs.size(); ++i) {
      line(m.designs[i], "FRLQ " + config.designs[i].name);
    }
  }
  n << "\n## What matches the paper and what does not\n\n";
  for (const auto& m : models) {
    if (m.designs.empty()) continue;
    const DesignEvaluation& f = m.designs.front();
    const DesignEvaluation& p = m.pd;
    n << "- **" << m.name << "** (" << m.description << ", velocity constant "
      << Fmt(m.velocity_constant) << " m/s per command unit; eq. (1): 0.3625): ";
    if (f.evaluated() && p.evaluated()) {
      const double fb =
          f.position_disturbance_response_counts / p.position_disturbance_response_counts;
      const double fw =
          f.forward_disturbance_response_counts / p.forward_disturbance_response_counts;
      n << "FRLQ settles in " << Fmt(OrNan(f.step.settling_time_absolute_s), 3)
        << " s (paper Fig. 8: ~0.5 s) with " << Fmt(100 * f.step.overshoot_fraction, 3)
        << " % overshoot (paper: none); PD " << Fmt(OrNan(p.step.settling_time_absolute_s), 3)
        << " s (tuned to ~0.4 s, paper: ~0.4 s). "
        << "Feedback sinusoid: FRLQ " << Fmt(f.position_disturbance_response_counts) << " vs PD "
        << Fmt(p.position_disturbance_response_counts) << " counts, ratio " << Fmt(fb, 3)
        << " (paper Fig. 10: 500 vs 2000, ratio 0.25, '75 % reduction'): "
        << (fb < 0.5 ? "FRLQ attenuates clearly better"
                     : "FRLQ does NOT reproduce the 75 % reduction")
        << ". Forward sinusoid: ratio " << Fmt(fw, 3) << " (paper Fig. 11, experiment: ~0.5).\n";
    } else {
      n << "FRLQ " << ToString(f.status) << ", PD " << ToString(p.status) << ".\n";
    }
  }
  n << "\n## Reasons and decisions\n\n"
    << "- The raw Table 1 model (amplifier gain 1) has a much lower low-frequency gain than eq. "
       "(1) "
       "(compare the velocity constants above). The FRLQ gains are designed on eq. (1), so on the "
       "raw model the loop gain is lower and the response slower than the paper's Fig. 8; a "
       "calibrated model (parameter_overrides, from `frlq identify`) restores the gain when "
       "given.\n"
    << "- The PD gains of the paper are not printed; ours are chosen per model by a grid search "
       "(config `pd`): no overshoot (<= "
    << 100 * config.pd_max_overshoot << " %) and settling closest to "
    << config.pd_target_settling_s << " s.\n"
    << "- Forward-path disturbance: 10,000 counts converted to a command amplitude through the "
       "PD's Kp on that model (A_u = Kp * 10000/counts_per_metre); the same A_u for both "
       "controllers, so the ratio is independent of this choice.\n"
    << "- Feedback disturbance: added to the position measurement only (the velocity input is "
       "the plant's velocity output), as in the SIMULINK diagram of Fig. 7 as we read it. If the "
       "velocity were differentiated from the corrupted encoder signal the PD would pass "
       "Kd*36*A of extra command.\n"
    << "- Steady-state amplitudes are |T(e^{jwT})| * A from the sampled closed loop (exact in "
       "steady "
       "state; checked against simulation in tests/control/design_evaluator_test.cc).\n"
    << "- Margins are at the plant input (loop broken at u), with the symmetric disk margin "
       "alpha = 1/max|S - 1/2| (see src/control/margins.h).\n";
  return n.str();
}

int RunEvaluate(const std::string& config_path, const std::string& designs_csv,
                const std::string& output_override) {
  EvaluateConfig config = LoadConfig(config_path);
  if (!output_override.empty()) config.output = output_override;
  std::vector<DesignEntry> csv_designs;
  if (!designs_csv.empty()) csv_designs = LoadDesignsCsv(designs_csv);
  if (config.designs.empty() && csv_designs.empty()) {
    throw InputError(config_path, "designs", "", "at least one design (or --designs CSV)");
  }

  const Problem problem = LoadProblem(config.problem_dir);
  const std::string design_key =
      config.design_model.empty() ? problem.default_design_model : config.design_model;
  if (!problem.design_models.count(design_key)) {
    throw InputError(config_path, "design_model", design_key, "a model of design_model.yaml");
  }
  const StateSpace& design = problem.design_models.at(design_key);
  const double cpm = problem.spec.counts_per_metre;

  std::vector<ModelResult> models;
  models.push_back(
      {"design_model", "design model '" + design_key + "'", MakeMeasuredDesignPlant(design)});
  models.push_back(
      {"truth_raw", "13-state model, Table 1 values", problem.truth.AssembleStateSpace()});
  if (!config.overrides_path.empty()) {
    const Problem calibrated = LoadProblem(config.problem_dir, config.overrides_path);
    models.push_back({"truth_calibrated", "13-state model with " + config.overrides_path,
                      calibrated.truth.AssembleStateSpace()});
  }

  bool any_failure = false;
  std::ostringstream metrics_csv, designs_out;
  metrics_csv << CsvHeader();
  designs_out << CsvHeader();
  nlohmann::json json;
  for (ModelResult& m : models) {
    const Eigen::Index position = m.plant.OutputIndex(config.options.signals.position_output);
    m.velocity_constant = ComputeLowFrequencyGain(m.plant, position).velocity_constant;
    EvaluationOptions options = config.options;
    options.position_disturbance_amplitude_m = config.position_amplitude_counts / cpm;
    options.record_poles = true;
    options.record_time_series = true;
    options.forward_disturbance_amplitude = 0.0;
    {
      const DesignEvaluator tuning(m.plant, design, problem.spec, options);
      m.pd = TunePd(tuning, config);
    }
    m.forward_amplitude_command = m.pd.pd.kp_per_m * config.forward_amplitude_counts / cpm;
    options.forward_disturbance_amplitude = m.forward_amplitude_command;
    const DesignEvaluator evaluator(m.plant, design, problem.spec, options);
    if (m.pd.evaluated()) m.pd = evaluator.EvaluatePd(m.pd.pd.kp_per_m, m.pd.pd.kd_per_m_s);
    if (!m.pd.evaluated() && m.pd.status != EvaluationStatus::kSpecNotMet) any_failure = true;
    metrics_csv << CsvRow(m.name, "pd", nullptr, m.pd);
    nlohmann::json jm;
    jm["description"] = m.description;
    jm["velocity_constant_m_s_per_unit"] = m.velocity_constant;
    jm["forward_disturbance_amplitude_command"] = m.forward_amplitude_command;
    jm["pd"] = ToJson(m.pd);
    for (const DesignEntry& d : config.designs) {
      m.designs.push_back(evaluator.Evaluate(MakePaperWeights(d.alpha, d.beta, d.r, d.q)));
      const DesignEvaluation& e = m.designs.back();
      if (e.status == EvaluationStatus::kSynthesisFailed ||
          e.status == EvaluationStatus::kUnstable) {
        any_failure = true;
      }
      metrics_csv << CsvRow(m.name, d.name, &d, e);
      jm["designs"][d.name] = ToJson(e);
      jm["designs"][d.name]["weights"] = {
          {"alpha", d.alpha}, {"beta", d.beta}, {"r", d.r}, {"q", d.q}};
    }
    EvaluationOptions fast = options;
    fast.record_time_series = false;
    fast.record_poles = false;
    const DesignEvaluator csv_evaluator(m.plant, design, problem.spec, fast);
    for (const DesignEntry& d : csv_designs) {
      const DesignEvaluation e =
          csv_evaluator.Evaluate(MakePaperWeights(d.alpha, d.beta, d.r, d.q));
      if (e.status == EvaluationStatus::kSynthesisFailed ||
          e.status == EvaluationStatus::kUnstable) {
        any_failure = true;
      }
      designs_out << CsvRow(m.name, d.name, &d, e);
    }
    json["models"][m.name] = jm;
  }

  // Time series: step responses of every model/controller, and the Fig. 10 experiment (step plus
  // the feedback sinusoid) simulated on the sampled loop.
  std::ostringstream series;
  series << std::setprecision(8) << "time_s";
  std::vector<const Eigen::VectorXd*> columns;
  for (const auto& m : models) {
    if (m.pd.evaluated()) {
      series << "," << m.name << "_pd_position_m," << m.name << "_pd_command";
      columns.push_back(&m.pd.position_m);
      columns.push_back(&m.pd.command);
    }
    for (std::size_t i = 0; i < m.designs.size(); ++i) {
      if (!m.designs[i].evaluated()) continue;
      series << "," << m.name << "_" << config.designs[i].name << "_position_m," << m.name << "_"
             << config.designs[i].name << "_command";
      columns.push_back(&m.designs[i].position_m);
      columns.push_back(&m.designs[i].command);
    }
  }
  // Fig. 10 on the truth (raw) model.
  const ModelResult& truth = models[1];
  const double T = 1.0 / config.options.servo_rate_hz;
  const Eigen::Index N = static_cast<Eigen::Index>(std::llround(3.0 / T)) + 1;
  std::vector<Eigen::VectorXd> fig10;
  std::vector<std::string> fig10_names;
  nlohmann::json fig10_json;
  auto simulate_fig10 = [&](const DesignEvaluation& e, const std::string& label) {
    if (!e.evaluated()) return;
    const StateSpace controller =
        config.options.implementation == ControllerImplementation::kSampledData
            ? DiscretizeController(e.controller, config.options.servo_rate_hz,
                                   config.options.discretization)
            : e.controller;
    const ClosedLoop loop = CloseLoop(truth.plant, controller, config.options.signals);
    Eigen::MatrixXd inputs = Eigen::MatrixXd::Zero(4, N);
    inputs.row(ClosedLoopPorts::kReference).setConstant(problem.spec.travel_m);
    inputs.row(ClosedLoopPorts::kPositionDisturbance) =
        SinusoidSamples(config.position_amplitude_counts / cpm,
                        config.options.disturbance_frequency_rad_s, 0.0, T, N)
            .transpose();
    const SimulationResult sim = SimulateInputSequence(loop.system, inputs, T);
    fig10.push_back(sim.outputs.row(ClosedLoopPorts::kPosition).transpose());
    fig10_names.push_back(label);
    fig10_json[label] = {
        {"simulated_steady_state_amplitude_counts",
         SteadyStateAmplitude(sim.time_s, sim.outputs.row(ClosedLoopPorts::kPosition), 2.0) * cpm},
        {"frequency_response_amplitude_counts", e.position_disturbance_response_counts}};
  };
  simulate_fig10(truth.pd, "pd");
  if (!truth.designs.empty()) simulate_fig10(truth.designs.front(), "frlq");
  json["fig10_truth_raw"] = fig10_json;

  const Eigen::Index rows =
      models.front().pd.time_s.size()
          ? models.front().pd.time_s.size()
          : static_cast<Eigen::Index>(std::floor(config.options.horizon_s / T + 1e-9)) + 1;
  series << "\n";
  for (Eigen::Index k = 0; k < rows; ++k) {
    series << k * T;
    for (const auto* c : columns) series << "," << (k < c->size() ? (*c)[k] : NAN);
    series << "\n";
  }
  std::ostringstream fig10_csv;
  fig10_csv << std::setprecision(8) << "time_s";
  for (const auto& name : fig10_names) fig10_csv << "," << name << "_position_counts";
  fig10_csv << "\n";
  for (Eigen::Index k = 0; k < N; ++k) {
    fig10_csv << k * T;
    for (const auto& v : fig10) fig10_csv << "," << v[k] * cpm;
    fig10_csv << "\n";
  }

  const Provenance provenance = Provenance::Now(InvocationCommandLine(), config.path, config.text);
  json["provenance"] = provenance.ToJson();
  json["design_model"] = design_key;
  json["counts_per_metre"] = cpm;

  ResultDirectory out(config.output);
  out.Write("metrics.json", json.dump(2) + "\n");
  out.Write("metrics.csv", metrics_csv.str());
  out.Write("step_responses.csv", series.str());
  out.Write("fig10_feedback_disturbance.csv", fig10_csv.str());
  if (!csv_designs.empty()) out.Write("designs.csv", designs_out.str());
  out.Write("NOTE.md", WriteNote(config, models));
  out.Write("provenance.json", provenance.ToJson().dump(2) + "\n");
  out.Commit();

  for (const auto& m : models) {
    std::cout << m.name << ": " << m.pd.BriefReport() << "\n";
    for (const auto& d : m.designs) std::cout << m.name << ": " << d.BriefReport() << "\n";
  }
  std::cout << "results: " << config.output << "/\n";
  return any_failure ? kExitResultFailed : kExitOk;
}

}  // namespace

void AddEvaluateCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app =
      root.add_subcommand("evaluate",
                          "Evaluate FRLQ designs and a PD baseline on the design and truth models "
                          "(step, disturbance tests, margins); writes results/<run>/");
  auto config_path = std::make_shared<std::string>();
  auto designs_csv = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  app->add_option("config", *config_path, "evaluation config (configs/paper_table2.yaml)")
      ->required();
  app->add_option("--designs", *designs_csv,
                  "CSV of designs (header alpha,beta,r,q[,name]); one result row per design");
  app->add_option("--output", *output, "result directory (overrides the config's output)");
  commands.push_back({app, [config_path, designs_csv, output] {
                        return RunEvaluate(*config_path, *designs_csv, *output);
                      }});
}

}  // namespace frlq::cli
