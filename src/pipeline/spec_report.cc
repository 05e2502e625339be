#include "pipeline/spec_report.h"

#include <cmath>
#include <complex>
#include <cstdio>

#include "control/closed_loop.h"
#include "control/design_evaluation_json.h"
#include "control/controller.h"
#include "control/margins.h"
#include "core/input_error.h"
#include "linear/frequency_response.h"
#include "linear/simulation.h"
#include "pipeline/design_summary.h"
#include "pipeline/spec_matrix.h"
#include "report/continuous_phase.h"
#include "report/html_text.h"

namespace frlq {
namespace {

using report::AxisScale;
using report::Band;
using report::HorizontalLine;
using report::Plot;
using report::Series;
using report::SeriesStyle;
using report::Table;
using report::TableCell;
using report::VerticalLine;

std::string Number(double value, int digits = 4) {
  return report::FormatSignificant(value, digits);
}

std::vector<double> ToStd(const Eigen::VectorXd& v, double scale = 1.0) {
  std::vector<double> out(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<std::size_t>(i)] = scale * v[i];
  return out;
}

// The performance output's name for axis labels.
std::string PerformanceName(const SpecReportInputs& in) {
  const FeedbackSignals& s = in.evaluation_options.signals;
  if (!s.performance_output.empty()) return s.performance_output;
  return s.position_output.empty() ? "position" : s.position_output;
}

Table SpecTable(const SpecReportInputs& in) {
  std::vector<SpecMatrixRow> rows;
  for (const ReportDesign& d : in.designs) rows.push_back({d.label, ToJson(d.evaluation)});
  Spec spec = in.spec;
  spec.phase_margin_deg_min = in.phase_margin_deg_min;
  spec.gain_margin_db_min = in.gain_margin_db_min;
  std::string title =
      "Spec compliance on the truth model: one verdict per design and item (hover a cell for "
      "value, limit and margin; margin = distance to the limit, positive is inside). Settling "
      "into ±" + Number(1e3 * in.spec.settling_band_m) + " mm";
  if (std::isfinite(in.evaluation_options.disturbance_frequency_rad_s) &&
      in.evaluation_options.position_disturbance_amplitude_m > 0.0) {
    title += "; feedback disturbance = steady-state response to the " +
             Number(in.evaluation_options.disturbance_frequency_rad_s) +
             " rad/s feedback-disturbance test";
  }
  return SpecMatrix(rows, spec, title + ".");
}

std::vector<DesignParameters> Parameters(const SpecReportInputs& in) {
  std::vector<DesignParameters> out;
  for (const ReportDesign& d : in.designs) {
    DesignParameters p;
    p.label = d.label;
    p.controller = d.evaluation.controller_kind == "pd" ? "pd" : "frlq";
    p.weights = d.evaluation.weights;
    p.pd = d.evaluation.pd;
    for (Eigen::Index i = 0; i < d.evaluation.K.size(); ++i) p.gain_K.push_back(d.evaluation.K[i]);
    out.push_back(std::move(p));
  }
  return out;
}

Plot StepPlot(const SpecReportInputs& in) {
  Plot plot;
  plot.title = "Step response of " + Number(in.spec.travel_m) + " m on the truth model";
  plot.x_label = "time [s]";
  plot.y_label = PerformanceName(in) + " [m]";
  double horizon = 0.0;
  for (const ReportDesign& d : in.designs) {
    const DesignEvaluation& e = d.evaluation;
    if (e.time_s.size() == 0) continue;
    horizon = std::max(horizon, e.time_s[e.time_s.size() - 1]);
    plot.series.push_back(Series{d.label, ToStd(e.time_s), ToStd(e.position_m)});
  }
  const double travel = in.spec.travel_m;
  plot.bands.push_back(Band::Constant("settling band ±" + Number(1e3 * in.spec.settling_band_m) +
                                          " mm after " + Number(in.spec.settling_time_s) + " s",
                                      in.spec.settling_time_s, std::max(horizon, 1.0),
                                      travel - in.spec.settling_band_m,
                                      travel + in.spec.settling_band_m));
  plot.horizontal_lines.push_back(
      HorizontalLine{"overshoot limit " + Number(100 * in.spec.overshoot_fraction_max) + " %",
                     travel * (1.0 + in.spec.overshoot_fraction_max)});
  plot.vertical_lines.push_back(VerticalLine{"settling-time limit", in.spec.settling_time_s});
  plot.caption =
      "Sampled-data loop (controller at the servo rate, exact ZOH plant). The shaded "
      "envelope is the spec: inside the band from the settling-time limit on, below "
      "the overshoot line throughout.";
  return plot;
}

// The step's tracking error against the settling band, zoomed so that the band (a few mm on a
// travel of tens of cm) is visible: the settling verdict is read off this plot.
Plot TrackingErrorPlot(const SpecReportInputs& in) {
  Plot plot;
  const double band_mm = 1e3 * in.spec.settling_band_m;
  plot.title = "Tracking error near the target (zoomed to ±" + Number(4.0 * band_mm) + " mm)";
  plot.x_label = "time [s]";
  plot.y_label = "error " + PerformanceName(in) + " - target [mm]";
  double horizon = 0.0;
  for (const ReportDesign& d : in.designs) {
    const DesignEvaluation& e = d.evaluation;
    if (e.time_s.size() == 0) continue;
    horizon = std::max(horizon, e.time_s[e.time_s.size() - 1]);
    Series s{d.label, ToStd(e.time_s), {}};
    for (Eigen::Index i = 0; i < e.position_m.size(); ++i) {
      s.y.push_back(1e3 * (e.position_m[i] - in.spec.travel_m));
    }
    plot.series.push_back(std::move(s));
  }
  plot.bands.push_back(Band::Constant("settling band ±" + Number(band_mm) + " mm after " +
                                          Number(in.spec.settling_time_s) + " s",
                                      in.spec.settling_time_s, std::max(horizon, 1.0), -band_mm,
                                      band_mm));
  plot.vertical_lines.push_back(VerticalLine{"settling-time limit", in.spec.settling_time_s});
  plot.y_range = report::AxisRange{-4.0 * band_mm, 4.0 * band_mm};
  // Explicit: Chart.js would otherwise fit x to the points inside the zoomed y range only.
  plot.x_range = report::AxisRange{0.0, std::max(horizon, 1.0)};
  plot.caption = "A design settles in time when its error stays inside the shaded band from the "
                 "settling-time limit on (curves leave the plot while still far from the target).";
  return plot;
}

Plot CommandPlot(const SpecReportInputs& in) {
  Plot plot;
  plot.title = "Command during the step";
  plot.x_label = "time [s]";
  plot.y_label = "command u [V]";
  for (const ReportDesign& d : in.designs) {
    const DesignEvaluation& e = d.evaluation;
    if (e.time_s.size() == 0) continue;
    plot.series.push_back(Series{d.label, ToStd(e.time_s), ToStd(e.command)});
  }
  if (in.spec.command_limit_v) {
    plot.horizontal_lines.push_back(HorizontalLine{"+limit", *in.spec.command_limit_v});
    plot.horizontal_lines.push_back(HorizontalLine{"-limit", -*in.spec.command_limit_v});
  }
  return plot;
}

// Step plus the problem's position-measurement disturbance test (spec.yaml disturbances).
Plot DisturbancePlot(const SpecReportInputs& in) {
  Plot plot;
  plot.title =
      "Step with a " +
      Number(in.evaluation_options.position_disturbance_amplitude_m * in.spec.counts_per_metre) +
      "-count sinusoid at " + Number(in.evaluation_options.disturbance_frequency_rad_s) +
      " rad/s added to the position feedback";
  plot.x_label = "time [s]";
  plot.y_label = PerformanceName(in) + " [counts]";
  const double T = 1.0 / in.evaluation_options.servo_rate_hz;
  const Eigen::Index n = static_cast<Eigen::Index>(std::floor(3.0 / T)) + 1;
  for (const ReportDesign& d : in.designs) {
    const DesignEvaluation& e = d.evaluation;
    if (!e.evaluated()) continue;
    const StateSpace controller = DiscretizeController(
        e.controller, in.evaluation_options.servo_rate_hz, in.evaluation_options.discretization);
    const ClosedLoop loop = CloseLoop(in.truth_plant, controller, in.evaluation_options.signals);
    Eigen::MatrixXd inputs = Eigen::MatrixXd::Zero(loop.system.num_inputs(), n);
    inputs.row(ClosedLoopPorts::kReference).setConstant(in.spec.travel_m);
    inputs.row(ClosedLoopPorts::kPositionDisturbance) =
        SinusoidSamples(in.evaluation_options.position_disturbance_amplitude_m,
                        in.evaluation_options.disturbance_frequency_rad_s, 0.0, T, n)
            .transpose();
    const SimulationResult sim = SimulateInputSequence(loop.system, inputs, T);
    plot.series.push_back(Series{
        d.label, ToStd(sim.time_s),
        ToStd(sim.outputs.row(ClosedLoopPorts::kPosition).transpose(), in.spec.counts_per_metre)});
  }
  plot.caption = "Steady-state amplitudes are in the spec table. " +
                 Number(in.spec.counts_per_metre, 6) + " counts = 1 m (the problem's spec).";
  return plot;
}

// Command-to-output response with a continuous phase (report/continuous_phase.h): the grid is
// refined wherever the phase turns fast, and the lightly damped poles' centre and half-power
// frequencies are grid points, so resonances and anti-resonances draw without wrap jumps.
report::FrequencyResponseCurve ContinuousModelResponse(const StateSpace& system,
                                                       Eigen::Index output,
                                                       const std::vector<double>& frequency_hz) {
  const FrequencyResponseEvaluator evaluator(system);
  std::vector<double> critical_hz;
  const Eigen::VectorXcd poles = system.A.eigenvalues();
  for (const std::complex<double>& p : poles) {
    if (p.imag() <= 0.0 || std::abs(p) == 0.0) continue;
    if (-p.real() / std::abs(p) > 0.7) continue;  // well damped: no fast turn
    for (double w : {p.imag() - std::abs(p.real()), p.imag(), p.imag() + std::abs(p.real())}) {
      critical_hz.push_back(w / (2.0 * M_PI));
    }
  }
  return report::ContinuousFrequencyResponse(
      [&](double f) { return evaluator.Evaluate(2.0 * M_PI * f)(output, 0); }, frequency_hz, {},
      critical_hz);
}

std::pair<Plot, Plot> BodePlots(const SpecReportInputs& in) {
  Plot magnitude, phase;
  magnitude.title = "Open-loop frequency response, command to " + in.measured_output;
  magnitude.x_label = phase.x_label = "frequency [Hz]";
  magnitude.y_label = "magnitude [dB re 1 m/V]";
  phase.title = "Phase";
  phase.y_label = "phase [deg]";
  magnitude.x_scale = phase.x_scale = AxisScale::kLogarithmic;
  const std::vector<double> frequency_hz = ToStd(LogSpace(0.05, 2000.0, 600));
  const auto add = [&](const std::string& label, const StateSpace& system, Eigen::Index output,
                       SeriesStyle style) {
    const report::FrequencyResponseCurve curve = ContinuousModelResponse(system, output, frequency_hz);
    magnitude.series.push_back(Series{label, curve.frequency, curve.magnitude_db, style});
    phase.series.push_back(Series{label, curve.frequency, curve.phase_deg, style});
  };
  add("design model", in.design_model, 0, SeriesStyle::kDashed);
  if (in.raw_truth_plant.num_states() > 0) {
    add("truth model, nominal parameters", in.raw_truth_plant,
        in.raw_truth_plant.OutputIndex(in.measured_output), SeriesStyle::kLine);
  }
  add("truth model, calibrated (fit)", in.truth_plant,
      in.truth_plant.OutputIndex(in.measured_output), SeriesStyle::kLine);
  if (in.measured) {
    Series mag{"measured data (" + in.measured->source_file + ")", {}, {}, SeriesStyle::kPoints};
    Series ph = mag;
    for (std::size_t i = 0; i < in.measured->size(); ++i) {
      const double f = in.measured->omega_rad_s[i] / (2.0 * M_PI);
      mag.x.push_back(f);
      ph.x.push_back(f);
      mag.y.push_back(20.0 * std::log10(std::abs(in.measured->response[i])));
      ph.y.push_back(in.measured->phase_unwrapped_rad[i] * 180.0 / M_PI);
    }
    magnitude.series.push_back(mag);
    phase.series.push_back(ph);
  }
  return {magnitude, phase};
}

std::pair<Plot, Plot> LoopPlots(const SpecReportInputs& in) {
  Plot loop, sensitivity;
  loop.title = "Loop gain |L| at the plant input (truth model)";
  loop.x_label = sensitivity.x_label = "frequency [rad/s]";
  loop.y_label = "|L| [dB]";
  sensitivity.title = "Input sensitivity |S| = |1/(1 + L)|";
  sensitivity.y_label = "|S| [dB]";
  loop.x_scale = sensitivity.x_scale = AxisScale::kLogarithmic;
  MarginOptions grid_options;
  grid_options.num_points = 800;
  const double T = 1.0 / in.evaluation_options.servo_rate_hz;
  const Eigen::VectorXd omega = MarginFrequencyGrid(grid_options, T);
  for (const ReportDesign& d : in.designs) {
    const DesignEvaluation& e = d.evaluation;
    if (!e.evaluated()) continue;
    const StateSpace controller = DiscretizeController(
        e.controller, in.evaluation_options.servo_rate_hz, in.evaluation_options.discretization);
    const Eigen::VectorXcd L =
        LoopGainAtPlantInput(in.truth_plant, controller, in.evaluation_options.signals, omega);
    Series l{d.label, ToStd(omega), {}}, s{d.label, ToStd(omega), {}};
    for (Eigen::Index i = 0; i < L.size(); ++i) {
      l.y.push_back(20.0 * std::log10(std::abs(L[i])));
      s.y.push_back(-20.0 * std::log10(std::abs(1.0 + L[i])));
    }
    loop.series.push_back(l);
    sensitivity.series.push_back(s);
    if (e.margins && std::isfinite(e.margins->gain_crossover_rad_s)) {
      loop.vertical_lines.push_back(
          VerticalLine{d.label + ": crossover, PM " + Number(e.margins->phase_margin_deg, 3) +
                           " deg, GM " + Number(e.margins->gain_margin_db, 3) + " dB",
                       e.margins->gain_crossover_rad_s});
    }
  }
  loop.horizontal_lines.push_back(HorizontalLine{"0 dB", 0.0});
  sensitivity.horizontal_lines.push_back(HorizontalLine{"6 dB (|S| = 2)", 20.0 * std::log10(2.0)});
  return {loop, sensitivity};
}

}  // namespace

report::HtmlReport BuildSpecReport(const SpecReportInputs& in) {
  report::HtmlReport page(in.title);
  if (!in.summary.empty()) page.AddParagraph(in.summary);
  page.AddTable(SpecTable(in));
  page.AddHeading(2, "Designs");
  const std::vector<DesignParameters> parameters = Parameters(in);
  page.AddTable(DesignParameterTable(parameters));
  page.AddTable(GainTable(parameters));
  auto [weight_magnitude, weight_phase] = WeightResponsePlots(parameters);
  if (!weight_magnitude.series.empty()) page.AddPlotRow({weight_magnitude, weight_phase});
  page.AddHeading(2, "Step response and command");
  page.AddPlot(StepPlot(in));
  page.AddPlot(TrackingErrorPlot(in));
  page.AddPlot(CommandPlot(in));
  if (in.evaluation_options.position_disturbance_amplitude_m > 0.0) {
    page.AddHeading(2, "Disturbance rejection");
    page.AddPlot(DisturbancePlot(in));
  }
  page.AddHeading(2, "Models and measured data");
  auto [magnitude, phase] = BodePlots(in);
  page.AddPlotRow({magnitude, phase});
  page.AddHeading(2, "Loop gain, margins and sensitivity");
  auto [loop, sensitivity] = LoopPlots(in);
  page.AddPlotRow({loop, sensitivity});
  if (in.add_sections) in.add_sections(page);
  page.AddHeading(2, "Provenance");
  if (!in.provenance.empty()) page.AddKeyValueList("run", in.provenance);
  for (const auto& [path, text] : in.configs) page.AddPreformatted(path, text);
  return page;
}

}  // namespace frlq
