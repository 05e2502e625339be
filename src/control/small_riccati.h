// Fast path of the continuous Riccati solver (riccati.h) for small, well-conditioned LQ
// problems: the FRLQ synthesis of every design evaluation (3-5 augmented states, one input).
//
//   std::optional<RiccatiSolution> s = TrySolveSmallContinuousRiccati(A, B, Q, R, N, options);
//   if (!s) { ContinuousRiccatiSolver solver(options); solver.compute(A, B, Q, R, N); ... }
//
// Same equation, contract and meaning of every RiccatiSolution field as
// ContinuousRiccatiSolver; the fast path either returns a solution that passes the full
// solver's acceptance tests or returns std::nullopt, and the caller then runs the full solver,
// which alone produces the refusals, diagnoses and their messages. It never refuses a problem.
//
// Method (fixed-capacity Eigen matrices, no heap allocation inside):
//  1. Cross term eliminated as in riccati.cc (A_r, Q_r, G).
//  2. Stabilizing X0 from the matrix sign function of the Hamiltonian H = [A_r, -G; -Q_r, -A_r']
//     (Newton iteration Z <- (cZ + (cZ)^-1)/2 with determinant scaling c; Roberts 1971, Byers
//     1987): W = sign(H), [W12; W22 + I] X = -[W11 + I; W21] by least squares.
//  3. Newton-Kleinman steps (at least one) with the Lyapunov equations solved as linear systems
//     in the n(n+1)/2 entries of the symmetric correction (tiny for n <= 6).
//  4. The full solver's acceptance tests and estimates, with the same definitions: relative
//     residual <= relative_residual_tolerance; every closed-loop pole Re p <
//     -imaginary_axis_tolerance max(1, |p|) and |Re p| above 100 eps ||H||_1; X positive
//     semidefinite; the first-order gain error estimate at most max_forward_error_estimate and,
//     when extended_precision_refinement is on, at most extended_refinement_gain_error (else the
//     full solver would refine further, so its result is the one to return).
// Declines (std::nullopt), leaving the problem to the full solver, when: n > 6 or m > 3; an
// input is non-finite, asymmetric or R is not clearly positive definite; Q_r is not clearly
// positive semidefinite; options.allow_indefinite_q or max_refinement_steps == 0; a mode of A_r
// on or right of the imaginary axis is seen by Q_r less than 1e-3 relative (the full solver's
// detectability refusal is decided at 1e-13 on its balanced data; a mode seen at 1e-3 unscaled
// is detectable under any balancing with factors spread less than ~1e5); the sign iteration
// does not converge in 40 steps (eigenvalues near the axis); the condition estimate exceeds
// 1e8 (badly conditioned equations go to the full solver and its extended-precision stages);
// any acceptance test fails.
//
// RiccatiSolution::method is "sign-newton". Agreement with the full solver on random draws:
// tests/control/small_riccati_test.cc.
#pragma once

#include <Eigen/Dense>
#include <optional>

#include "control/riccati.h"

namespace frlq {

/// Largest state and input dimensions the fast path takes.
inline constexpr int kSmallRiccatiMaxStates = 6;
inline constexpr int kSmallRiccatiMaxInputs = 3;

/// Shapes as for ContinuousRiccatiSolver::compute (N may be empty). Never throws on bad data
/// (declines instead).
std::optional<RiccatiSolution> TrySolveSmallContinuousRiccati(
    const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
    const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
    const Eigen::Ref<const Eigen::MatrixXd>& N, const RiccatiOptions& options);

}  // namespace frlq
