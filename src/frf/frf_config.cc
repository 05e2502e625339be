#include "frf/frf_config.h"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/input_error.h"
#include "core/input_file.h"
#include "core/provenance.h"
#include "core/result_directory.h"
#include "core/yaml_view.h"
#include "frf/frf_report.h"
#include "frf/time_log.h"

namespace frlq::frf {
namespace {

std::string Number(double v, int digits = 17) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

// Sample rate of a log from its time column: uniform spacing required (1e-6 relative).
double RateFromTime(const Eigen::VectorXd& t, const std::string& file, const std::string& column) {
  const Eigen::Index n = t.size();
  const double dt = (t[n - 1] - t[0]) / (n - 1);
  if (!(dt > 0.0)) throw InputError(file, "column '" + column + "'", Number(dt), "increasing sample times");
  for (Eigen::Index k = 1; k < n; ++k) {
    if (std::abs(t[k] - t[k - 1] - dt) > 1e-6 * dt + 1e-9 * std::abs(t[k])) {
      throw InputError(file, "column '" + column + "', sample " + std::to_string(k + 1),
                       Number(t[k] - t[k - 1]),
                       "uniform sampling (spacing " + Number(dt) + " s; resample the log or give sample_rate_hz)");
    }
  }
  return 1.0 / dt;
}

}  // namespace

FrfConfig ParseFrfConfig(const std::string& text, const std::string& label) {
  const YamlView root = YamlView::LoadString(text, label);
  if (!root.IsMap()) root.Fail("a map of frf settings");
  root.CheckKeys({"output_directory", "logs", "sample_rate_hz", "columns", "method", "estimator",
                  "welch", "periodic", "band_hz", "confidence_level", "hold_correction"});
  FrfConfig c;
  c.config_path = label;
  c.config_text = text;
  c.output_directory = root.Required("output_directory").AsString();
  if (c.output_directory.empty()) root.Required("output_directory").Fail("a folder path");
  const YamlView logs = root.Required("logs");
  for (const auto& e : logs.Elements()) c.logs.push_back(e.AsString());
  if (c.logs.empty()) logs.Fail("a non-empty list of log files");
  if (const auto fs = root.Optional("sample_rate_hz")) c.sample_rate_hz = fs->AsPositiveDouble();
  const YamlView columns = root.Required("columns");
  columns.CheckKeys({"time", "reference", "input", "output"});
  c.time_column = columns.GetString("time", "");
  c.reference_column = columns.GetString("reference", "");
  c.input_column = columns.Required("input").AsString();
  c.output_column = columns.Required("output").AsString();
  if (!c.sample_rate_hz && c.time_column.empty()) {
    columns.Fail("columns.time (or a top-level sample_rate_hz)");
  }
  const std::string method = root.Optional("method") ? root.Required("method").AsChoice({"welch", "periodic"}) : "welch";
  c.periodic = method == "periodic";
  if (const auto estimator = root.Optional("estimator")) {
    if (c.periodic) estimator->Fail("no estimator for method: periodic (its mean ratio is the indirect estimate)");
    const std::string e = estimator->AsChoice({"h1", "h2", "indirect"});
    c.estimator = e == "h1" ? FrfEstimator::kH1 : e == "h2" ? FrfEstimator::kH2 : FrfEstimator::kIndirect;
    if (c.estimator == FrfEstimator::kIndirect && c.reference_column.empty()) {
      estimator->Fail("columns.reference (the excitation) for the indirect estimate");
    }
  }
  if (c.periodic) c.estimator = FrfEstimator::kPeriodic;
  if (const auto welch = root.Optional("welch")) {
    if (c.periodic) welch->Fail("no welch settings for method: periodic");
    welch->CheckKeys({"segment_samples", "overlap_fraction", "window", "detrend"});
    if (const auto n = welch->Optional("segment_samples")) {
      c.segment_samples = n->AsInt();
      if (c.segment_samples < 8 || c.segment_samples > (1 << 22)) n->Fail("8 to 4194304 samples");
    }
    if (const auto o = welch->Optional("overlap_fraction")) {
      c.overlap_fraction = o->AsNonNegativeDouble();
      if (c.overlap_fraction >= 1.0) o->Fail("a fraction in [0, 1)");
    }
    if (const auto w = welch->Optional("window")) {
      c.window = *WindowKindFromString(w->AsChoice({"hann", "hamming", "blackman", "flattop", "rectangular"}));
    }
    if (const auto d = welch->Optional("detrend")) {
      c.detrend = d->AsChoice({"constant", "none"}) == "constant" ? Detrend::kConstant : Detrend::kNone;
    }
  }
  if (const auto periodic = root.Optional("periodic")) {
    if (!c.periodic) periodic->Fail("no periodic settings for method: welch");
    periodic->CheckKeys({"excitation_description", "period_samples", "transient_periods"});
    c.excitation_description = periodic->GetString("excitation_description", "");
    if (const auto n = periodic->Optional("period_samples")) {
      c.period_samples = n->AsInt();
      if (c.period_samples < 4) n->Fail("at least 4 samples");
    }
    if (const auto t = periodic->Optional("transient_periods")) {
      c.transient_periods = t->AsInt();
      if (c.transient_periods < 0) t->Fail("a whole number >= 0");
    }
  }
  if (c.periodic && c.excitation_description.empty() && c.period_samples == 0) {
    root.Fail("periodic.excitation_description or periodic.period_samples for method: periodic");
  }
  if (const auto band = root.Optional("band_hz")) {
    const std::vector<double> b = band->AsDoubleVector();
    if (b.size() != 2 || !(b[0] >= 0.0) || !(b[1] > b[0])) band->Fail("[lower, upper] in Hz, 0 <= lower < upper");
    c.band_min_hz = b[0];
    c.band_max_hz = b[1];
  }
  if (const auto level = root.Optional("confidence_level")) {
    c.confidence_level = level->AsPositiveDouble();
    if (c.confidence_level >= 1.0) level->Fail("a level in (0, 1), e.g. 0.95");
  }
  if (const auto hold = root.Optional("hold_correction")) {
    c.zoh_correction = hold->AsChoice({"none", "zoh"}) == "zoh";
  }
  return c;
}

FrfConfig LoadFrfConfig(const std::string& path) {
  return ParseFrfConfig(ReadInputFile(path, InputFileKind::kConfig), path);
}

std::string FormatFrfCsv(const FrfEstimate& e, const std::string& comment) {
  std::ostringstream s;
  s << std::setprecision(12);
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) s << "# " << line << "\n";
  const bool periodic = e.noise_sd.size() == e.size();
  s << "frequency_hz,real,imag,weight,coherence_gamma2,sd_abs,ci_radius_abs";
  if (periodic) s << ",noise_sd_abs,nonlinear_sd_abs";
  s << "\n";
  const Eigen::VectorXd w = e.LogWeights();
  for (Eigen::Index i = 0; i < e.size(); ++i) {
    s << e.frequency_hz[i] << "," << e.response[i].real() << "," << e.response[i].imag() << ","
      << w[i] << "," << e.coherence[i] << "," << e.sd[i] << "," << e.ci_radius[i];
    if (periodic) s << "," << e.noise_sd[i] << "," << e.nonlinear_sd[i];
    s << "\n";
  }
  return s.str();
}

