// Frequency response of stiff, badly scaled state-space models.
//
// Evaluates H(jw) = C (jw I - A)^{-1} B + D (continuous) or C (e^{jwT} I - A)^{-1} B + D
// (discrete) without forming transfer-function polynomials: A is balanced and reduced once to
// upper Hessenberg form H = Q' A Q, and each frequency solves the shifted Hessenberg system
// (s I - H) X = Q' B in O(n^2). This stays accurate when the entries of A span 1e-6..1e10, as in
// a 13-state belt-axis model, where polynomial coefficients lose every significant digit.
// Each solve is followed by a few O(n^2) steps of iterative refinement whose residual is computed
// with the balanced (not the Hessenberg) matrix, so the structural zeros of A are respected and
// deep roll-offs (|H| many decades below ||C|| ||B|| / w) keep their relative accuracy.
// At an exact pole on the evaluation contour the result is non-finite (inf/nan), not an error.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "linear/state_space.h"

namespace frlq {

/// Reusable evaluator (balancing + Hessenberg done once in the constructor).
class FrequencyResponseEvaluator {
 public:
  explicit FrequencyResponseEvaluator(const StateSpace& system);
  /// Full p×m response matrix at angular frequency omega_rad_s (rad/s).
  Eigen::MatrixXcd Evaluate(double omega_rad_s) const;
  /// Response of one output to one input at each frequency (rad/s).
  Eigen::VectorXcd Evaluate(const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
                            Eigen::Index output, Eigen::Index input) const;

 private:
  Eigen::MatrixXcd H_;    // Hessenberg form of the balanced A
  Eigen::MatrixXcd QtB_;  // transformed B
  Eigen::MatrixXcd CQ_;   // transformed C
  Eigen::MatrixXcd D_;
  double sample_time_s_ = 0.0;
  // For iterative refinement in balanced coordinates: A_b = D^{-1} A D, Q, D^{-1} B, C D.
  Eigen::MatrixXd A_balanced_;
  Eigen::MatrixXd Q_;
  Eigen::MatrixXcd B_balanced_;
  Eigen::MatrixXcd C_balanced_;
};

/// One-shot convenience: response of output `output` to input `input` at omega_rad_s.
Eigen::VectorXcd FrequencyResponse(const StateSpace& system,
                                   const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
                                   Eigen::Index output = 0, Eigen::Index input = 0);

/// n logarithmically spaced points from lo to hi inclusive (like numpy.logspace on the values).
Eigen::VectorXd LogSpace(double lo, double hi, int n);

/// Magnitude in dB and unwrapped phase in degrees of a response sampled at increasing
/// frequencies (phase unwrapping follows the sample order).
struct BodeData {
  Eigen::VectorXd omega_rad_s;
  Eigen::VectorXd magnitude_db;
  Eigen::VectorXd phase_deg;
};
BodeData Bode(const StateSpace& system, const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
              Eigen::Index output = 0, Eigen::Index input = 0);

}  // namespace frlq
