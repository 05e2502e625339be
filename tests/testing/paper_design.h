// Shared test helper: the design example of Lee & Rutherford (1999), Section 4 -- the 2-state
// design model of eq. (1) and the published Table 2 weights. These are facts of the paper's
// problem, so they live here (and in problems/iibm_axis1, configs/paper_table2.yaml), not in the
// library, which only knows the general first-order weight (control/frequency_weight.h,
// MakeFirstOrderWeights).
#pragma once

#include <Eigen/Dense>

#include "control/frequency_weight.h"
#include "linear/state_space.h"

namespace frlq {

/// The design model of Section 4 (eq. 1 in state form), states [position_m, velocity_m_s],
/// input "command", output "position_m".
enum class PaperDesignModel {
  kRounded,   ///< A = [0 1; 0 -25], B = [0; 9] as printed in Section 4
  kMeasured,  ///< eq. (1): G(s) = 9.1095/(s(s + 25.133))
};

/// G(s) = b/(s (s + a)) in states [position_m, velocity_m_s]: x' = v, v' = -a v + b u; input
/// "command", output "position_m". The form of the paper's design model, at any a, b.
inline StateSpace MakeDampedDoubleIntegrator(double a, double b) {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 0.0, 1.0, 0.0, -a;
  B << 0.0, b;
  C << 1.0, 0.0;
  StateSpace model = MakeStateSpace(A, B, C);
  model.state_names = {"position_m", "velocity_m_s"};
  model.input_names = {"command"};
  model.output_names = {"position_m"};
  return model;
}

inline StateSpace MakePaperDesignModel(PaperDesignModel variant = PaperDesignModel::kRounded) {
  return variant == PaperDesignModel::kRounded ? MakeDampedDoubleIntegrator(25.0, 9.0)
                                               : MakeDampedDoubleIntegrator(25.133, 9.1095);
}

/// The paper's weights, by default its Table 2 values (alpha 0.02 s, beta 0.2 s, r 1, q 1000).
inline FrlqWeights MakePaperWeights(double alpha_s = 0.02, double beta_s = 0.20, double r = 1.0,
                                    double q = 1000.0) {
  return MakeFirstOrderWeights(alpha_s, beta_s, r, q);
}

}  // namespace frlq
