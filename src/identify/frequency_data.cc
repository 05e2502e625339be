#include "identify/frequency_data.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/input_error.h"
#include "core/input_file.h"
#include "core/result_directory.h"

namespace frlq {
namespace {

std::string Trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(Trim(field));
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

std::string ToLower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// Index of the column named `name` (case-insensitive), or -1.
int FindColumn(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (ToLower(header[i]) == ToLower(name)) return static_cast<int>(i);
  }
  return -1;
}

// First of `candidates` present in the header, or -1.
int FindAnyColumn(const std::vector<std::string>& header,
                  std::initializer_list<const char*> candidates, std::string* found_name) {
  for (const char* candidate : candidates) {
    const int index = FindColumn(header, candidate);
    if (index >= 0) {
      *found_name = candidate;
      return index;
    }
  }
  return -1;
}

// The header as text for a message: at most 12 column names of at most 40 characters each, so
// that a garbled or binary header line never floods the message (issue 15 item 4; found by the
// frf_csv fuzzer: a 571-column header made a 2,442-character message).
std::string JoinHeader(const std::vector<std::string>& header) {
  constexpr std::size_t kMaxNames = 12, kMaxNameLength = 40;
  std::string out;
  for (std::size_t i = 0; i < header.size() && i < kMaxNames; ++i) {
    const std::string& h = header[i];
    out += (out.empty() ? "" : ", ") +
           (h.size() > kMaxNameLength ? h.substr(0, kMaxNameLength) + "..." : h);
  }
  if (header.size() > kMaxNames) {
    out += ", ... (" + std::to_string(header.size()) + " columns)";
  }
  return out;
}

double ParseNumber(const std::string& text, const std::string& file, int line,
                   const std::string& column) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    throw InputError(file, "line " + std::to_string(line) + ", column '" + column + "'", text,
                     "a number", line);
  }
  if (used != text.size()) {
    throw InputError(file, "line " + std::to_string(line) + ", column '" + column + "'", text,
                     "a number", line);
  }
  if (!std::isfinite(value)) {
    throw InputError(file, "line " + std::to_string(line) + ", column '" + column + "'", text,
                     "a finite number (not NaN or infinity)", line);
  }
  return value;
}

struct ColumnPlan {
  int frequency = -1;
  bool frequency_in_hz = true;
  bool complex_form = false;
  int real = -1, imag = -1;
  int magnitude = -1;
  bool magnitude_in_db = true;
  int phase = -1;
  bool phase_in_degrees = true;
  int weight = -1;
  int coherence = -1;
  std::vector<std::string> names;  // column name by index, for messages
};

