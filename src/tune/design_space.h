// The design vector a tuning run searches: named design variables (FRLQ weights or PD gains),
// each fixed or free with bounds and a linear or logarithmic search scale, mapped to and from
// the optimizer's unit-free coordinates.
//
// FRLQ variables (e.g. configs/tune_*_frlq.yaml):
//   alpha_s          pole time constant α of the paper's first-order weight, s
//   beta_over_alpha  β/α >= 1 (searched instead of β so that the constraint β > α is a bound)
//   q                output weight (eq. 4)
//   r                input-weight multiplier (eq. 5). Only q/r² matters for the optimal gain
//                    (scaling the cost by 1/r² leaves the minimizer unchanged), so r is fixed at
//                    1 unless the config frees it on purpose; the run then warns that r and q are
//                    degenerate.
//   integral_weight  q_i on the integral of the position error (0 = none)
//   sections[k].*    higher-order weight sections (the paper's future work):
//                    type peak|notch: frequency_rad_s, gain (peak height ζn/ζd > 1 or notch depth
//                    < 1), denominator_damping; type first_order: alpha_s, beta_over_alpha
// PD variables: kp_per_m, kd_per_m_s.
//
// Optimizer coordinates: a linear variable v in [lo, hi] maps to (v - lo)/(hi - lo); a log
// variable to (log10 v - log10 lo)/(log10 hi - log10 lo), so every free coordinate lies in
// [0, 1] and the optimizers see a well-scaled box.
#pragma once

#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

#include "control/controller.h"
#include "control/frequency_weight.h"
#include "core/yaml_view.h"

namespace frlq {

enum class VariableScale { kLinear, kLog };

struct DesignVariable {
  std::string name;  ///< "alpha_s", "sections[0].frequency_rad_s", "kp_per_m"
  bool fixed = false;
  double value = 0.0;  ///< the fixed value, or the initial value of a free variable
  double lower = 0.0;  ///< bounds of a free variable (physical units)
  double upper = 0.0;
  VariableScale scale = VariableScale::kLog;
};

enum class ControllerKind { kFrlq, kPd };
const char* ToString(ControllerKind kind);

enum class SectionKind { kPeak, kNotch, kFirstOrder };

class DesignSpace {
 public:
  /// Reads a `design:` node:
  ///   controller: frlq | pd
  ///   variables: {alpha_s: {initial, lower, upper, scale: log|linear} | {value: 1.0}, ...}
  ///   sections: [{type: peak|notch|first_order, <variable>: {...}, ...}]   (FRLQ only)
  /// Throws InputError naming file, key and value for unknown variables, missing required
  /// variables, lower >= upper, initial outside the bounds, log scale with lower <= 0, or
  /// beta_over_alpha lower < 1.
  static DesignSpace FromYaml(const YamlView& design);

  ControllerKind controller() const { return controller_; }
  const std::vector<DesignVariable>& variables() const { return variables_; }
  const std::vector<SectionKind>& section_kinds() const { return section_kinds_; }
  /// Number of free variables (the optimizer's dimension).
  int num_free() const;
  /// Names of the free variables, in optimizer order.
  std::vector<std::string> free_names() const;

  /// Initial point in optimizer coordinates ([0,1] per free variable).
  Eigen::VectorXd initial_point() const;
  /// Physical values of every variable (fixed and free) at optimizer point x.
  std::map<std::string, double> ToPhysical(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Optimizer coordinates of physical free-variable values (inverse of ToPhysical).
  Eigen::VectorXd ToOptimizer(const std::map<std::string, double>& physical) const;

  /// The FRLQ weights at x (controller() == kFrlq; ContractError otherwise). Not validated.
  FrlqWeights ToWeights(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// The PD gains at x (controller() == kPd).
  PdGains ToPdGains(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  /// True when r and q are both free (degenerate: only q/r² matters).
  bool r_and_q_both_free() const;

 private:
  ControllerKind controller_ = ControllerKind::kFrlq;
  std::vector<DesignVariable> variables_;
  std::vector<SectionKind> section_kinds_;
  const DesignVariable* Find(const std::string& name) const;
};

/// Builds FRLQ weights from physical design-variable values (names as in DesignSpace).
FrlqWeights WeightsFromValues(const std::map<std::string, double>& values,
                              const std::vector<SectionKind>& section_kinds);

}  // namespace frlq
