#include "pipeline/evaluation_config.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/checked_conversion.h"
#include "core/count_limits.h"
#include "core/deprecated_key.h"
#include "core/input_error.h"
#include "core/input_file.h"
#include "core/yaml_view.h"

namespace frlq {

std::vector<double> LogGrid::Values() const {
  std::vector<double> values;
  for (int i = 0; i < count; ++i) values.push_back(min * std::pow(max / min, i / (count - 1.0)));
  return values;
}

namespace {

LogGrid ReadGrid(const YamlView& node) {
  node.CheckKeys({"min", "max", "count"});
  LogGrid grid;
  grid.min = node.Required("min").AsPositiveDouble();
  grid.max = node.Required("max").AsPositiveDouble();
  grid.count = node.Required("count").AsInt();
  // The search costs one fast evaluation per grid point and model.
  constexpr int kMaxGridCount = 1000;
  if (grid.count < 2 || grid.count > kMaxGridCount || grid.max <= grid.min) {
    node.Fail("min < max and 2 <= count <= " + std::to_string(kMaxGridCount));
  }
  return grid;
}

// The optimizer's bounds: a grid without its count (a count would be silently unused).
LogGrid ReadBounds(const YamlView& node) {
  if (node.Has("count")) {
    node.Required("count").Fail("no count with method: optimizer (the search runs within min..max; "
                                "count is method: grid's)");
  }
  node.CheckKeys({"min", "max"});
  LogGrid bounds;
  bounds.min = node.Required("min").AsPositiveDouble();
  bounds.max = node.Required("max").AsPositiveDouble();
  if (bounds.max <= bounds.min) node.Fail("min < max");
  return bounds;
}

void ReadEvaluationSettings(const YamlView& e, EvaluationSettings& s) {
  e.CheckKeys({"horizon_s", "sample_time_s", "servo_rate_hz", "discretization", "position_output",
               "velocity_output", "performance_output"});
  s.horizon_s = e.GetPositiveDouble("horizon_s", s.horizon_s);
  s.sample_time_s = e.GetPositiveDouble("sample_time_s", s.sample_time_s);
  if (e.Has("servo_rate_hz")) s.servo_rate_hz = e.Required("servo_rate_hz").AsNonNegativeDouble();
  if (e.Has("discretization")) {
    s.discretization = e.Required("discretization").AsChoice({"zoh", "tustin"});
  }
  s.position_output = e.GetString("position_output", s.position_output);
  s.velocity_output = e.GetString("velocity_output", s.velocity_output);
  s.performance_output = e.GetString("performance_output", s.performance_output);
  if (s.horizon_s < 10 * s.sample_time_s) e.Required("horizon_s").Fail("at least 10 samples");
}

// The sections of the first `frlq evaluate` config (controller, simulation, feedback), mapped
// onto the evaluation settings tune configs use.
void ReadOldSections(const YamlView& root, EvaluationSettings& s) {
  const std::string& file = root.file();
  s.servo_rate_hz = 1000.0;  // the old default servo rate
  if (auto c = root.Optional("controller")) {
    WarnDeprecatedKey(file, "controller", "evaluation (servo_rate_hz, discretization)");
    c->CheckKeys({"implementation", "servo_rate_hz", "discretization"});
    s.servo_rate_hz = c->GetPositiveDouble("servo_rate_hz", s.servo_rate_hz);
    if (auto d = c->Optional("discretization")) s.discretization = d->AsChoice({"zoh", "tustin"});
    if (auto i = c->Optional("implementation")) {
      if (i->AsChoice({"sampled_data", "continuous"}) == "continuous") {
        s.sample_time_s = 1.0 / s.servo_rate_hz;
        s.servo_rate_hz = 0.0;
      }
    }
  }
  if (auto sim = root.Optional("simulation")) {
    WarnDeprecatedKey(file, "simulation", "evaluation.horizon_s");
    sim->CheckKeys({"horizon_s"});
    s.horizon_s = sim->GetPositiveDouble("horizon_s", s.horizon_s);
  }
  if (auto f = root.Optional("feedback")) {
    WarnDeprecatedKey(file, "feedback", "evaluation (position_output, velocity_output, "
                                        "performance_output) or the spec's signals");
    f->CheckKeys({"position", "velocity", "performance"});
    s.position_output = f->GetString("position", s.position_output);
    s.velocity_output = f->GetString("velocity", s.velocity_output);
    s.performance_output = f->GetString("performance", s.performance_output);
  }
}

void ReadPd(const YamlView& pd, PdBaseline& out) {
  pd.CheckKeys({"gains", "search", "kp", "kd", "target_settling_s", "max_overshoot"});
  if (auto g = pd.Optional("gains")) {
    g->CheckKeys({"kp_per_m", "kd_per_m_s", "kp", "kd"});
    out.kp_per_m = RequiredRenamed(*g, "kp_per_m", "kp").AsPositiveDouble();
    out.kd_per_m_s = RequiredRenamed(*g, "kd_per_m_s", "kd").AsNonNegativeDouble();
    return;
  }
  if (auto s = pd.Optional("search")) {
    s->CheckKeys({"method", "kp_per_m", "kd_per_m_s", "target_settling_s",
                  "max_overshoot_fraction"});
    if (s->Has("method") && s->Required("method").AsChoice({"grid", "optimizer"}) == "optimizer") {
      out.method = PdSearchMethod::kOptimizer;
    }
    const bool grid = out.method == PdSearchMethod::kGrid;
    out.kp_grid = grid ? ReadGrid(s->Required("kp_per_m")) : ReadBounds(s->Required("kp_per_m"));
    out.kd_grid =
        grid ? ReadGrid(s->Required("kd_per_m_s")) : ReadBounds(s->Required("kd_per_m_s"));
    out.target_settling_s = s->Required("target_settling_s").AsPositiveDouble();
    out.max_overshoot_fraction = s->Required("max_overshoot_fraction").AsNonNegativeDouble();
    return;
  }
  // The first layout: grids and criteria directly under pd.
  WarnDeprecatedKey(pd.file(), "pd.kp / pd.kd / pd.target_settling_s / pd.max_overshoot",
                    "pd.search (kp_per_m, kd_per_m_s, target_settling_s, max_overshoot_fraction)");
  out.kp_grid = ReadGrid(pd.Required("kp"));
  out.kd_grid = ReadGrid(pd.Required("kd"));
  out.target_settling_s = pd.Required("target_settling_s").AsPositiveDouble();
  out.max_overshoot_fraction = pd.Required("max_overshoot").AsNonNegativeDouble();
}

}  // namespace

EvaluationConfig LoadEvaluationConfig(const std::string& path) {
  return LoadEvaluationConfigString(ReadInputFile(path, InputFileKind::kConfig), path);
}

EvaluationConfig LoadEvaluationConfigString(const std::string& text,
                                            const std::string& file_label) {
  const YamlView root = YamlView::LoadString(text, file_label);
  root.CheckKeys({"description", "output_directory", "output", "problem", "parameters_file",
                  "parameter_overrides", "design_model", "evaluation", "controller",
                  "simulation", "feedback", "disturbances", "margins", "pd", "designs",
                  "designs_file", "note_template", "disturbance_simulation_s", "nonlinear"});
  // Free text for the reader; still text, not a structure that was meant as a key.
  if (auto description = root.Optional("description")) (void)description->AsString();
  EvaluationConfig config;
  config.path = file_label;
  config.text = text;
  config.output_directory = RequiredRenamed(root, "output_directory", "output").AsString();
  config.problem_directory = root.Required("problem").AsString();
  if (auto p = OptionalRenamed(root, "parameters_file", "parameter_overrides")) {
    config.parameters_file = p->AsString();
  }
  config.design_model = root.GetString("design_model", "");
  if (root.Has("disturbances")) {
    root.Required("disturbances")
        .Fail("no disturbances here: the disturbance tests are the problem's (" +
              config.problem_directory + "/spec.yaml, section disturbances)");
  }
  if (root.Has("margins")) {
    root.Required("margins")
        .Fail("no margins section: every command evaluates margins on the same grid so that "
              "the verdicts agree");
  }
  const bool old_sections =
      root.Has("controller") || root.Has("simulation") || root.Has("feedback");
  if (old_sections && root.Has("evaluation")) {
    root.Required("evaluation")
        .Fail("either evaluation or the deprecated controller/simulation/feedback sections");
  }
  if (auto e = root.Optional("evaluation")) {
    ReadEvaluationSettings(*e, config.evaluation);
  } else if (old_sections) {
    ReadOldSections(root, config.evaluation);
  }
  ReadPd(root.Required("pd"), config.pd);
  if (auto designs = root.Optional("designs")) {
    for (const YamlView& d : designs->Elements()) {
      d.CheckKeys({"name", "alpha_s", "beta_s", "alpha", "beta", "r", "q"});
      EvaluationDesign e;
      e.name = d.GetString("name", "design_" + std::to_string(config.designs.size() + 1));
      e.alpha_s = RequiredRenamed(d, "alpha_s", "alpha").AsPositiveDouble();
      e.beta_s = RequiredRenamed(d, "beta_s", "beta").AsPositiveDouble();
      e.r = d.Required("r").AsPositiveDouble();
      e.q = d.Required("q").AsPositiveDouble();
      if (e.name == "pd") d.Required("name").Fail("a name other than pd (the PD baseline's)");
      for (const EvaluationDesign& other : config.designs) {
        if (other.name == e.name) d.Required("name").Fail("a name no other design has");
      }
      config.designs.push_back(e);
    }
  }
  config.designs_file = root.GetString("designs_file", "");
  config.note_template = root.GetString("note_template", "");
  // Read once here so that a missing or unreadable template is refused before any computation
  // (the run reads it again to fill it in, after the evaluation).
  if (!config.note_template.empty()) {
    try {
      (void)ReadInputFile(config.note_template, InputFileKind::kConfig);
    } catch (const InputError& e) {
      root.Required("note_template").Fail(std::string("a readable template file (") + e.what() + ")");
    }
  }
  config.disturbance_simulation_s =
      root.GetPositiveDouble("disturbance_simulation_s", config.disturbance_simulation_s);
  // Samples per simulated response (the step over horizon_s, the disturbance run) must fit in
  // memory and in an integer: a typo such as 1e308 is an input error, not an undefined cast.
  const EvaluationSettings& s = config.evaluation;
  const double step_s = s.servo_rate_hz > 0.0 ? 1.0 / s.servo_rate_hz : s.sample_time_s;
  if (!IntegerInRange(
          std::floor(std::max(s.horizon_s, config.disturbance_simulation_s) / step_s) + 1, 2,
          kMaxTimeSamples)) {
    // Name the two keys whose quotient is the count, with their values: either may be the typo.
    const bool disturbance_longer = config.disturbance_simulation_s > s.horizon_s;
    const std::string length_key =
        disturbance_longer ? "disturbance_simulation_s" : "evaluation.horizon_s";
    const double length_s = disturbance_longer ? config.disturbance_simulation_s : s.horizon_s;
    const std::string step_key =
        s.servo_rate_hz > 0.0 ? "evaluation.servo_rate_hz" : "evaluation.sample_time_s";
    const double step_value = s.servo_rate_hz > 0.0 ? s.servo_rate_hz : s.sample_time_s;
    std::ostringstream value;
    value << length_s << " s, " << step_value << (s.servo_rate_hz > 0.0 ? " Hz" : " s");
    throw InputError(root.file(), length_key + " with " + step_key, value.str(),
                     "at most " + std::to_string(kMaxTimeSamples) +
                         " samples per simulated response (length / sample period)");
  }
  if (auto n = root.Optional("nonlinear")) config.nonlinear = LoadNonlinearVerificationSettings(*n);
  return config;
}

std::vector<EvaluationDesign> LoadDesignsCsv(const std::string& path) {
  std::istringstream in(ReadInputFile(path, InputFileKind::kCsv));
  std::string line;
  auto split = [](const std::string& text) {
    std::vector<std::string> cells;
    std::stringstream stream(text);
    std::string cell;
    while (std::getline(stream, cell, ',')) {
      cell.erase(0, cell.find_first_not_of(" \t\r"));
      const auto last = cell.find_last_not_of(" \t\r");
      cell.erase(last == std::string::npos ? 0 : last + 1);
      cells.push_back(cell);
    }
    return cells;
  };
  if (!std::getline(in, line)) {
    throw InputError(path, "line 1", "", "a header row name,alpha_s,beta_s,r,q");
  }
  const std::vector<std::string> header = split(line);
  int column[5] = {-1, -1, -1, -1, -1};  // name, alpha_s, beta_s, r, q
  const char* names[5] = {"name", "alpha_s", "beta_s", "r", "q"};
  for (int c = 0; c < static_cast<int>(header.size()); ++c) {
    std::string cell = header[static_cast<std::size_t>(c)];
    if (cell == "alpha" || cell == "beta") {
      WarnDeprecatedKey(path, "column " + cell, cell + "_s");
      cell += "_s";
    }
    bool known = false;
    for (int k = 0; k < 5; ++k) {
      if (cell != names[k]) continue;
      if (column[k] >= 0) {
        // Which of two columns of the same name was meant is unknowable.
        throw InputError(path, "line 1, column " + std::to_string(c + 1), cell,
                         "each column once (also column " + std::to_string(column[k] + 1) + ")",
                         1);
      }
      column[k] = c;
      known = true;
    }
    if (!known) {
      throw InputError(path, "line 1, column " + std::to_string(c + 1), cell,
                       "one of: name, alpha_s, beta_s, r, q", 1);
    }
  }
  for (int k = 1; k < 5; ++k) {
    if (column[k] < 0) {
      throw InputError(path, "line 1", line, std::string("a column ") + names[k], 1);
    }
  }
  std::vector<EvaluationDesign> designs;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() > header.size()) {
      // A field beyond the header is a shifted or mistyped row, never something to ignore.
      throw InputError(path, "line " + std::to_string(line_number), line.substr(0, 80),
                       std::to_string(header.size()) + " fields as in the header, got " +
                           std::to_string(cells.size()),
                       line_number);
    }
    EvaluationDesign e;
    double* targets[4] = {&e.alpha_s, &e.beta_s, &e.r, &e.q};
    for (int k = 1; k < 5; ++k) {
      const std::string cell = column[k] < static_cast<int>(cells.size())
                                   ? cells[static_cast<std::size_t>(column[k])]
                                   : std::string();
      try {
        std::size_t used = 0;
        *targets[k - 1] = std::stod(cell, &used);
        if (used != cell.size() || !(*targets[k - 1] > 0.0) || !std::isfinite(*targets[k - 1])) {
          throw std::invalid_argument("bad");
        }
      } catch (const std::exception&) {
        throw InputError(path, "line " + std::to_string(line_number) + ", column " + names[k],
                         cell, "a finite positive number", line_number);
      }
    }
    e.name = column[0] >= 0 && column[0] < static_cast<int>(cells.size())
                 ? cells[static_cast<std::size_t>(column[0])]
                 : "row_" + std::to_string(line_number);
    // Designs are reported and written by name: two of one name would overwrite each other.
    for (const EvaluationDesign& earlier : designs) {
      if (earlier.name == e.name) {
        throw InputError(path, "line " + std::to_string(line_number) + ", column name", e.name,
                         "a design name not used on an earlier line", line_number);
      }
    }
    designs.push_back(e);
  }
  if (designs.empty()) throw InputError(path, "", "", "at least one design row");
  return designs;
}

}  // namespace frlq
