// Directions of the design in the optimizer's coordinates. Mirrors WeightsFromValues
// (design_space.cc) term by term; tests/tune/design_directions_test.cc checks it against
// differences of DesignSpace::ToWeights.
#include "tune/design_directions.h"

#include <cmath>
#include <map>
#include <variant>

#include "control/frlq_sensitivity.h"
#include "core/input_error.h"

namespace frlq {
namespace {

// dv/dx of a free variable at its physical value v.
double UnitDerivative(const DesignVariable& v, double value) {
  if (v.scale == VariableScale::kLog) return value * std::log(v.upper / v.lower);
  return v.upper - v.lower;
}

// Section index k of "sections[k].<field>" and the field; -1 when the name has no section.
int SectionOf(const std::string& name, std::string* field) {
  if (name.rfind("sections[", 0) != 0) {
    *field = name;
    return -1;
  }
  const std::size_t close = name.find("].");
  *field = name.substr(close + 2);
  return std::stoi(name.substr(9, close - 9));
}

}  // namespace

std::string DesignDirectionsUnsupported(const DesignSpace& space) {
  for (const DesignVariable& v : space.variables()) {
    if (!v.fixed && v.name == "integral_weight") {
      return "integral_weight is free (at 0 the design loses its integrator state)";
    }
  }
  return "";
}

std::vector<FrlqWeights> FrlqWeightDirections(const DesignSpace& space,
                                              const Eigen::Ref<const Eigen::VectorXd>& x) {
  Require(space.controller() == ControllerKind::kFrlq,
          "FrlqWeightDirections: not an FRLQ design space");
  const std::string unsupported = DesignDirectionsUnsupported(space);
  Require(unsupported.empty(), "FrlqWeightDirections: " + unsupported);
  const std::map<std::string, double> values = space.ToPhysical(x);
  const FrlqWeights weights = WeightsFromValues(values, space.section_kinds());
  std::vector<FrlqWeights> out;
  for (const DesignVariable& v : space.variables()) {
    if (v.fixed) continue;
    const double dv = UnitDerivative(v, values.at(v.name));
    FrlqWeights d = ZeroWeightDirection(weights);
    std::string field;
    const int k = SectionOf(v.name, &field);
    if (k < 0 && field == "r") {
      d.input.r = dv;
    } else if (k < 0 && field == "q") {
      d.output.q = dv;
    } else {
      // Section 0 is the first-order section of alpha_s / beta_over_alpha; sections[k] is k + 1.
      const std::size_t index = k < 0 ? 0 : static_cast<std::size_t>(k) + 1;
      Require(index < d.input.sections.size(), "FrlqWeightDirections: no section for " + v.name);
      const std::string prefix = k < 0 ? "" : "sections[" + std::to_string(k) + "].";
      if (auto* first = std::get_if<FirstOrderWeightSection>(&d.input.sections[index])) {
        const double alpha = values.at(prefix + "alpha_s");
        const double ratio = values.at(prefix + "beta_over_alpha");
        if (field == "alpha_s") {
          first->alpha_s = dv;
          first->beta_s = ratio * dv;  // β = α · ratio
        } else if (field == "beta_over_alpha") {
          first->beta_s = alpha * dv;
        } else {
          throw ContractError("FrlqWeightDirections: unknown variable " + v.name);
        }
      } else {
        auto& second = std::get<SecondOrderWeightSection>(d.input.sections[index]);
        const double gain = values.at(prefix + "gain");
        const double damping = values.at(prefix + "denominator_damping");
        if (field == "frequency_rad_s") {
          second.frequency_rad_s = dv;
        } else if (field == "gain") {
          second.numerator_damping = damping * dv;  // ζ_n = gain · ζ_d
        } else if (field == "denominator_damping") {
          second.denominator_damping = dv;
          second.numerator_damping = gain * dv;
        } else {
          throw ContractError("FrlqWeightDirections: unknown variable " + v.name);
        }
      }
    }
    out.push_back(d);
  }
  return out;
}

std::vector<PdGains> PdGainDirections(const DesignSpace& space,
                                      const Eigen::Ref<const Eigen::VectorXd>& x) {
  Require(space.controller() == ControllerKind::kPd, "PdGainDirections: not a PD design space");
  const std::map<std::string, double> values = space.ToPhysical(x);
  std::vector<PdGains> out;
  for (const DesignVariable& v : space.variables()) {
    if (v.fixed) continue;
    const double dv = UnitDerivative(v, values.at(v.name));
    PdGains d{0.0, 0.0};
    if (v.name == "kp_per_m") {
      d.kp_per_m = dv;
    } else if (v.name == "kd_per_m_s") {
      d.kd_per_m_s = dv;
    } else {
      throw ContractError("PdGainDirections: unknown variable " + v.name);
    }
    out.push_back(d);
  }
  return out;
}

}  // namespace frlq