FrfOutcome RunFrf(const FrfConfig& config, const std::string& command_line) {
  std::vector<std::string> names = {config.input_column, config.output_column};
  if (!config.reference_column.empty()) names.push_back(config.reference_column);
  if (!config.time_column.empty()) names.push_back(config.time_column);
  std::vector<TimeLog> logs;
  double rate = config.sample_rate_hz.value_or(0.0);
  for (std::size_t i = 0; i < config.logs.size(); ++i) {
    logs.push_back(ReadTimeLog(config.logs[i], names, config.config_path, "columns"));
    if (!config.sample_rate_hz) {
      const double r = RateFromTime(logs.back().columns.at(config.time_column), config.logs[i], config.time_column);
      if (i > 0 && std::abs(r - rate) > 1e-6 * rate) {
        throw InputError(config.logs[i], "column '" + config.time_column + "'", Number(r) + " Hz",
                         "the sample rate of " + config.logs[0] + " (" + Number(rate) + " Hz)");
      }
      rate = r;
    }
  }
  FrfOutcome out;
  nlohmann::json settings;
  if (config.periodic) {
    PeriodicOptions o;
    o.sample_rate_hz = rate;
    o.period_samples = config.period_samples;
    o.transient_periods = config.transient_periods;
    o.confidence_level = config.confidence_level;
    o.band_min_hz = config.band_min_hz;
    o.band_max_hz = config.band_max_hz;
    if (!config.excitation_description.empty()) {
      const std::string& path = config.excitation_description;
      nlohmann::json d;
      try {
        d = nlohmann::json::parse(ReadInputFile(path, InputFileKind::kConfig));
      } catch (const nlohmann::json::exception& e) {
        throw InputError(path, "", "", std::string("an excitation description (JSON): ") + e.what());
      }
      if (!d.is_object() || d.value("schema", "") != "frlq.excitation" || !d.contains("period_samples") ||
          !d["period_samples"].is_number_integer() || !d.contains("excited_bins") ||
          !d.contains("sample_rate_hz") || !d["sample_rate_hz"].is_number()) {
        throw InputError(path, "", "", "an excitation.json written by frlq excite (schema frlq.excitation)");
      }
      const double described_rate = d["sample_rate_hz"].get<double>();
      if (std::abs(described_rate - rate) > 1e-6 * rate) {
        throw InputError(path, "sample_rate_hz", Number(described_rate),
                         "the logs' sample rate " + Number(rate) + " Hz");
      }
      const int n = d["period_samples"].get<int>();
      if (config.period_samples != 0 && config.period_samples != n) {
        throw InputError(config.config_path, "periodic.period_samples", std::to_string(config.period_samples),
                         "the description's period_samples " + std::to_string(n) + " (or leave it out)");
      }
      o.period_samples = n;
      for (const auto& b : d["excited_bins"]) o.excited_bins.push_back(b.get<int>());
    }
    std::string error;
    if (!o.IsValid(&error)) throw InputError(config.config_path, "periodic", "", "valid settings (" + error + ")");
    std::vector<PeriodicRecord> records;
    for (std::size_t i = 0; i < logs.size(); ++i) {
      PeriodicRecord rec;
      rec.u = logs[i].columns.at(config.input_column);
      rec.y = logs[i].columns.at(config.output_column);
      if (!config.reference_column.empty()) rec.r = logs[i].columns.at(config.reference_column);
      const Eigen::Index skip = static_cast<Eigen::Index>(o.transient_periods) * o.period_samples;
      if (rec.u.size() < skip + 2 * static_cast<Eigen::Index>(o.period_samples)) {
        throw InputError(config.logs[i], "", std::to_string(rec.u.size()) + " samples",
                         "at least " + std::to_string(o.transient_periods + 2) + " periods of " +
                             std::to_string(o.period_samples) + " samples (transient + 2)");
      }
      records.push_back(std::move(rec));
    }
    out.estimate = EstimateFrfPeriodic(records, o);
    settings = {{"period_samples", o.period_samples}, {"transient_periods", o.transient_periods},
                {"excited_bins", o.excited_bins.size()}};
  } else {
    FrfOptions o;
    o.welch.sample_rate_hz = rate;
    o.welch.segment_samples = config.segment_samples;
    o.welch.overlap_samples = static_cast<int>(std::floor(config.overlap_fraction * config.segment_samples));
    o.welch.window = config.window;
    o.welch.detrend = config.detrend;
    o.confidence_level = config.confidence_level;
    o.band_min_hz = config.band_min_hz;
    o.band_max_hz = config.band_max_hz;
    // Several logs: concatenated segment lists are what Welch averages; spectra of each log are
    // computed separately and averaged with their segment counts as weights.
    if (logs.size() > 1) {
      throw InputError(config.config_path, "logs", std::to_string(logs.size()) + " logs",
                       "one log for method: welch (concatenate experiments, or use method: periodic)");
    }
    const TimeLog& log = logs[0];
    if (log.samples() < config.segment_samples) {
      throw InputError(config.logs[0], "", std::to_string(log.samples()) + " samples",
                       "at least welch.segment_samples = " + std::to_string(config.segment_samples));
    }
    const Eigen::VectorXd& u = log.columns.at(config.input_column);
    const Eigen::VectorXd& y = log.columns.at(config.output_column);
    if (config.estimator == FrfEstimator::kIndirect) {
      out.estimate = EstimateFrfIndirect(log.columns.at(config.reference_column), u, y, o);
    } else {
      out.estimate = EstimateFrf(u, y, config.estimator, o);
    }
    settings = {{"segment_samples", o.welch.segment_samples}, {"overlap_samples", o.welch.overlap_samples},
                {"window", ToString(o.welch.window)},
                {"detrend", o.welch.detrend == Detrend::kConstant ? "constant" : "none"}};
  }
  if (config.zoh_correction) out.estimate = RemoveZeroOrderHold(std::move(out.estimate), rate);
  const FrfEstimate& e = out.estimate;
  if (e.size() < 2) {
    throw InputError(config.config_path, "band_hz", "", "a band holding at least 2 estimated frequencies (got " +
                                                            std::to_string(e.size()) + ")");
  }

  Provenance provenance = Provenance::Now(command_line, config.config_path, config.config_text);
  nlohmann::json j;
  j["schema"] = "frlq.frf_estimate";
  j["schema_version"] = 1;
  j["status"] = ToString(e.status);
  j["estimator"] = ToString(e.estimator);
  j["input_column"] = config.input_column;
  j["output_column"] = config.output_column;
  j["reference_column"] = config.reference_column;
  j["logs"] = config.logs;
  j["sample_rate_hz"] = rate;
  j["settings"] = settings;
  j["confidence_level"] = e.confidence_level;
  j["hold_correction"] = config.zoh_correction ? "zoh" : "none";
  j["averages"] = e.averages;
  j["degrees_of_freedom"] = e.degrees_of_freedom;
  j["points"] = e.size();
  j["dropped_bins"] = e.dropped_bins;
  j["frequency_min_hz"] = e.frequency_hz[0];
  j["frequency_max_hz"] = e.frequency_hz[e.size() - 1];
  j["median_coherence_gamma2"] = [&] {
    std::vector<double> c(e.coherence.data(), e.coherence.data() + e.size());
    std::nth_element(c.begin(), c.begin() + c.size() / 2, c.end());
    return c[c.size() / 2];
  }();
  if (std::isfinite(e.nonexcited_power_to_noise)) j["nonexcited_power_to_noise"] = e.nonexcited_power_to_noise;
  if (e.noise_sd.size() == e.size()) {
    j["median_relative_noise_sd"] = [&] {
      std::vector<double> r(e.size());
      for (Eigen::Index i = 0; i < e.size(); ++i) r[i] = e.noise_sd[i] / std::abs(e.response[i]);
      std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
      return r[r.size() / 2];
    }();
    j["median_relative_nonlinear_sd"] = [&] {
      std::vector<double> r(e.size());
      for (Eigen::Index i = 0; i < e.size(); ++i) r[i] = e.nonlinear_sd[i] / std::abs(e.response[i]);
      std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
      return r[r.size() / 2];
    }();
  }
  j["files"] = {{"frf.csv", "frequency_hz, real, imag, weight (1/sd of ln|H|), coherence_gamma2, sd_abs, ci_radius_abs[, noise_sd_abs, nonlinear_sd_abs]"}};
  j["provenance"] = provenance.ToJson();
  out.summary_text = e.BriefReport() + "\n";
  const std::string comment = "frlq frf: " + std::string(ToString(e.estimator)) + " estimate from " +
                              std::to_string(config.logs.size()) + " log(s), " + config.input_column + " -> " +
                              config.output_column + "; confidence " + Number(e.confidence_level, 3) +
                              "\nweight = 1/sd(ln|H|) for frlq identify; sd_abs and ci_radius_abs in response units";
  ResultDirectory directory(std::filesystem::path(config.output_directory), {config.config_path, "output_directory"});
  directory.Write("frf.csv", FormatFrfCsv(e, comment));
  directory.Write("frf.json", j.dump(2) + "\n");
  directory.Write("summary.txt", out.summary_text);
  directory.Write("provenance.json", provenance.ToJson().dump(2) + "\n");
  FrfReportInputs report;
  report.title = "frlq frf: " + config.output_column + " / " + config.input_column;
  report.input_label = config.input_column;
  report.output_label = config.output_column;
  report.run = {{"tool", provenance.tool + " " + provenance.version},
                {"git commit", provenance.git_commit},
                {"date (UTC)", provenance.date_utc},
                {"command", provenance.command_line},
                {"sample rate [Hz]", Number(rate)},
                {"hold correction", config.zoh_correction ? "zoh" : "none"}};
  report.config_path = config.config_path;
  report.config_text = config.config_text;
  directory.Write("report.html", RenderFrfReport(e, report));
  directory.Commit();
  out.result_directory = config.output_directory;
  return out;
}

}  // namespace frlq::frf