ColumnPlan PlanColumns(const std::vector<std::string>& header, const FrequencyDataFormat& format,
                       const std::string& file, int header_line) {
  ColumnPlan plan;
  plan.names = header;
  const auto missing = [&](const std::string& what) {
    return InputError(file, "header (line " + std::to_string(header_line) + ")", JoinHeader(header),
                      what, header_line);
  };
  std::string name;
  // Frequency.
  if (!format.frequency_column.empty()) {
    plan.frequency = FindColumn(header, format.frequency_column);
    if (plan.frequency < 0) throw missing("a column named '" + format.frequency_column + "'");
    name = ToLower(format.frequency_column);
  } else {
    plan.frequency = FindAnyColumn(header,
                                   {"frequency_hz", "freq_hz", "f_hz", "hz", "omega_rad_s",
                                    "frequency_rad_s", "w_rad_s", "omega"},
                                   &name);
    if (plan.frequency < 0) {
      throw missing(
          "a frequency column (frequency_hz, freq_hz, f_hz, hz, omega_rad_s, frequency_rad_s, "
          "w_rad_s or omega; or declare frequency_column)");
    }
  }
  if (format.frequency_unit == FrequencyUnit::kAuto) {
    if (name == "hz" || name.ends_with("_hz")) {
      plan.frequency_in_hz = true;
    } else if (name == "omega" || name.ends_with("_rad_s")) {
      plan.frequency_in_hz = false;
    } else {
      throw missing("the unit of frequency column '" + name +
                    "' (name ending in _hz or _rad_s, or declare frequency_unit)");
    }
  } else {
    plan.frequency_in_hz = format.frequency_unit == FrequencyUnit::kHertz;
  }

  // Response.
  std::string real_name = format.real_column, imag_name = format.imag_column;
  plan.real = real_name.empty() ? FindAnyColumn(header, {"real", "re", "real_part"}, &real_name)
                                : FindColumn(header, real_name);
  plan.imag = imag_name.empty()
                  ? FindAnyColumn(header, {"imag", "im", "imaginary", "imag_part"}, &imag_name)
                  : FindColumn(header, imag_name);
  if (!format.real_column.empty() && plan.real < 0) {
    throw missing("a column named '" + format.real_column + "'");
  }
  if (!format.imag_column.empty() && plan.imag < 0) {
    throw missing("a column named '" + format.imag_column + "'");
  }
  std::string magnitude_name = format.magnitude_column, phase_name = format.phase_column;
  plan.magnitude =
      magnitude_name.empty()
          ? FindAnyColumn(header,
                          {"magnitude_db", "mag_db", "gain_db", "amplitude_db", "magnitude",
                           "mag", "magnitude_abs", "mag_abs", "abs"},
                          &magnitude_name)
          : FindColumn(header, magnitude_name);
  plan.phase = phase_name.empty()
                   ? FindAnyColumn(header, {"phase_deg", "phase_rad", "phase_degrees",
                                            "phase_radians"},
                                   &phase_name)
                   : FindColumn(header, phase_name);
  if (!format.magnitude_column.empty() && plan.magnitude < 0) {
    throw missing("a column named '" + format.magnitude_column + "'");
  }
  if (!format.phase_column.empty() && plan.phase < 0) {
    throw missing("a column named '" + format.phase_column + "'");
  }
  const bool have_complex = plan.real >= 0 && plan.imag >= 0;
  const bool have_polar = plan.magnitude >= 0 && plan.phase >= 0;
  switch (format.response_form) {
    case ResponseForm::kComplex:
      if (!have_complex) throw missing("complex response columns (real and imag)");
      plan.complex_form = true;
      break;
    case ResponseForm::kMagnitudePhase:
      if (!have_polar) {
        throw missing(
            "magnitude and phase columns (magnitude_db or magnitude, phase_deg or "
            "phase_rad)");
      }
      plan.complex_form = false;
      break;
    case ResponseForm::kAuto:
      if (!have_complex && !have_polar) {
        throw missing(
            "response columns: real and imag, or a magnitude (magnitude_db, magnitude) "
            "and a phase (phase_deg, phase_rad)");
      }
      if (have_complex && have_polar) {
        // Declared columns say which form is meant; otherwise the file is ambiguous (the two
        // forms may disagree, e.g. rounded dB columns beside exact re/im).
        const bool declared_polar =
            !format.magnitude_column.empty() || !format.phase_column.empty();
        const bool declared_complex = !format.real_column.empty() || !format.imag_column.empty();
        if (declared_polar == declared_complex) {
          throw missing(
              "one response form, or a config that says which to use: the file has both "
              "real/imag and magnitude/phase columns (set data.response_form: complex or "
              "magnitude_phase)");
        }
        plan.complex_form = declared_complex;
      } else {
        plan.complex_form = have_complex;
      }
      break;
  }
  if (!plan.complex_form) {
    const std::string m = ToLower(magnitude_name), p = ToLower(phase_name);
    if (format.magnitude_unit == MagnitudeUnit::kAuto) {
      if (m.ends_with("_db")) {
        plan.magnitude_in_db = true;
      } else if (m == "magnitude" || m == "mag" || m == "abs" || m.ends_with("_abs")) {
        plan.magnitude_in_db = false;
      } else {
        throw missing("the unit of magnitude column '" + m +
                      "' (name ending in _db or _abs, or declare magnitude_unit)");
      }
    } else {
      plan.magnitude_in_db = format.magnitude_unit == MagnitudeUnit::kDecibel;
    }
    if (format.phase_unit == PhaseUnit::kAuto) {
      if (p.ends_with("_deg") || p.ends_with("_degrees")) {
        plan.phase_in_degrees = true;
      } else if (p.ends_with("_rad") || p.ends_with("_radians")) {
        plan.phase_in_degrees = false;
      } else {
        throw missing("the unit of phase column '" + p +
                      "' (name ending in _deg or _rad, or declare phase_unit)");
      }
    } else {
      plan.phase_in_degrees = format.phase_unit == PhaseUnit::kDegree;
    }
  }

  // Weights.
  if (!format.weight_column.empty()) {
    plan.weight = FindColumn(header, format.weight_column);
    if (plan.weight < 0) throw missing("a column named '" + format.weight_column + "'");
  } else {
    plan.weight = FindColumn(header, "weight");
  }
  if (!format.coherence_column.empty()) {
    plan.coherence = FindColumn(header, format.coherence_column);
    if (plan.coherence < 0) throw missing("a column named '" + format.coherence_column + "'");
  } else {
    plan.coherence = FindColumn(header, "coherence");
  }
  if (plan.weight >= 0 && plan.coherence >= 0) {
    throw missing(
        "at most one of a weight and a coherence column (both given: which one "
        "weights the fit is ambiguous)");
  }
  return plan;
}

