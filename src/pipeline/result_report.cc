#include "pipeline/result_report.h"

#include <cmath>
#include <map>
#include <sstream>

#include "core/input_error.h"
#include "core/provenance.h"
#include "core/result_directory.h"
#include "core/yaml_view.h"
#include "pipeline/design_summary.h"
#include "pipeline/landscape_plot.h"
#include "pipeline/spec_matrix.h"
#include "report/continuous_phase.h"
#include "report/html_text.h"
#include "tune/design_space.h"

namespace frlq {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using report::Plot;
using report::Series;
using report::SeriesStyle;
using report::Table;
using report::TableCell;

std::string Number(double value, int digits = 4) {
  return report::FormatSignificant(value, digits);
}

// ---- reading ------------------------------------------------------------------------------------

json ReadJsonFile(const fs::path& file) {
  const std::string text = ReadWholeFile(file);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(file.string(), "", "",
                     std::string("valid JSON as frlq writes it (") + e.what() + ")");
  }
}

// What a key the report needs must be: named in the error with the file.
const json& Need(const ResultFolder& folder, const json& node, const std::string& key,
                 json::value_t type) {
  const auto it = node.find(key);
  const auto same_kind = [type](const json& j) {
    if (type == json::value_t::number_float) return j.is_number();
    return j.type() == type;
  };
  if (it == node.end() || !same_kind(*it)) {
    const char* what = type == json::value_t::object   ? "an object"
                       : type == json::value_t::array  ? "an array"
                       : type == json::value_t::string ? "a string"
                                                       : "a number";
    throw InputError(folder.result_file.string(), key, it == node.end() ? "" : it->dump(),
                     std::string(what) + " (the report reads it; is this file from another "
                                         "frlq version?)");
  }
  return *it;
}

std::string Text(const json& node, const std::string& key, const std::string& fallback = "-") {
  const auto it = node.find(key);
  if (it == node.end() || it->is_null()) return fallback;
  if (it->is_string()) return it->get<std::string>();
  if (it->is_boolean()) return it->get<bool>() ? "true" : "false";
  if (it->is_number()) return Number(it->get<double>(), 6);
  return it->dump();
}

double NumberOr(const json& node, const std::string& key, double fallback = std::nan("")) {
  const auto it = node.find(key);
  return it != node.end() && it->is_number() ? it->get<double>() : fallback;
}

