#include "pipeline/design_summary.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "report/continuous_phase.h"
#include "report/html_text.h"

namespace frlq {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::string Number(double value, int digits = 5) {
  return report::FormatSignificant(value, digits);
}

// Corner or centre frequencies of the sections, rad/s.
std::vector<double> SectionFrequencies(const InputWeight& weight) {
  std::vector<double> out;
  for (const WeightSection& section : weight.sections) {
    if (const auto* first = std::get_if<FirstOrderWeightSection>(&section)) {
      out.push_back(1.0 / first->alpha_s);
      out.push_back(1.0 / first->beta_s);
    } else if (const auto* second = std::get_if<SecondOrderWeightSection>(&section)) {
      out.push_back(second->frequency_rad_s);
    }
  }
  return out;
}

}  // namespace

report::Table DesignParameterTable(const std::vector<DesignParameters>& designs) {
  report::Table table;
  table.title = "Design parameters (physical units)";
  table.headers = {"design", "parameter", "value", "unit", "meaning"};
  for (const DesignParameters& d : designs) {
    if (d.controller == "pd") {
      table.rows.push_back({d.label, "Kp", Number(d.pd.kp_per_m), "V/m", "proportional gain"});
      table.rows.push_back(
          {d.label, "Kd", Number(d.pd.kd_per_m_s), "V/(m/s)", "derivative gain"});
      continue;
    }
    const InputWeight& w = d.weights.input;
    table.rows.push_back({d.label, "r", Number(w.r), "-", "input-weight multiplier, W(0) = r"});
    for (std::size_t k = 0; k < w.sections.size(); ++k) {
      const std::string prefix = w.sections.size() == 1 ? "" : "section " + std::to_string(k + 1) + ": ";
      if (const auto* first = std::get_if<FirstOrderWeightSection>(&w.sections[k])) {
        table.rows.push_back({d.label, prefix + "α (alpha)", Number(first->alpha_s), "s",
                              "pole time constant of (βs+1)/(αs+1): 1/α = " +
                                  Number(1.0 / first->alpha_s, 4) + " rad/s = " +
                                  Number(1.0 / (kTwoPi * first->alpha_s), 4) + " Hz"});
        table.rows.push_back({d.label, prefix + "β (beta)", Number(first->beta_s), "s",
                              "zero time constant: 1/β = " + Number(1.0 / first->beta_s, 4) +
                                  " rad/s = " + Number(1.0 / (kTwoPi * first->beta_s), 4) +
                                  " Hz; β/α = " + Number(first->beta_s / first->alpha_s, 4)});
      } else if (const auto* second = std::get_if<SecondOrderWeightSection>(&w.sections[k])) {
        const double ratio = second->numerator_damping / second->denominator_damping;
        table.rows.push_back({d.label, prefix + "ω (centre)", Number(second->frequency_rad_s),
                              "rad/s",
                              Number(second->frequency_rad_s / kTwoPi, 4) + " Hz; " +
                                  (ratio > 1.0 ? "peak" : "notch") + " of |W_i| = ζn/ζd = " +
                                  Number(ratio, 4) + " (" + Number(20.0 * std::log10(ratio), 3) +
                                  " dB)"});
        table.rows.push_back({d.label, prefix + "ζn", Number(second->numerator_damping), "-",
                              "numerator damping"});
        table.rows.push_back({d.label, prefix + "ζd", Number(second->denominator_damping), "-",
                              "denominator damping (sets the width)"});
      }
    }
    table.rows.push_back({d.label, "W(∞)", Number(w.HighFrequencyGain()), "-",
                          "high-frequency input weight (R = W(∞)²)"});
    table.rows.push_back({d.label, "q", Number(d.weights.output.q), "1/m²", "output weight on y²"});
    table.rows.push_back({d.label, "q_i", Number(d.weights.output.integral_weight), "1/(m² s²)",
                          d.weights.output.has_integral_action()
                              ? "integral-action weight on (∫e dt)²"
                              : "no integral action"});
  }
  // The design's name on its first row only: the rows of one design read as a group.
  for (std::size_t i = table.rows.size(); i-- > 1;) {
    if (table.rows[i][0].text == table.rows[i - 1][0].text) table.rows[i][0].text.clear();
  }
  return table;
}

report::Table GainTable(const std::vector<DesignParameters>& designs) {
  report::Table table;
  table.title = "State-feedback gains, u = -K x_a (FRLQ: design-model states, then weight "
                "states; PD: [Kp, Kd])";
  table.headers = {"design", "K"};
  for (const DesignParameters& d : designs) {
    std::string text = "[";
    for (std::size_t i = 0; i < d.gain_K.size(); ++i) {
      text += (i ? ", " : "") + Number(d.gain_K[i], 6);
    }
    table.rows.push_back({d.label, d.gain_K.empty() ? std::string("not recorded") : text + "]"});
  }
  return table;
}

std::pair<report::Plot, report::Plot> WeightResponsePlots(
    const std::vector<DesignParameters>& designs) {
  report::Plot magnitude, phase;
  magnitude.title = "Input weight |W(j2πf)|";
  phase.title = "Input weight phase";
  magnitude.x_label = phase.x_label = "frequency [Hz]";
  magnitude.y_label = "|W| [dB]";
  phase.y_label = "phase of W [deg]";
  magnitude.x_scale = phase.x_scale = report::AxisScale::kLogarithmic;
  double lo = 0.01, hi = 1000.0;
  for (const DesignParameters& d : designs) {
    if (d.controller == "pd") continue;
    for (double w : SectionFrequencies(d.weights.input)) {
      lo = std::min(lo, 0.1 * w / kTwoPi);
      hi = std::max(hi, 10.0 * w / kTwoPi);
    }
  }
  std::vector<double> grid;
  constexpr int kPoints = 400;
  for (int i = 0; i < kPoints; ++i) grid.push_back(lo * std::pow(hi / lo, i / (kPoints - 1.0)));
  for (const DesignParameters& d : designs) {
    if (d.controller == "pd") continue;
    const InputWeight& weight = d.weights.input;
    std::vector<double> critical;
    for (double w : SectionFrequencies(weight)) critical.push_back(w / kTwoPi);
    const report::FrequencyResponseCurve curve = report::ContinuousFrequencyResponse(
        [&weight](double f) { return weight.Evaluate(kTwoPi * f); }, grid, {}, critical);
    magnitude.series.push_back({d.label, curve.frequency, curve.magnitude_db});
    phase.series.push_back({d.label, curve.frequency, curve.phase_deg});
  }
  magnitude.caption =
      "Input above the weight's corner frequencies costs |W|² times more than at low frequency: "
      "the design keeps its command out of that band.";
  return {magnitude, phase};
}

}  // namespace frlq