void CheckFrequencies(const std::vector<double>& omega, const std::vector<int>& lines,
                      const std::string& file) {
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const int line = lines.empty() ? -1 : lines[k];
    const std::string where =
        lines.empty() ? "point " + std::to_string(k) : "line " + std::to_string(line);
    if (!(omega[k] > 0.0) || !std::isfinite(omega[k])) {
      std::ostringstream value;
      value << omega[k];
      throw InputError(file, where + ", frequency", value.str(), "a finite positive frequency",
                       line);
    }
    if (k > 0 && omega[k] == omega[k - 1]) {
      std::ostringstream value;
      value << omega[k];
      throw InputError(file, where + ", frequency", value.str(),
                       "distinct frequencies (duplicate of the previous row)", line);
    }
    if (k > 0 && omega[k] < omega[k - 1]) {
      std::ostringstream value;
      value << omega[k];
      throw InputError(file, where + ", frequency", value.str(),
                       "frequencies in increasing order (smaller than the previous row)", line);
    }
  }
}

// A phase column in the wrong unit runs to garbage, so values the declared unit cannot hold are
// an error: in radians, |phase| above kMaximumPhaseRad (1080 deg: a fully developed 12th-order
// lag; values like -91 are degrees); in degrees, a column of 10 or more points that never leaves
// +-pi although the response spans a decade (a radian column: a real response of that span
// would move its phase by more than 3 degrees).
constexpr double kMaximumPhaseRad = 6.0 * std::numbers::pi;
void CheckPhaseUnit(const std::vector<double>& phase, const std::vector<int>& lines,
                    const ColumnPlan& plan, const std::string& file) {
  if (phase.empty()) return;
  const std::string column = "column '" + plan.names[plan.phase] + "'";
  std::size_t largest = 0;
  for (std::size_t k = 0; k < phase.size(); ++k) {
    if (std::abs(phase[k]) > std::abs(phase[largest])) largest = k;
  }
  std::ostringstream value;
  value << phase[largest];
  if (!plan.phase_in_degrees && std::abs(phase[largest]) > kMaximumPhaseRad) {
    throw InputError(file, "line " + std::to_string(lines[largest]) + ", " + column, value.str(),
                     "a phase in radians (|phase| <= 6 pi); the values look like degrees: "
                     "declare phase_unit: deg",
                     lines[largest]);
  }
  if (plan.phase_in_degrees && phase.size() >= 10 &&
      std::abs(phase[largest]) <= std::numbers::pi) {
    throw InputError(file, column, "all |phase| <= " + value.str() + " (<= pi)",
                     "a phase in degrees; the values look like radians: declare phase_unit: rad",
                     lines[largest]);
  }
}

}  // namespace

