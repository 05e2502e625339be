// A numerically robust realisation of a sampled controller for implementation on a servo card.
//
//   xc[k+1] = A xc[k] + B w[k] (+ L (u_sat - u)),   u[k] = C xc[k] + D w[k],
//   w = [reference_m, position_m, velocity_m_s] (the inputs of control/controller.h)
//
// MakeModalRealization transforms the controller to real block-diagonal (modal) form: one 1×1
// block a per real pole, one 2×2 block [[σ, ω], [−ω, σ]] per complex pair σ ± jω, each block a
// first- or second-order section in parallel, every state scaled so that its input row and
// output entry have equal norm. Falls back to the real Schur form (orthogonal transform, upper
// quasi-triangular A) when the eigenvector matrix is ill-conditioned (repeated or nearly
// repeated poles). Also gives the per-input difference equations (parallel sections and the
// full direct-form polynomials) for cards that take filter coefficients.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "linear/state_space.h"

namespace frlq {

/// One block of the realisation: states [offset, offset + size).
struct RealizationSection {
  Eigen::Index offset = 0;
  int size = 1;  ///< 1 (real pole) or 2 (complex pair)
};

/// One section's transfer function from input j, in z^-1: (b0 + b1 z^-1 + b2 z^-2) /
/// (1 + a1 z^-1 + a2 z^-2) (a2 = b2 = 0 for a first-order section).
struct SectionCoefficients {
  int input = 0;
  int section = 0;
  double b0 = 0, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

struct ControllerRealization {
  /// "real_modal" (block diagonal) or "real_schur" (quasi-triangular fallback).
  std::string form;
  /// The controller in the new coordinates (discrete; names of the inputs and output kept,
  /// states named "section_<s>_<i>").
  StateSpace system;
  /// Back-calculation gain in the new coordinates (empty when none was given).
  Eigen::VectorXd back_calculation_gain;
  /// xc_original = T xc_new.
  Eigen::MatrixXd T;
  /// 2-norm condition number of T (1 for the Schur form).
  double transform_condition = 1.0;
  std::vector<RealizationSection> sections;
  /// Parallel sections per input (real_modal only; empty for real_schur).
  std::vector<SectionCoefficients> section_coefficients;
  /// Per input j: u_j(z)/w_j(z) = num_j(z^-1) / den(z^-1), direct form, den[0] = 1, length n+1.
  Eigen::VectorXd denominator;
  std::vector<Eigen::VectorXd> numerators;
};

struct RealizationOptions {
  /// Largest condition number of the eigenvector matrix accepted for the modal form; above it
  /// the Schur form is used. Default 1e6: the modal transform then costs at most ~6 digits of
  /// the 16 of double in the coefficients, still far below any fixed-point word length.
  double max_modal_condition = 1e6;
  bool IsValid(std::string* error) const;
};

/// `controller`: discrete, valid. `back_calculation_gain`: empty or one entry per state.
/// Throws ContractError otherwise.
ControllerRealization MakeModalRealization(
    const StateSpace& controller,
    const Eigen::Ref<const Eigen::VectorXd>& back_calculation_gain = Eigen::VectorXd(),
    const RealizationOptions& options = {});

/// Coefficients of prod_i (1 - p_i z^-1) for the eigenvalues p of a real matrix (real result).
Eigen::VectorXd CharacteristicPolynomial(const Eigen::Ref<const Eigen::MatrixXd>& A);

/// Roots in z of 1 + a1 z^-1 + ... + an z^-n (companion matrix eigenvalues). a[0] must be 1.
Eigen::VectorXcd PolynomialRoots(const Eigen::Ref<const Eigen::VectorXd>& a);

}  // namespace frlq
