// The HTML report of `frlq frf` (report.html beside frf.csv): Bode magnitude (dB) and unwrapped
// phase (deg) of the estimate against frequency (Hz, log axis) with the confidence disc drawn as
// a band, the coherence gamma^2, and (periodic estimates) the noise and nonlinear-distortion
// levels; self-contained (report/html_report.h, Chart.js inlined).
//
// The disc |H^ - H| <= r maps to the magnitude band 20 log10(|H^| -+ r) dB and the phase band
// arg H^ -+ asin(r / |H^|); where r >= |H^| the disc contains 0, the lower magnitude bound and
// the phase are undetermined, and the band has a gap there (NaN, drawn as a gap).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "frf/frf_estimate.h"

namespace frlq::frf {

/// Per frequency of an estimate (same size and order): magnitude in dB, phase in degrees
/// unwrapped in frequency order (consecutive values differ by less than 180 deg; the first lies
/// in (-180, 180]), and the confidence band. NaN entries as in the file comment.
struct FrfBodeCurves {
  std::vector<double> frequency_hz;
  std::vector<double> magnitude_db, magnitude_lower_db, magnitude_upper_db;
  std::vector<double> phase_deg, phase_lower_deg, phase_upper_deg;
};
FrfBodeCurves ComputeFrfBodeCurves(const FrfEstimate& estimate);

struct FrfReportInputs {
  std::string title = "Frequency response estimate";
  /// Column names of the plant input and output (the axis labels name the response's unit as
  /// "output per input").
  std::string input_label = "input";
  std::string output_label = "output";
  /// Shown as key/value list and preformatted blocks (may be empty).
  std::vector<std::pair<std::string, std::string>> run;
  std::string config_path, config_text;
};

/// The complete HTML document. ContractError when the estimate has fewer than 1 point.
std::string RenderFrfReport(const FrfEstimate& estimate, const FrfReportInputs& inputs);

}  // namespace frlq::frf