double CoherenceToWeight(double coherence, double maximum_weight) {
  if (coherence >= 1.0) return maximum_weight;
  return std::min(maximum_weight, std::sqrt(coherence / (1.0 - coherence)));
}

std::vector<double> UnwrapPhase(const std::vector<double>& phase_rad) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  std::vector<double> out(phase_rad.size());
  double offset = 0.0;
  for (std::size_t k = 0; k < phase_rad.size(); ++k) {
    if (k > 0) {
      const double jump = phase_rad[k] + offset - out[k - 1];
      offset -= kTwoPi * std::round(jump / kTwoPi);
    }
    out[k] = phase_rad[k] + offset;
  }
  return out;
}

FrequencyData ParseFrequencyData(const std::string& text, const std::string& file_label,
                                 const FrequencyDataFormat& format) {
  std::istringstream in{std::string(WithoutByteOrderMark(text))};
  std::string raw;
  int line_number = 0;
  std::vector<std::string> header;
  int header_line = -1;
  ColumnPlan plan;
  std::vector<double> omega, weights, phase, raw_phase;
  std::vector<std::complex<double>> response;
  std::vector<int> lines;
  while (std::getline(in, raw)) {
    ++line_number;
    const std::string line = Trim(raw);
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields = SplitCsvLine(line);
    if (header.empty()) {
      header = fields;
      header_line = line_number;
      plan = PlanColumns(header, format, file_label, header_line);
      continue;
    }
    if (fields.size() != header.size()) {
      throw InputError(file_label, "line " + std::to_string(line_number), line,
                       std::to_string(header.size()) +
                           " comma-separated fields as in the header (" + JoinHeader(header) +
                           "), found " + std::to_string(fields.size()),
                       line_number);
    }
    const auto number = [&](int column) {
      return ParseNumber(fields[column], file_label, line_number, plan.names[column]);
    };
    const double frequency = number(plan.frequency);
    omega.push_back(plan.frequency_in_hz ? 2.0 * std::numbers::pi * frequency : frequency);
    lines.push_back(line_number);
    std::complex<double> value;
    if (plan.complex_form) {
      value = {number(plan.real), number(plan.imag)};
      if (std::abs(value) == 0.0) {
        throw InputError(file_label, "line " + std::to_string(line_number) + ", response",
                         fields[plan.real] + " + j" + fields[plan.imag],
                         "a nonzero response (its logarithm is fitted)", line_number);
      }
      phase.push_back(std::arg(value));
    } else {
      const double magnitude_value = number(plan.magnitude);
      const double magnitude =
          plan.magnitude_in_db ? std::pow(10.0, magnitude_value / 20.0) : magnitude_value;
      if (!(magnitude > 0.0)) {
        throw InputError(
            file_label,
            "line " + std::to_string(line_number) + ", column '" + plan.names[plan.magnitude] + "'",
            fields[plan.magnitude], "a positive magnitude", line_number);
      }
      const double phase_value = number(plan.phase);
      raw_phase.push_back(phase_value);
      const double phase_rad =
          plan.phase_in_degrees ? phase_value * std::numbers::pi / 180.0 : phase_value;
      value = std::polar(magnitude, phase_rad);
      phase.push_back(phase_rad);
    }
    response.push_back(value);
    double weight = 1.0;
    if (plan.weight >= 0) {
      weight = number(plan.weight);
      if (!(weight > 0.0)) {
        throw InputError(
            file_label,
            "line " + std::to_string(line_number) + ", column '" + plan.names[plan.weight] + "'",
            fields[plan.weight], "a positive weight", line_number);
      }
    } else if (plan.coherence >= 0) {
      const double coherence = number(plan.coherence);
      if (!(coherence > 0.0 && coherence <= 1.0)) {
        throw InputError(
            file_label,
            "line " + std::to_string(line_number) + ", column '" + plan.names[plan.coherence] + "'",
            fields[plan.coherence], "a coherence in (0, 1]", line_number);
      }
      weight = CoherenceToWeight(coherence);
    }
    weights.push_back(weight);
  }
  if (header.empty()) {
    throw InputError(file_label, "header", "", "a header line naming the columns (file is empty)");
  }
  CheckFrequencies(omega, lines, file_label);
  if (!plan.complex_form) CheckPhaseUnit(raw_phase, lines, plan, file_label);
  if (static_cast<int>(omega.size()) < format.minimum_points) {
    throw InputError(file_label, "data rows", std::to_string(omega.size()),
                     "at least " + std::to_string(format.minimum_points) + " data rows");
  }
  FrequencyData data;
  data.omega_rad_s = std::move(omega);
  data.response = std::move(response);
  data.weights = std::move(weights);
  data.phase_unwrapped_rad = UnwrapPhase(phase);
  data.source_file = file_label;
  return data;
}

