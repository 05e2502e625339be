// Frequency weights of the FRLQ cost (Lee & Rutherford 1999, Section 4, eq. 5).
//
// The input weight is a scalar, biproper, minimum-phase transfer function
//
//   W(s) = r · Π_i W_i(s),      e = W(s) u,      cost ∫ e² + q y² (+ q_i (∫y)²) dt
//
// built from a cascade of sections:
//   first order  (paper eq. 5):  W_i(s) = (β s + 1)/(α s + 1),   β > α > 0 (times in s).
//       Input above 1/α rad/s costs (β/α)² times more than input below 1/β rad/s.
//   second order:                W_i(s) = (s² + 2 ζ_n ω s + ω²)/(s² + 2 ζ_d ω s + ω²),
//       ζ_n > ζ_d: a peak at ω (|W_i(jω)| = ζ_n/ζ_d is the maximum over all frequencies);
//       ζ_n < ζ_d: a notch at ω (|W_i(jω)| = ζ_n/ζ_d is the minimum). W_i(0) = W_i(∞) = 1.
// Any number of sections may be cascaded (the paper's "higher-order filters" future work).
//
// The output weight is q on y² (eq. 4) plus, optionally, q_i on the square of the integral of the
// tracking error (integral action).
#pragma once

#include <complex>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "linear/state_space.h"

namespace frlq {

/// (β s + 1)/(α s + 1). Both time constants must be set: they belong to the problem's time
/// scale, so there is no problem-neutral default (a default-constructed section is NaN and
/// IsSectionValid refuses it, naming the field).
struct FirstOrderWeightSection {
  /// Pole time constant α in s: the weight levels off above 1/α rad/s. Range 0 < α < β.
  double alpha_s = std::numeric_limits<double>::quiet_NaN();
  /// Zero time constant β in s: the weight starts rising at 1/β rad/s. Range β > α.
  double beta_s = std::numeric_limits<double>::quiet_NaN();
};

/// (s² + 2 ζ_n ω s + ω²)/(s² + 2 ζ_d ω s + ω²).
struct SecondOrderWeightSection {
  /// Centre frequency ω in rad/s; > 0. Must be set (a problem's frequency; NaN by default,
  /// refused by IsSectionValid).
  double frequency_rad_s = std::numeric_limits<double>::quiet_NaN();
  /// Numerator damping ζ_n; > 0 (zeros in the open left half-plane: minimum phase).
  double numerator_damping = 0.5;
  /// Denominator damping ζ_d; > 0 (stable poles) and != ζ_n (equal dampings give W_i = 1, which
  /// has no minimal realization with states: remove the section instead).
  double denominator_damping = 0.05;
};

using WeightSection = std::variant<FirstOrderWeightSection, SecondOrderWeightSection>;

/// A peak (ζ_n > ζ_d) of height peak_gain = |W(jω)| = ζ_n/ζ_d > 1 at frequency_rad_s, with the
/// given denominator damping (which sets the width). Does not validate; IsValid does.
SecondOrderWeightSection MakePeakSection(double frequency_rad_s, double peak_gain,
                                         double denominator_damping);
/// A notch (ζ_n < ζ_d) of depth depth_gain = ζ_n/ζ_d < 1 at frequency_rad_s.
SecondOrderWeightSection MakeNotchSection(double frequency_rad_s, double depth_gain,
                                          double denominator_damping);

/// Checks one section; on failure writes "<field> = <value>: <constraint>" to *error (may be
/// null) and returns false.
bool IsSectionValid(const WeightSection& section, std::string* error);
/// W_i(jω) of one section.
std::complex<double> EvaluateSection(const WeightSection& section, double omega_rad_s);
/// Minimal realization of one section (1 or 2 states, 1 input, 1 output, D = W_i(∞)).
/// Throws ContractError when the section is invalid.
StateSpace SectionRealization(const WeightSection& section);

struct InputWeight {
  /// Scalar multiplier r of eq. (5); > 0. Low-frequency input cost is r² u².
  double r = 1.0;
  /// Cascade, applied in order. Empty (the default) = constant weight r (plain LQR); the FRLQ
  /// weight of eq. (5) is one FirstOrderWeightSection (MakeFirstOrderWeights).
  std::vector<WeightSection> sections;

  /// r > 0 and every section valid; messages name "input.r" or "input.sections[i].<field>".
  bool IsValid(std::string* error) const;
  /// Number of weight states (1 per first-order, 2 per second-order section).
  int order() const;
  /// W(jω).
  std::complex<double> Evaluate(double omega_rad_s) const;
  /// W(0) = r and W(∞) = r · Π (β/α) (feedthrough Dw; R = Dw² in the augmented cost).
  double DcGain() const;
  double HighFrequencyGain() const;
  /// Minimal realization z' = Aw z + Bw u, e = Cw z + Dw u: the sections in series, the first
  /// section's states first, r folded into the last output. State names "weight_state_<k>",
  /// input "command", output "weighted_command". Throws ContractError when !IsValid.
  StateSpace Realization() const;
};

struct OutputWeight {
  /// Weight q on y² (eq. 4), in (cost units)/(output unit)²; > 0. Default 1 (unit weight, like
  /// r = 1): only the ratio q/r² matters for the gain, and its value is the problem's choice.
  double q = 1.0;
  /// Weight q_i on (∫(y - y_ref) dt)², in 1/(m² s²); >= 0. 0 = no integral action.
  double integral_weight = 0.0;

  bool has_integral_action() const { return integral_weight > 0.0; }
  /// Messages name "output.q" / "output.integral_weight".
  bool IsValid(std::string* error) const;
};

struct FrlqWeights {
  InputWeight input;
  OutputWeight output;

  /// Both parts valid and the resulting R = W(∞)² is positive and finite.
  bool IsValid(std::string* error) const;
};

/// The first-order FRLQ weights of the paper's form: W(s) = r (β s + 1)/(α s + 1) on the input,
/// q on the output, no integral action. No defaults: published example values are facts of a
/// problem (configs/, problems/, tests/testing/), not of the library.
FrlqWeights MakeFirstOrderWeights(double alpha_s, double beta_s, double r, double q);

}  // namespace frlq