// A CSV frlq wrote: a header row and rows of fields (quotes allowed around a field).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
  std::vector<double> Numbers(int column) const {
    std::vector<double> out;
    for (const auto& row : rows) {
      double v = std::nan("");
      if (column >= 0 && static_cast<std::size_t>(column) < row.size() && !row[column].empty()) {
        try {
          v = std::stod(row[column]);
        } catch (const std::exception&) {
        }
      }
      out.push_back(v);
    }
    return out;
  }
};

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '"') {
      if (quoted && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else {
        quoted = !quoted;
      }
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

std::optional<Csv> ReadCsv(const fs::path& file) {
  std::error_code error;
  if (!fs::is_regular_file(file, error)) return std::nullopt;
  std::istringstream in(ReadWholeFile(file));
  Csv csv;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (csv.header.empty()) {
      csv.header = SplitCsvLine(line);
    } else {
      csv.rows.push_back(SplitCsvLine(line));
    }
  }
  if (csv.header.empty()) return std::nullopt;
  return csv;
}

fs::path Shown(const ResultFolder& folder) {
  return folder.display_path.empty() ? folder.path : folder.display_path;
}

// The result file as the reader knows it (under the shown path).
std::string ShownFile(const ResultFolder& folder) {
  return (Shown(folder) / folder.result_file.filename()).string();
}

std::string ProvenanceText(const json& result, const std::string& key) {
  const auto it = result.find("provenance");
  return it != result.end() && it->is_object() ? Text(*it, key) : "-";
}

TableCell StatusCell(const std::string& status, bool good) {
  return good ? TableCell::Pass(status) : TableCell::Fail(status);
}

// ---- identify -----------------------------------------------------------------------------------

void AddIdentifySections(report::HtmlReport& page, const ResultFolder& folder) {
  const json& r = folder.result;
  const json& quality = Need(folder, r, "quality", json::value_t::object);
  std::vector<std::pair<std::string, std::string>> summary = {
      {"status", Text(r, "status")},
      {"converged", Text(r, "converged")},
      {"optimizer termination", Text(r, "optimizer_termination")},
      {"data", Text(r, "data_file")},
      {"band", Text(r, "band")},
      {"measured output", Text(r, "measured_output")},
      {"points", Text(r, "num_points")},
      {"RMS magnitude error", Text(quality, "rms_magnitude_error_db") + " dB"},
      {"RMS phase error", Text(quality, "rms_phase_error_deg") + " deg"},
      {"largest magnitude error", Text(quality, "max_abs_magnitude_error_db") + " dB"},
      {"largest phase error", Text(quality, "max_abs_phase_error_deg") + " deg"}};
  if (const auto it = r.find("model_adequacy"); it != r.end() && it->is_object()) {
    summary.push_back({"model adequacy", Text(*it, "description")});
  }
  page.AddKeyValueList("fit", summary);

  Table parameters;
  parameters.title =
      "Identified parameters (sd: one standard deviation from the covariance of the fit; "
      "not identifiable: no finite sd)";
  parameters.headers = {"parameter", "value",     "sd",    "relative sd", "identifiable",
                        "at bound",  "lower",     "upper", "scale",       "initial"};
  for (const json& p : Need(folder, r, "parameters", json::value_t::array)) {
    const double relative = NumberOr(p, "relative_sd");
    const bool identifiable = p.value("identifiable", false);
    const bool at_bound = p.value("at_bound", false);
    parameters.rows.push_back(
        {Text(p, "name"), Text(p, "value"), Text(p, "sd", "n/a"),
         std::isfinite(relative) ? Number(100.0 * relative, 3) + " %" : "n/a",
         identifiable ? TableCell::Pass("yes") : TableCell::Fail("no"),
         at_bound ? TableCell::Fail("at bound") : TableCell("no"), Text(p, "lower"),
         Text(p, "upper"), Text(p, "scale"), Text(p, "initial")});
  }
  page.AddTable(parameters);

  if (const auto it = r.find("identifiability"); it != r.end() && it->is_array() && !it->empty()) {
    Table directions;
    directions.title =
        "Identifiability: each direction of the parameter space (log parameters), from the "
        "data Jacobian's singular values";
    directions.headers = {"combination", "verdict", "sd", "relative singular value",
                          "description"};
    for (const json& d : *it) {
      const bool determined = d.value("determined", false);
      directions.rows.push_back(
          {Text(d, "combination"),
           determined ? TableCell::Pass("determined") : TableCell::Fail("not determined"),
           Text(d, "sd"), Text(d, "relative_singular_value"), Text(d, "description")});
    }
    page.AddTable(directions);
  }
  if (const auto it = r.find("determined_combinations"); it != r.end() && it->is_array()) {
    std::string text;
    for (const json& c : *it) {
      text += (text.empty() ? "" : "; ") + (c.is_string() ? c.get<std::string>()
                                            : c.is_object() ? Text(c, "description", c.dump())
                                                            : c.dump());
    }
    page.AddParagraph("Determined combinations of parameters the data fix although the "
                      "parameters alone are not identifiable: " +
                      (text.empty() ? std::string("none") : text) + ".");
  }

  if (const std::optional<Csv> csv = ReadCsv(folder.path / "residuals.csv")) {
    const std::vector<double> f = csv->Numbers(csv->Column("frequency_hz"));
    const auto series = [&](const std::string& label, const std::string& column,
                            SeriesStyle style, bool unwrap) {
      std::vector<double> y = csv->Numbers(csv->Column(column));
      if (unwrap) y = report::UnwrapPhaseDeg(y);
      return Series{label, f, y, style};
    };
    Plot magnitude, phase, magnitude_error, phase_error;
    magnitude.title = "Data and fitted model: magnitude";
    phase.title = "Data and fitted model: phase";
    magnitude_error.title = "Fit residual: magnitude (model - data)";
    phase_error.title = "Fit residual: phase (model - data)";
    for (Plot* p : {&magnitude, &phase, &magnitude_error, &phase_error}) {
      p->x_label = "frequency [Hz]";
      p->x_scale = report::AxisScale::kLogarithmic;
    }
    magnitude.y_label = "magnitude [dB]";
    phase.y_label = "phase [deg]";
    magnitude_error.y_label = "magnitude error [dB]";
    phase_error.y_label = "phase error [deg]";
    // Model first (palette blue, a line), data second (orange points): both stay visible where
    // they coincide.
    magnitude.series = {series("fitted model", "model_magnitude_db", SeriesStyle::kLine, false),
                        series("data", "data_magnitude_db", SeriesStyle::kPoints, false)};
    phase.series = {series("fitted model", "model_phase_deg", SeriesStyle::kLine, true),
                    series("data", "data_phase_deg", SeriesStyle::kPoints, true)};
    magnitude_error.series = {
        series("magnitude error", "magnitude_error_db", SeriesStyle::kPoints, false)};
    phase_error.series = {series("phase error", "phase_error_deg", SeriesStyle::kPoints, false)};
    magnitude_error.horizontal_lines.push_back({"0", 0.0, report::LineStyle::kSolid, "#555555"});
    phase_error.horizontal_lines.push_back({"0", 0.0, report::LineStyle::kSolid, "#555555"});
    magnitude_error.caption = "From " + (Shown(folder) / "residuals.csv").string() +
                              "; a systematic trend against frequency means the model "
                              "structure misses something the noise level cannot explain.";
    page.AddPlotRow({magnitude, phase});
    page.AddPlotRow({magnitude_error, phase_error});
  } else {
    page.AddParagraph("No residuals.csv in " + Shown(folder).string() + ": no residual plots.");
  }
  if (const auto it = r.find("warnings"); it != r.end() && it->is_array()) {
    for (const json& w : *it) page.AddParagraph("Warning: " + (w.is_string() ? w.get<std::string>() : w.dump()));
  }
}

// ---- nonlinear verification ---------------------------------------------------------------------

void AddNonlinearTable(report::HtmlReport& page, const ResultFolder& folder, const json& nonlinear,
                       const std::vector<std::pair<std::string, const json*>>& cases, int level) {
  page.AddHeading(level, "Nonlinear verification");
  std::vector<std::pair<std::string, std::string>> settings = {
      {"status", Text(nonlinear, "status")},
      {"anti-windup of the weight states", Text(nonlinear, "anti_windup")}};
  if (!cases.empty()) {
    if (const auto it = cases.front().second->find("settings");
        it != cases.front().second->end() && it->is_object()) {
      settings.push_back({"command limit", Text(*it, "command_limit") + " V"});
      settings.push_back({"Coulomb friction", Text(*it, "coulomb_friction_n") + " N"});
      if (const auto between = it->find("friction_between"); between != it->end()) {
        settings.push_back({"friction between", between->dump()});
      }
      settings.push_back({"friction smoothing", Text(*it, "friction_smoothing_m_s") + " m/s"});
      settings.push_back({"encoder", Text(*it, "counts_per_metre") + " counts/m"});
      settings.push_back({"velocity feedback", Text(*it, "velocity")});
      settings.push_back({"substeps per servo period", Text(*it, "substeps")});
    }
  }
  page.AddKeyValueList("settings (" + ShownFile(folder) + ")", settings);
  Table table;
  table.title =
      "Step on the nonlinear plant (saturation, Coulomb friction, encoder quantization) with the "
      "sampled controller; the anti-windup columns rerun the same step with each choice";
  table.headers = {"case", "verdict", "settling time [s]", "overshoot [%]",
                   "steady-state error [mm]", "peak command [V]", "saturated samples",
                   "overshoot none / clamping / back-calc. [%]"};
  for (const auto& [label, c] : cases) {
    const json step = c->value("step", json::object());
    const double settling = NumberOr(step, "settling_time_absolute_s");
    std::string comparison;
    if (const auto it = c->find("anti_windup_comparison"); it != c->end() && it->is_object()) {
      for (const char* choice : {"none", "clamping", "back_calculation"}) {
        const auto one = it->find(choice);
        comparison += (comparison.empty() ? "" : " / ") +
                      (one != it->end() ? Number(100.0 * NumberOr(*one, "overshoot_fraction"), 3)
                                        : std::string("-"));
      }
    }
    const bool met = c->value("spec_met", false);
    table.rows.push_back(
        {label, (met ? TableCell::Pass("pass") : TableCell::Fail("fail")).WithHover(Text(*c, "message")),
         std::isfinite(settling) ? Number(settling) : "not settled",
         Number(100.0 * NumberOr(step, "overshoot_fraction"), 3),
         Number(1e3 * NumberOr(step, "steady_state_error_m"), 3),
         Number(NumberOr(step, "peak_command_v")), Text(*c, "saturated_samples"),
         comparison.empty() ? "-" : comparison});
  }
  page.AddTable(table);
}

// The nonlinear verification of a tune or evaluate result, if it has one.
void AddNonlinearSection(report::HtmlReport& page, const ResultFolder& folder, int level = 2) {
  const auto it = folder.result.find("nonlinear_verification");
  if (it == folder.result.end() || !it->is_object()) {
    page.AddParagraph("No nonlinear verification in " + ShownFile(folder) +
                      " (the run's config has no nonlinear section).");
    return;
  }
  const json& nonlinear = *it;
  std::vector<std::pair<std::string, const json*>> cases;
  const json& models = Need(folder, nonlinear, "models",
                            folder.kind == ResultFolderKind::kTune ? json::value_t::array
                                                                   : json::value_t::object);
  if (folder.kind == ResultFolderKind::kTune) {
    for (const json& m : models) cases.push_back({Text(m, "model"), &m});
  } else {
    for (const auto& [model, entry] : models.items()) {
      const auto designs = entry.find("designs");
      if (designs == entry.end() || !designs->is_object()) continue;
      for (const auto& [design, c] : designs->items()) cases.push_back({design + " @ " + model, &c});
    }
  }
  AddNonlinearTable(page, folder, nonlinear, cases, level);
}

// ---- tune ---------------------------------------------------------------------------------------

DesignParameters TunedDesign(const ResultFolder& folder, const std::string& label) {
  const json& r = folder.result;
  const json& design = Need(folder, r, "design", json::value_t::object);
  DesignParameters p;
  p.label = label;
  p.controller = Text(r, "controller", "frlq");
  std::map<std::string, double> values;
  for (const auto& [key, value] : design.items()) {
    if (value.is_number()) values[key] = value.get<double>();
  }
  if (p.controller == "pd") {
    p.pd.kp_per_m = NumberOr(design, "kp_per_m");
    p.pd.kd_per_m_s = NumberOr(design, "kd_per_m_s");
  } else {
    // The section types are in the run's config (provenance.config_text), not in the values.
    std::vector<SectionKind> kinds;
    const std::string config = ProvenanceText(r, "config_text");
    if (config != "-") {
      try {
        const YamlView root = YamlView::LoadString(config, folder.result_file.string() +
                                                               " provenance.config_text");
        kinds = DesignSpace::FromYaml(root.Required("design")).section_kinds();
      } catch (const InputError&) {
        kinds.clear();  // an older config: the first-order section only
      }
    }
    p.weights = WeightsFromValues(values, kinds);
  }
  if (const auto it = r.find("evaluations"); it != r.end() && it->is_array() && !it->empty()) {
    for (const json& k : (*it)[0].value("gain_K", json::array())) {
      if (k.is_number()) p.gain_K.push_back(k.get<double>());
    }
  }
  return p;
}

void AddDesignSections(report::HtmlReport& page, const std::vector<DesignParameters>& designs) {
  page.AddTable(DesignParameterTable(designs));
  page.AddTable(GainTable(designs));
  auto [magnitude, phase] = WeightResponsePlots(designs);
  if (!magnitude.series.empty()) page.AddPlotRow({magnitude, phase});
}

std::string SpecNote(const std::optional<Spec>& spec, const json& result) {
  return spec ? "Limits from " + Text(result, "problem") + "/spec.yaml."
              : "The problem's spec (" + Text(result, "problem") +
                    "/spec.yaml) did not load: verdicts as the result states them, limits "
                    "unknown.";
}

// The global verification of a tune result (verification in result.json, landscape.csv), if it
// has one: the verdict stated as result.json states it, and the landscape chart.
void AddVerificationSection(report::HtmlReport& page, const ResultFolder& folder) {
  const auto it = folder.result.find("verification");
  if (it == folder.result.end() || !it->is_object()) return;
  const json& v = *it;
  const std::string unit = Text(v, "objective_unit", "");
  page.AddHeading(2, "Global verification (sample of the design space)");
  page.AddKeyValueList(
      "verification",
      {{"verdict", Text(v, "verdict")},
       {"samples", Text(v, "samples") + " Latin-hypercube points (seed " + Text(v, "seed") +
                       "), " + Text(v, "feasible_samples") + " feasible, " +
                       Text(v, "non_finite_samples", "0") + " not evaluable (unstable or no "
                       "synthesis)"},
       {"feasible", "max constraint violation <= " + Text(v, "constraint_tolerance") +
                        " (the optimizer's tolerance)"},
       {"optimizer's objective", Text(v, "optimizer_objective_value") + " " + unit},
       {"best feasible sample", Text(v, "best_sample_objective_value", "none") + " " + unit},
       {"sample better by", std::isfinite(NumberOr(v, "relative_gap"))
                                ? Number(100.0 * NumberOr(v, "relative_gap"), 3) + " %"
                                : "-"},
       {"objective tolerance", Number(100.0 * NumberOr(v, "objective_tolerance"), 3) + " %"},
       {"landscape", [&v] {
          const json l = v.value("landscape", json());
          if (!l.is_object()) return std::string("none");
          return Text(l, "verdict") + ": " + Text(l, "feasible_points") +
                 " feasible grid points, best " + Text(l, "best_feasible_objective_value", "none") +
                 " " + Text(v, "objective_unit", "");
        }()}});
  if (Text(v, "verdict") == "sample_better") {
    page.AddParagraph(
        "Finding: a feasible sampled design is better than the optimizer's by more than the "
        "tolerance: the optimizer's design is not the global optimum of this design space (best "
        "sample: " + v.value("best_sample_design", json()).dump() + ").");
  }
  const auto landscape = v.find("landscape");
  if (landscape == v.end() || !landscape->is_object()) return;
  const std::optional<Csv> csv = ReadCsv(folder.path / "landscape.csv");
  const json variables = landscape->value("variables", json::array());
  const json scales = landscape->value("scales", json::array());
  if (!csv || !variables.is_array() || variables.size() != 2 || !variables[0].is_string() ||
      !variables[1].is_string()) {
    page.AddParagraph("No landscape.csv in " + Shown(folder).string() + ": no landscape chart.");
    return;
  }
  LandscapeGrid grid;
  grid.a_name = variables[0].get<std::string>();
  grid.b_name = variables[1].get<std::string>();
  grid.a_log = scales.size() == 2 && scales[0] == "log";
  grid.b_log = scales.size() == 2 && scales[1] == "log";
  grid.a = csv->Numbers(csv->Column(grid.a_name));
  grid.b = csv->Numbers(csv->Column(grid.b_name));
  grid.objective = csv->Numbers(csv->Column("objective_value"));
  for (double f : csv->Numbers(csv->Column("feasible"))) grid.feasible.push_back(f == 1.0);
  grid.objective_unit = unit;
  const json optimum = v.value("optimizer_design", json::object());
  grid.optimum_a = NumberOr(optimum, grid.a_name);
  grid.optimum_b = NumberOr(optimum, grid.b_name);
  grid.optimum_objective = NumberOr(v, "optimizer_objective_value");
  const json best = v.value("best_sample_design", json());
  if (best.is_object()) {
    grid.best_sample = {NumberOr(best, grid.a_name), NumberOr(best, grid.b_name)};
  }
  grid.points_per_axis = static_cast<int>(NumberOr(*landscape, "points_per_axis", 0));
  page.AddPlot(LandscapePlot(grid));
}

void AddTuneSections(report::HtmlReport& page, const ResultFolder& folder) {
  const json& r = folder.result;
  const json optimizer = r.value("optimizer", json::object());
  page.AddKeyValueList(
      "tuning", {{"status", Text(r, "status")},
                 {"message", Text(r, "message")},
                 {"controller", Text(r, "controller")},
                 {"objective", Text(r, "objective") + " = " + Text(r, "objective_value") + " " +
                                   Text(r, "objective_unit", "") + " (reference " +
                                   Text(r, "objective_reference") + ")"},
                 {"optimizer", Text(optimizer, "backend") + " " + Text(optimizer, "algorithm") +
                                   ": " + Text(optimizer, "termination") + ", " +
                                   Text(optimizer, "evaluations") + " evaluations, " +
                                   Text(optimizer, "wall_time_s") + " s"},
                 {"optimizer message", Text(optimizer, "message")}});
  const std::optional<Spec> spec = SpecOfResult(folder);
  std::vector<SpecMatrixRow> rows;
  const std::string label = Shown(folder).filename().string();
  for (const json& e : Need(folder, r, "evaluations", json::value_t::array)) {
    rows.push_back({label + " @ " + Text(e, "model"), e});
  }
  page.AddTable(SpecMatrix(rows, spec,
                           "Spec compliance of the tuned design on each truth model (hover a cell "
                           "for value, limit and margin). " + SpecNote(spec, r)));
  AddDesignSections(page, {TunedDesign(folder, label)});
  if (const auto it = r.find("worst_case"); it != r.end() && it->is_object()) {
    std::vector<std::pair<std::string, std::string>> worst;
    for (const auto& [key, value] : it->items()) worst.push_back({key, Text(*it, key)});
    page.AddKeyValueList("worst case over the truth models (units in the key names)", worst);
  }
  AddVerificationSection(page, folder);
  AddNonlinearSection(page, folder);
}

// ---- evaluate -----------------------------------------------------------------------------------

void AddStepPlots(report::HtmlReport& page, const ResultFolder& folder,
                  const std::optional<Spec>& spec,
                  const std::vector<std::pair<std::string, std::string>>& model_designs) {
  const std::optional<Csv> csv = ReadCsv(folder.path / "step_responses.csv");
  if (!csv) {
    page.AddParagraph("No step_responses.csv in " + Shown(folder).string() + ": no step plots.");
    return;
  }
  const std::vector<double> t = csv->Numbers(csv->Column("time_s"));
  std::map<std::string, std::pair<Plot, Plot>> per_model;
  for (const auto& [model, design] : model_designs) {
    const int column = csv->Column(model + "_" + design + "_position_m");
    if (column < 0) continue;
    auto& [step, error] = per_model[model];
    const std::vector<double> y = csv->Numbers(column);
    step.series.push_back({design, t, y});
    if (spec) {
      std::vector<double> e;
      for (double v : y) e.push_back(1e3 * (v - spec->travel_m));
      error.series.push_back({design, t, e});
    }
  }
  for (auto& [model, plots] : per_model) {
    auto& [step, error] = plots;
    step.title = "Step response on " + model;
    step.x_label = error.x_label = "time [s]";
    step.y_label = "position [m]";
    if (!spec) {
      page.AddPlot(step);
      continue;
    }
    const double horizon = t.empty() ? 1.0 : std::max(1.0, t.back());
    const double band_mm = 1e3 * spec->settling_band_m;
    step.bands.push_back(report::Band::Constant(
        "settling band", spec->settling_time_s, horizon, spec->travel_m - spec->settling_band_m,
        spec->travel_m + spec->settling_band_m));
    step.vertical_lines.push_back({"settling-time limit", spec->settling_time_s});
    error.title = "Tracking error on " + model + " (zoomed to ±" + Number(4.0 * band_mm) + " mm)";
    error.y_label = "error position - target [mm]";
    error.bands.push_back(report::Band::Constant("settling band ±" + Number(band_mm) + " mm after " +
                                                     Number(spec->settling_time_s) + " s",
                                                 spec->settling_time_s, horizon, -band_mm, band_mm));
    error.vertical_lines.push_back({"settling-time limit", spec->settling_time_s});
    error.y_range = report::AxisRange{-4.0 * band_mm, 4.0 * band_mm};
    // Explicit: Chart.js would otherwise fit x to the points inside the zoomed y range only.
    error.x_range = report::AxisRange{t.empty() ? 0.0 : t.front(), horizon};
    page.AddPlotRow({step, error});
  }
}

void AddEvaluateSections(report::HtmlReport& page, const ResultFolder& folder) {
  const json& r = folder.result;
  page.AddKeyValueList("evaluation", {{"status", Text(r, "status")},
                                      {"message", Text(r, "message")},
                                      {"design model", Text(r, "design_model")}});
  const std::optional<Spec> spec = SpecOfResult(folder);
  std::vector<SpecMatrixRow> rows;
  std::vector<DesignParameters> designs;
  std::vector<std::pair<std::string, std::string>> model_designs;
  for (const auto& [model, entry] : Need(folder, r, "models", json::value_t::object).items()) {
    const json& model_designs_json = Need(folder, entry, "designs", json::value_t::object);
    for (const auto& [name, d] : model_designs_json.items()) {
      const json& evaluation = Need(folder, d, "evaluation", json::value_t::object);
      rows.push_back({name + " @ " + model, evaluation});
      model_designs.push_back({model, name});
      bool known = false;
      for (const DesignParameters& p : designs) known = known || p.label == name;
      if (known) continue;
      DesignParameters p;
      p.label = name;
      const json values = d.value("values", json::object());
      p.controller = Text(d, "kind", "frlq");
      if (p.controller == "pd") {
        p.pd.kp_per_m = NumberOr(values, "kp_per_m");
        p.pd.kd_per_m_s = NumberOr(values, "kd_per_m_s");
      } else {
        p.weights = MakeFirstOrderWeights(NumberOr(values, "alpha_s"), NumberOr(values, "beta_s"),
                                     NumberOr(values, "r"), NumberOr(values, "q"));
      }
      for (const json& k : evaluation.value("gain_K", json::array())) {
        if (k.is_number()) p.gain_K.push_back(k.get<double>());
      }
      designs.push_back(std::move(p));
    }
  }
  page.AddTable(SpecMatrix(rows, spec,
                           "Spec compliance of every design on every model (hover a cell for "
                           "value, limit and margin). " + SpecNote(spec, r)));
  AddDesignSections(page, designs);
  AddStepPlots(page, folder, spec, model_designs);
  AddNonlinearSection(page, folder);
}

// ---- batch and run ------------------------------------------------------------------------------

void AddBatchSections(report::HtmlReport& page, const ResultFolder& folder) {
  const json& r = folder.result;
  page.AddKeyValueList("batch", {{"name", Text(r, "batch_name")},
                                 {"job kind", Text(r, "kind")},
                                 {"mode", Text(r, "mode")},
                                 {"jobs", Text(r, "jobs_total")},
                                 {"ran / reused", Text(r, "ran") + " / " + Text(r, "reused")},
                                 {"ok", Text(r, "ok")},
                                 {"failed", Text(r, "failed")},
                                 {"spec not met", Text(r, "spec_not_met")},
                                 {"wall time", Text(r, "wall_time_s") + " s"}});
  const std::optional<Csv> csv = ReadCsv(folder.path / "summary.csv");
  if (!csv) {
    page.AddParagraph("No summary.csv in " + Shown(folder).string() + ".");
    return;
  }
  Table table;
  table.title = "Jobs (" + (Shown(folder) / "summary.csv").string() + ")";
  table.headers = csv->header;
  for (const auto& row : csv->rows) {
    std::vector<TableCell> cells;
    for (std::size_t i = 0; i < csv->header.size(); ++i) {
      const std::string value = i < row.size() ? row[i] : "";
      const std::string& column = csv->header[i];
      if (column == "status") {
        cells.push_back(StatusCell(value, value == "ok"));
      } else if (column == "spec_met" && (value == "true" || value == "false")) {
        cells.push_back(StatusCell(value, value == "true"));
      } else {
        double v = 0.0;
        std::istringstream number(value);
        cells.push_back(number >> v && number.eof() ? Number(v, 5) : value);
      }
    }
    table.rows.push_back(std::move(cells));
  }
  page.AddTable(table);
}

void AddRunSections(report::HtmlReport& page, const ResultFolder& folder) {
  const json& r = folder.result;
  page.AddKeyValueList("run", {{"status", Text(r, "status")},
                               {"problem", Text(r, "problem")},
                               {"fit converged", Text(r, "fit_converged")},
                               {"every FRLQ design meets the spec", Text(r, "all_specs_met")},
                               {"tune status", Text(r, "tune_status")}});
  const std::optional<Spec> spec = SpecOfResult(folder);
  std::vector<SpecMatrixRow> rows;
  for (const json& d : Need(folder, r, "designs", json::value_t::array)) {
    rows.push_back({Text(d, "label"), d});
  }
  page.AddTable(SpecMatrix(rows, spec,
                           "Spec compliance of the run's designs on the calibrated truth model. " +
                               SpecNote(spec, r) + " The run's report.html has the plots."));
}

std::string Heading(const ResultFolder& folder) {
  const char* kind = folder.kind == ResultFolderKind::kIdentify   ? "Identification"
                     : folder.kind == ResultFolderKind::kTune     ? "Tuning"
                     : folder.kind == ResultFolderKind::kEvaluate ? "Evaluation"
                     : folder.kind == ResultFolderKind::kBatch    ? "Batch"
                                                                  : "Run";
  return std::string(kind) + ": " + Shown(folder).string();
}

}  // namespace

