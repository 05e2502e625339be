// Measured (or synthetic) frequency-response data and its CSV import.
//
// A frequency-response file is a CSV table with one header line naming its columns, optional
// comment lines starting with '#', and one row per frequency point. The columns are found by name
// (FrequencyDataFormat, case-insensitive); by default these names are recognised:
//   frequency:  frequency_hz, freq_hz, f_hz, hz (Hz); omega_rad_s, frequency_rad_s, w_rad_s,
//               omega (rad/s)
//   response:   real, re, real_part + imag, im, imaginary, imag_part (complex), or a magnitude
//               (magnitude_db, mag_db, gain_db, amplitude_db in dB; magnitude, mag, magnitude_abs,
//               mag_abs, abs absolute) with a phase (phase_deg, phase_degrees in degrees;
//               phase_rad, phase_radians in radians; wrapped or unwrapped)
//   optional:   weight (multiplies the point's residuals, i.e. 1/sigma) or coherence (gamma^2 in
//               (0, 1], converted to a weight, see CoherenceToWeight)
// A file with both complex and magnitude/phase columns is refused unless the format says which
// (response_form, or declared columns of one form only). A phase the declared unit cannot hold
// is an error: radians beyond +-6 pi (degrees read as radians), or degrees that never leave
// +-pi over 10 or more points (radians read as degrees).
// Frequencies must be finite, positive and strictly increasing (no duplicates). Every violation
// throws InputError naming the file, the line, the value and what was expected.
#pragma once

#include <complex>
#include <string>
#include <vector>

namespace frlq {

enum class FrequencyUnit { kAuto, kHertz, kRadiansPerSecond };
enum class MagnitudeUnit { kAuto, kDecibel, kAbsolute };
enum class PhaseUnit { kAuto, kDegree, kRadian };
/// Which columns carry the response: kAuto takes the form present, and refuses a file with both
/// unless columns of only one form were declared.
enum class ResponseForm { kAuto, kComplex, kMagnitudePhase };

/// Where the columns are and what units they use. Empty names and kAuto mean "detect from the
/// standard column names listed in the file comment above".
struct FrequencyDataFormat {
  std::string frequency_column;                         ///< e.g. "frequency_hz"; empty: detect
  FrequencyUnit frequency_unit = FrequencyUnit::kAuto;  ///< required when the name is not standard
  ResponseForm response_form = ResponseForm::kAuto;
  std::string magnitude_column;  ///< e.g. "magnitude_db"; empty: detect
  MagnitudeUnit magnitude_unit = MagnitudeUnit::kAuto;
  std::string phase_column;  ///< e.g. "phase_deg"; empty: detect
  PhaseUnit phase_unit = PhaseUnit::kAuto;
  std::string real_column;       ///< empty: "real" (or "re")
  std::string imag_column;       ///< empty: "imag" (or "im")
  std::string weight_column;     ///< empty: "weight" if present, else none
  std::string coherence_column;  ///< empty: "coherence" if present, else none
  /// Fewest points accepted. 2 is the least that defines any curve; a fit needs at least as many
  /// residuals as parameters, which FitFrequencyResponse checks separately.
  int minimum_points = 2;
};

/// Frequency-response samples H(j omega_k), k = 0..N-1, omega strictly increasing.
struct FrequencyData {
  std::vector<double> omega_rad_s;             ///< rad/s, > 0, strictly increasing
  std::vector<std::complex<double>> response;  ///< H(j omega), nonzero
  std::vector<double> weights;                 ///< per-point residual weight (1/sigma), > 0
  /// Phase of `response` unwrapped in frequency order (rad); kept for reports in degrees.
  std::vector<double> phase_unwrapped_rad;
  std::string source_file;  ///< where it came from ("" if built in code)

  std::size_t size() const { return omega_rad_s.size(); }
};

/// Reads a frequency-response CSV. Throws InputError (file, line, value, expectation) for a
/// missing file, missing or ambiguous columns (both response forms), a phase implausible in its
/// unit, rows with the wrong number of fields, unparsable
/// or non-finite numbers, non-positive / duplicate / unsorted frequencies, non-positive
/// magnitudes or weights, coherence outside (0, 1], and fewer than format.minimum_points rows.
FrequencyData ReadFrequencyData(const std::string& path, const FrequencyDataFormat& format = {});
/// As ReadFrequencyData, from text that is labelled `file_label` in error messages.
FrequencyData ParseFrequencyData(const std::string& text, const std::string& file_label,
                                 const FrequencyDataFormat& format = {});

/// Builds FrequencyData from arrays (weights all 1 when `weights` is empty); checks the same
/// invariants as the reader and throws InputError labelled `label` on violation.
FrequencyData MakeFrequencyData(std::vector<double> omega_rad_s,
                                std::vector<std::complex<double>> response,
                                std::vector<double> weights = {}, const std::string& label = "");

/// The points with omega in [omega_min, omega_max] (rad/s), other fields kept in step.
FrequencyData RestrictToBand(const FrequencyData& data, double omega_min_rad_s,
                             double omega_max_rad_s);

/// Weight for a point of coherence gamma^2: the standard deviation of an averaged FRF estimate
/// is proportional to sqrt((1 - gamma^2) / gamma^2) (Bendat & Piersol, eq. 9.90), so the
/// weight (1/sigma) is sqrt(gamma^2 / (1 - gamma^2)), capped at `maximum_weight` because
/// gamma^2 = 1 (noise-free) would give an infinite weight.
double CoherenceToWeight(double coherence, double maximum_weight = 100.0);

/// Unwraps a phase sequence (rad) in order: adds multiples of 2 pi so that consecutive values
/// differ by at most pi.
std::vector<double> UnwrapPhase(const std::vector<double>& phase_rad);

}  // namespace frlq
