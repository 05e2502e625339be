// Frequency weights: validation, evaluation and minimal realizations.
//
// Realizations are written so that each section's feedthrough is its high-frequency gain:
//   (β s + 1)/(α s + 1) = β/α + ((α - β)/α²)/(s + 1/α)
//       -> Aw = -1/α, Bw = 1, Cw = (α - β)/α², Dw = β/α.
//   (s² + 2ζn ω s + ω²)/(s² + 2ζd ω s + ω²) = 1 + 2(ζn - ζd) ω s/(s² + 2ζd ω s + ω²)
//       -> controllable canonical form Aw = [0 1; -ω² -2ζd ω], Bw = [0; 1],
//          Cw = [0, 2(ζn - ζd) ω], Dw = 1.
// Both are minimal: a first-order section with β != α has no pole-zero cancellation, and the
// second-order one is controllable by construction and observable iff ζn != ζd (its
// numerator 2(ζn-ζd)ω s shares no root with the denominator since ω > 0). A cascade of minimal
// sections is minimal unless one section's zeros coincide exactly with another's poles; that
// non-generic case is not detected (the extra mode is stable, so the Riccati equation still has
// a stabilizing solution).
#include "control/frequency_weight.h"

#include <cmath>
#include <sstream>

#include "core/input_error.h"