const char* ToString(ResultFolderKind kind) {
  switch (kind) {
    case ResultFolderKind::kIdentify: return "identify";
    case ResultFolderKind::kTune: return "tune";
    case ResultFolderKind::kEvaluate: return "evaluate";
    case ResultFolderKind::kBatch: return "batch";
    case ResultFolderKind::kRun: return "run";
  }
  return "unknown";
}

ResultFolder ReadResultFolder(const fs::path& path) {
  std::error_code error;
  if (!fs::exists(path, error)) {
    throw InputError(path.string(), "", "", "an existing result folder (it does not exist)");
  }
  if (!fs::is_directory(path, error)) {
    throw InputError(path.string(), "", "", "a result folder (this is a file, not a folder)");
  }
  if (!IsFrlqResultFolder(path)) {
    throw InputError(path.string(), "", "",
                     "one of frlq's result folders (with a " + std::string(kResultMarkerName) +
                         " marker, written by identify, tune, evaluate, batch or run); this "
                         "folder is not");
  }
  ResultFolder folder;
  folder.path = path;
  const auto read = [&](const char* name, ResultFolderKind kind) {
    folder.result_file = path / name;
    folder.kind = kind;
    folder.result = ReadJsonFile(folder.result_file);
    if (!folder.result.is_object()) {
      throw InputError(folder.result_file.string(), "", "", "a JSON object as frlq writes it");
    }
  };
  if (fs::is_regular_file(path / "fit.json", error)) {
    read("fit.json", ResultFolderKind::kIdentify);
  } else if (fs::is_regular_file(path / "result.json", error)) {
    read("result.json", ResultFolderKind::kTune);
    const std::string schema = folder.result.value("schema", std::string());
    if (schema == "frlq.evaluation_result") {
      folder.kind = ResultFolderKind::kEvaluate;
    } else if (schema != "frlq.tuning_result") {
      throw InputError(folder.result_file.string(), "schema", schema,
                       "frlq.tuning_result or frlq.evaluation_result");
    }
  } else if (fs::is_regular_file(path / "batch.json", error)) {
    read("batch.json", ResultFolderKind::kBatch);
  } else if (fs::is_regular_file(path / "run.json", error)) {
    read("run.json", ResultFolderKind::kRun);
  } else {
    throw InputError(path.string(), "", "",
                     "a result folder of identify (fit.json), tune or evaluate (result.json), "
                     "batch (batch.json) or run (run.json); this frlq result has none of them "
                     "(frf, excite and export results have no report sections)");
  }
  return folder;
}