FrequencyData ReadFrequencyData(const std::string& path, const FrequencyDataFormat& format) {
  return ParseFrequencyData(ReadInputFile(path, InputFileKind::kCsv), path, format);
}

FrequencyData MakeFrequencyData(std::vector<double> omega_rad_s,
                                std::vector<std::complex<double>> response,
                                std::vector<double> weights, const std::string& label) {
  if (response.size() != omega_rad_s.size()) {
    throw InputError(label, "response", std::to_string(response.size()) + " values",
                     std::to_string(omega_rad_s.size()) + " values (one per frequency)");
  }
  if (weights.empty()) weights.assign(omega_rad_s.size(), 1.0);
  if (weights.size() != omega_rad_s.size()) {
    throw InputError(label, "weights", std::to_string(weights.size()) + " values",
                     std::to_string(omega_rad_s.size()) + " values (one per frequency)");
  }
  CheckFrequencies(omega_rad_s, {}, label);
  std::vector<double> phase(response.size());
  for (std::size_t k = 0; k < response.size(); ++k) {
    if (!(std::abs(response[k]) > 0.0) || !std::isfinite(std::abs(response[k]))) {
      throw InputError(label, "response[" + std::to_string(k) + "]", "",
                       "a finite nonzero response");
    }
    if (!(weights[k] > 0.0) || !std::isfinite(weights[k])) {
      throw InputError(label, "weights[" + std::to_string(k) + "]", std::to_string(weights[k]),
                       "a finite positive weight");
    }
    phase[k] = std::arg(response[k]);
  }
  FrequencyData data;
  data.omega_rad_s = std::move(omega_rad_s);
  data.response = std::move(response);
  data.weights = std::move(weights);
  data.phase_unwrapped_rad = UnwrapPhase(phase);
  data.source_file = label;
  return data;
}

FrequencyData RestrictToBand(const FrequencyData& data, double omega_min_rad_s,
                             double omega_max_rad_s) {
  FrequencyData out;
  out.source_file = data.source_file;
  for (std::size_t k = 0; k < data.size(); ++k) {
    if (data.omega_rad_s[k] < omega_min_rad_s || data.omega_rad_s[k] > omega_max_rad_s) continue;
    out.omega_rad_s.push_back(data.omega_rad_s[k]);
    out.response.push_back(data.response[k]);
    out.weights.push_back(data.weights[k]);
    out.phase_unwrapped_rad.push_back(data.phase_unwrapped_rad[k]);
  }
  return out;
}

}  // namespace frlq