namespace frlq {
namespace {

std::string Number(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

bool IsSectionValidWithPrefix(const WeightSection& section, const std::string& prefix,
                              std::string* error) {
  if (const auto* first = std::get_if<FirstOrderWeightSection>(&section)) {
    if (!std::isfinite(first->alpha_s) || !(first->alpha_s > 0.0)) {
      return Fail(error, prefix + "alpha_s = " + Number(first->alpha_s) +
                             ": must be finite and > 0 (pole in the open left half-plane)");
    }
    if (!std::isfinite(first->beta_s) || !(first->beta_s > first->alpha_s)) {
      return Fail(error, prefix + "beta_s = " + Number(first->beta_s) +
                             ": must be finite and > alpha_s = " + Number(first->alpha_s) +
                             " (beta > alpha > 0, so that high-frequency input costs "
                             "(beta/alpha)^2 more than low-frequency input)");
    }
    return true;
  }
  const auto& second = std::get<SecondOrderWeightSection>(section);
  if (!std::isfinite(second.frequency_rad_s) || !(second.frequency_rad_s > 0.0)) {
    return Fail(error, prefix + "frequency_rad_s = " + Number(second.frequency_rad_s) +
                           ": must be finite and > 0");
  }
  if (!std::isfinite(second.numerator_damping) || !(second.numerator_damping > 0.0)) {
    return Fail(error, prefix + "numerator_damping = " + Number(second.numerator_damping) +
                           ": must be finite and > 0 (zeros in the open left half-plane: the "
                           "weight must be minimum phase)");
  }
  if (!std::isfinite(second.denominator_damping) || !(second.denominator_damping > 0.0)) {
    return Fail(error, prefix + "denominator_damping = " + Number(second.denominator_damping) +
                           ": must be finite and > 0 (poles in the open left half-plane)");
  }
  if (second.numerator_damping == second.denominator_damping) {
    return Fail(error, prefix + "numerator_damping = denominator_damping = " +
                           Number(second.numerator_damping) +
                           ": must differ (equal dampings make the section 1; remove it)");
  }
  return true;
}

// Series connection y = second(first(u)) for SISO systems; first's states first.
StateSpace SeriesSiso(const StateSpace& first, const StateSpace& second) {
  const Eigen::Index n1 = first.num_states();
  const Eigen::Index n2 = second.num_states();
  StateSpace result;
  result.A = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  result.A.topLeftCorner(n1, n1) = first.A;
  result.A.bottomLeftCorner(n2, n1) = second.B * first.C;
  result.A.bottomRightCorner(n2, n2) = second.A;
  result.B.resize(n1 + n2, 1);
  result.B.topRows(n1) = first.B;
  result.B.bottomRows(n2) = second.B * first.D;
  result.C.resize(1, n1 + n2);
  result.C.leftCols(n1) = second.D * first.C;
  result.C.rightCols(n2) = second.C;
  result.D = second.D * first.D;
  return result;
}

}  // namespace

SecondOrderWeightSection MakePeakSection(double frequency_rad_s, double peak_gain,
                                         double denominator_damping) {
  return SecondOrderWeightSection{frequency_rad_s, peak_gain * denominator_damping,
                                  denominator_damping};
}

SecondOrderWeightSection MakeNotchSection(double frequency_rad_s, double depth_gain,
                                          double denominator_damping) {
  return SecondOrderWeightSection{frequency_rad_s, depth_gain * denominator_damping,
                                  denominator_damping};
}

bool IsSectionValid(const WeightSection& section, std::string* error) {
  return IsSectionValidWithPrefix(section, "", error);
}

std::complex<double> EvaluateSection(const WeightSection& section, double omega_rad_s) {
  const std::complex<double> s(0.0, omega_rad_s);
  if (const auto* first = std::get_if<FirstOrderWeightSection>(&section)) {
    return (first->beta_s * s + 1.0) / (first->alpha_s * s + 1.0);
  }
  const auto& second = std::get<SecondOrderWeightSection>(section);
  const double w = second.frequency_rad_s;
  return (s * s + 2.0 * second.numerator_damping * w * s + w * w) /
         (s * s + 2.0 * second.denominator_damping * w * s + w * w);
}

StateSpace SectionRealization(const WeightSection& section) {
  std::string error;
  if (!IsSectionValid(section, &error)) {
    throw ContractError("SectionRealization: invalid section: " + error);
  }
  if (const auto* first = std::get_if<FirstOrderWeightSection>(&section)) {
    const double a = first->alpha_s;
    const double b = first->beta_s;
    return MakeStateSpace(
        Eigen::MatrixXd::Constant(1, 1, -1.0 / a), Eigen::MatrixXd::Constant(1, 1, 1.0),
        Eigen::MatrixXd::Constant(1, 1, (a - b) / (a * a)), Eigen::MatrixXd::Constant(1, 1, b / a));
  }
  const auto& second = std::get<SecondOrderWeightSection>(section);
  const double w = second.frequency_rad_s;
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 0.0, 1.0, -w * w, -2.0 * second.denominator_damping * w;
  B << 0.0, 1.0;
  C << 0.0, 2.0 * (second.numerator_damping - second.denominator_damping) * w;
  return MakeStateSpace(A, B, C, Eigen::MatrixXd::Identity(1, 1));
}

bool InputWeight::IsValid(std::string* error) const {
  if (!std::isfinite(r) || !(r > 0.0)) {
    return Fail(error, "input.r = " + Number(r) + ": must be finite and > 0");
  }
  for (size_t i = 0; i < sections.size(); ++i) {
    if (!IsSectionValidWithPrefix(sections[i], "input.sections[" + std::to_string(i) + "].",
                                  error)) {
      return false;
    }
  }
  return true;
}

int InputWeight::order() const {
  int order = 0;
  for (const auto& section : sections) {
    order += std::holds_alternative<FirstOrderWeightSection>(section) ? 1 : 2;
  }
  return order;
}

std::complex<double> InputWeight::Evaluate(double omega_rad_s) const {
  std::complex<double> value = r;
  for (const auto& section : sections) value *= EvaluateSection(section, omega_rad_s);
  return value;
}

double InputWeight::DcGain() const { return r; }

double InputWeight::HighFrequencyGain() const {
  double gain = r;
  for (const auto& section : sections) {
    if (const auto* first = std::get_if<FirstOrderWeightSection>(&section)) {
      gain *= first->beta_s / first->alpha_s;
    }
  }
  return gain;
}

StateSpace InputWeight::Realization() const {
  std::string error;
  if (!IsValid(&error)) {
    throw ContractError("InputWeight::Realization: invalid weight: " + error);
  }
  StateSpace result = MakeStateSpace(Eigen::MatrixXd::Zero(0, 0), Eigen::MatrixXd::Zero(0, 1),
                                     Eigen::MatrixXd::Zero(1, 0), Eigen::MatrixXd::Identity(1, 1));
  for (const auto& section : sections) result = SeriesSiso(result, SectionRealization(section));
  result.C *= r;
  result.D *= r;
  for (Eigen::Index k = 0; k < result.num_states(); ++k) {
    result.state_names.push_back("weight_state_" + std::to_string(k));
  }
  result.input_names = {"command"};
  result.output_names = {"weighted_command"};
  return result;
}

bool OutputWeight::IsValid(std::string* error) const {
  if (!std::isfinite(q) || !(q > 0.0)) {
    return Fail(error, "output.q = " + Number(q) + ": must be finite and > 0");
  }
  if (!std::isfinite(integral_weight) || integral_weight < 0.0) {
    return Fail(error, "output.integral_weight = " + Number(integral_weight) +
                           ": must be finite and >= 0 (0 = no integral action)");
  }
  return true;
}

bool FrlqWeights::IsValid(std::string* error) const {
  if (!input.IsValid(error) || !output.IsValid(error)) return false;
  const double dw = input.HighFrequencyGain();
  const double R = dw * dw;
  if (!std::isfinite(R) || !(R > 0.0)) {
    return Fail(error, "input: R = W(inf)^2 = " + Number(R) +
                           ": must be finite and > 0 (the weight must be biproper)");
  }
  return true;
}

FrlqWeights MakeFirstOrderWeights(double alpha_s, double beta_s, double r, double q) {
  FrlqWeights weights;
  weights.input.r = r;
  weights.input.sections = {FirstOrderWeightSection{alpha_s, beta_s}};
  weights.output.q = q;
  weights.output.integral_weight = 0.0;
  return weights;
}

}  // namespace frlq