std::optional<Spec> SpecOfResult(const ResultFolder& folder) {
  const auto it = folder.result.find("problem");
  if (it == folder.result.end() || !it->is_string()) return std::nullopt;
  try {
    return LoadSpec((fs::path(it->get<std::string>()) / "spec.yaml").string());
  } catch (const InputError&) {
    return std::nullopt;
  }
}

void AddResultFolderSections(report::HtmlReport& page, const ResultFolder& folder) {
  page.AddHeading(1, Heading(folder));
  switch (folder.kind) {
    case ResultFolderKind::kIdentify: AddIdentifySections(page, folder); break;
    case ResultFolderKind::kTune: AddTuneSections(page, folder); break;
    case ResultFolderKind::kEvaluate: AddEvaluateSections(page, folder); break;
    case ResultFolderKind::kBatch: AddBatchSections(page, folder); break;
    case ResultFolderKind::kRun: AddRunSections(page, folder); break;
  }
}

void AddFitAndNonlinearSections(report::HtmlReport& page, const ResultFolder& folder) {
  // Level 2: inside the spec report, whose own sections are level-2 headings.
  if (folder.kind == ResultFolderKind::kIdentify) {
    page.AddHeading(2, Heading(folder));
    AddIdentifySections(page, folder);
  } else if (folder.kind == ResultFolderKind::kTune ||
             folder.kind == ResultFolderKind::kEvaluate) {
    if (!folder.result.contains("nonlinear_verification")) return;
    page.AddHeading(2, "Nonlinear verification: " + Shown(folder).string());
    AddNonlinearSection(page, folder, 3);
  }
}

report::HtmlReport BuildResultReport(const std::vector<ResultFolder>& folders,
                                     const std::string& title) {
  report::HtmlReport page(title);
  Table overview;
  overview.title = "Result folders in this report (read as written; nothing was re-run)";
  overview.headers = {"folder", "kind", "status", "git commit", "date (UTC)", "command"};
  for (const ResultFolder& folder : folders) {
    const std::string status = Text(folder.result, "status", "-");
    const bool good = status == "ok" || status == "spec_met" || status == "completed" ||
                      status == "converged" ||
                      (folder.kind == ResultFolderKind::kBatch &&
                       NumberOr(folder.result, "failed", 1.0) == 0.0);
    overview.rows.push_back({Shown(folder).string(), ToString(folder.kind),
                             folder.kind == ResultFolderKind::kBatch
                                 ? StatusCell(Text(folder.result, "ok") + " ok / " +
                                                  Text(folder.result, "failed") + " failed",
                                              good)
                                 : StatusCell(status, good),
                             ProvenanceText(folder.result, "git_commit"),
                             ProvenanceText(folder.result, "date_utc"),
                             ProvenanceText(folder.result, "command_line")});
  }
  page.AddTable(overview);
  for (const ResultFolder& folder : folders) AddResultFolderSections(page, folder);
  return page;
}

std::string ResultReportRequest::output() const {
  if (!output_directory.empty() || folders.empty()) return output_directory;
  fs::path first(folders.front());
  while (!first.empty() && first.filename().empty()) first = first.parent_path();  // "dir/"
  return first.string() + "_report";
}

std::string WriteResultReport(const ResultReportRequest& request,
                              const std::string& command_line) {
  const OutputSource source{"command line", "--output"};
  if (request.folders.empty()) {
    throw InputError("command line", "DIR", "", "at least one result folder to report on");
  }
  const std::string output = request.output();
  const auto normal = [](const std::string& path) {
    return fs::weakly_canonical(fs::absolute(path)).lexically_normal();
  };
  for (std::size_t i = 0; i < request.folders.size(); ++i) {
    if (normal(request.folders[i]) == normal(output)) {
      throw InputError("command line", "--output", output,
                       "a folder other than the result folders the report reads (it would "
                       "replace " + request.folders[i] + ")");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (normal(request.folders[i]) == normal(request.folders[j])) {
        throw InputError("command line", "DIR", request.folders[i],
                         "each result folder once (given twice)");
      }
    }
  }
  std::error_code error;
  if (fs::is_directory(output, error) && IsFrlqResultFolder(output)) {
    bool previous_report = false;
    if (fs::is_regular_file(fs::path(output) / "report.json", error)) {
      try {
        previous_report = ReadJsonFile(fs::path(output) / "report.json").value("schema", "") ==
                          std::string("frlq.report");
      } catch (const InputError&) {
        previous_report = false;
      }
    }
    bool other_result = false;
    if (!previous_report) {
      for (const char* name :
           {"result.json", "fit.json", "batch.json", "run.json", "export.json", "frf.json"}) {
        other_result = other_result || fs::exists(fs::path(output) / name, error);
      }
    }
    if (other_result) {
      throw InputError("command line", "--output", output,
                       "a new folder or a previous output of frlq report; this folder holds "
                       "another command's result, which frlq report will not replace");
    }
  }
  const OutputLock lock = ReserveResultFolder(output, source);
  std::vector<ResultFolder> folders;
  for (const std::string& path : request.folders) folders.push_back(ReadResultFolder(path));

  std::string title = request.title;
  if (title.empty()) {
    title = "frlq report:";
    for (const ResultFolder& f : folders) title += " " + f.path.filename().string();
  }
  const report::HtmlReport page = BuildResultReport(folders, title);
  json sources = json::array();
  for (const ResultFolder& f : folders) {
    sources.push_back({{"path", f.path.string()},
                       {"kind", ToString(f.kind)},
                       {"file", f.result_file.string()},
                       {"schema", f.result.value("schema", json())},
                       {"git_commit", ProvenanceText(f.result, "git_commit")},
                       {"date_utc", ProvenanceText(f.result, "date_utc")}});
  }
  const json record{{"schema", "frlq.report"},
                    {"schema_version", kReportResultSchemaVersion},
                    {"title", title},
                    {"sources", sources},
                    {"plots", page.plot_count()},
                    {"provenance", Provenance::Now(command_line, "", "").ToJson()}};
  ResultDirectory directory(output, source);
  directory.Write("report.html", page.Render());
  directory.Write("report.json", record.dump(2) + "\n");
  directory.Commit();
  return (fs::path(output) / "report.html").string();
}

}  // namespace frlq
