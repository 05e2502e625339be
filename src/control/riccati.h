// Continuous-time algebraic Riccati equation with cross term (the LQR equation).
//
//   A'X + XA - (XB + N) R^{-1} (B'X + N') + Q = 0,   K = R^{-1}(B'X + N'),   u = -K x
//
// minimizes J = ∫ x'Qx + 2x'Nu + u'Ru dt for x' = Ax + Bu. Shapes: A n×n, B n×m, Q n×n symmetric,
// R m×m symmetric positive definite, N n×m. The solver follows Eigen's decomposition style:
//
//   ContinuousRiccatiSolver solver;
//   solver.compute(A, B, Q, R, N);
//   if (solver.info() != RiccatiStatus::kSuccess) { ...solver.message()... }
//   const RiccatiSolution& s = solver.solution();
//
// It never returns a matrix silently when there is no stabilizing solution: Hamiltonian
// eigenvalues on or near the imaginary axis, unstabilizable or undetectable modes, an indefinite
// Q - N R^{-1} N', or a residual that refinement cannot bring down all give a non-success status.
//
// The discrete-time equation (DARE, for direct digital design at the sampling rate)
//
//   X = A'XA - (A'XB + N)(R + B'XB)^{-1}(B'XA + N') + Q,   K = (R + B'XB)^{-1}(B'XA + N')
//
// minimizes sum x'Qx + 2x'Nu + u'Ru for x+ = Ax + Bu, u = -Kx; DiscreteRiccatiSolver has the same
// interface, statuses and guarantees (unit circle in place of the imaginary axis).
//
// Method and guarantees (details in riccati.cc):
//  * Schur method on the symplectically balanced Hamiltonian (CARE) or on the Cayley transform
//    (L + sM)^{-1}(L - sM), s = +-1 whichever is better conditioned, of the symplectic pencil
//    L - zM (DARE; Cayley maps the unit disc to the left half-plane, so the same ordered Schur
//    code applies and no QZ with reordering is needed; A may be singular).
//  * Refinement: Newton-Kleinman (CARE, Lyapunov steps) / Hewer (DARE, Stein steps) from the
//    Schur gain, which also repairs a Schur solution that is inaccurate. Fallback when the
//    Schur solution does not give a stabilizing gain: the Schur step is repeated on the
//    unbalanced Hamiltonian (balancing can hurt when D spreads over many decades); if that
//    fails too, or Newton from the Schur X stalls above the residual tolerance, Newton-Kleinman
//    is restarted from a stabilizing gain made by Bass's method on the unstable modes (CARE;
//    Newton converges from any stabilizing gain, so this is the path that does not depend on
//    the accuracy of the invariant subspace) and the better result is kept (method
//    "newton-restart"). Only when no stabilizing iterate exists is the problem diagnosed.
//    Chosen over SLICOT (libslicot-dev) to keep the control layer's only dependency Eigen.
//  * Diagnosis of a refusal by scale-invariant PBH tests on the balanced data: for each
//    eigenvalue of A - BR^{-1}N' on or outside the stability boundary, the smallest singular
//    value of [A~ - lambda I, G~/||G~|| ||A~||] (stabilizability) and of
//    [A~ - lambda I; Q~/||Q~|| ||A~||] (detectability), relative to ||A~|| + |lambda|. A property of
//    the problem (kNoStabilizingSolution: "not stabilizable", "not detectable", eigenvalues on the
//    imaginary axis / unit circle) is told apart from a numerical failure (kIllConditioned).
//    A PBH test that fails in double is recomputed in long double (eigenvalue and sigma_min,
//    tolerance pbh_tolerance x sqrt(eps_long / eps)); the property is claimed only when long
//    double confirms it. Otherwise the problem is "numerically undecidable at double precision"
//    (kIllConditioned, the message gives both sigma_min values, the margin and the tolerances):
//    the whole solve is first repeated with the Schur step in long double (method prefix
//    "long-double-") and returned if it passes every check. If not, a certified long double solve
//    follows (method "long-double-schur-near-axis", with resolve_near_axis and
//    extended_precision_refinement): Schur step, Newton steps with their Lyapunov (Stein)
//    corrections, and the closed-loop eigenvalues of the returned double K all in long double,
//    each eigenvalue accepted only with a margin above its first-order perturbation bound
//    10 n kappa_i eps_long ||A - BK||. CAREX 2.8 at eps = 1e-8 (optimal loop stable by 5e-17,
//    which double precision cannot resolve) is solved so to K error 8e-13; its closed_loop_poles
//    come from long double, and a double eigensolver applied to A - BK may put them on either
//    side of the axis. Margins below the bound (CAREX 2.8 at eps = 1e-9: 5e-19) stay refused as
//    kIllConditioned, never as a property of the problem.
//  * Condition estimate (as SLICOT SB02RD's sep-based estimate): theta = ||Omega^{-1}||_2 of the
//    closed-loop Lyapunov (Stein) operator, exact for this positive operator as
//    ||Omega^{-1}(I)||_2 (one extra triangular solve), and
//      cond = theta (||Q|| + 2||A|| ||X|| + ||G|| ||X||^2) / ||X||          (CARE, Byers 1985)
//      cond = theta (||Q|| + ||A||^2 ||X|| + ||A||^2 ||G|| ||X||^2) / ||X|| (DARE)
//    (Frobenius norms: an upper estimate) and the first-order forward error, the size of the
//    next Newton correction ||Omega^{-1}(Res)|| / ||X||, which is what forward_error_estimate
//    reports and what max_forward_error_estimate limits.
#pragma once

#include <Eigen/Dense>
#include <string>

#include "core/input_error.h"  // ContractError (thrown by solution())

namespace frlq {

enum class RiccatiStatus {
  kSuccess,
  kInvalidInput,           ///< shapes, non-finite entries, R not symmetric positive definite
  kNoStabilizingSolution,  ///< Hamiltonian has eigenvalues on/near the imaginary axis, or the
                           ///< stable invariant subspace is not a graph (X1 singular)
  kNotConverged,           ///< residual above tolerance after refinement
  /// Numerical failure, not a property of the problem: a stabilizing solution appears to exist
  /// (the PBH tests pass) but it could not be computed to the required accuracy (inaccurate
  /// subspace, forward error estimate above RiccatiOptions::max_forward_error_estimate), or a
  /// PBH test fails in double but not in long double ("numerically undecidable at double
  /// precision", with the PBH margin and tolerances in the message).
  kIllConditioned,
};
const char* ToString(RiccatiStatus status);

struct RiccatiOptions {
  /// Hamiltonian eigenvalues with |Re λ| <= imaginary_axis_tolerance·max(1, |λ|) are treated as
  /// on the imaginary axis (no stabilizing solution). So are those with |Re λ| below
  /// 100·eps·||H~||_1 (H~ the scaled Hamiltonian), which no backward-stable eigensolver can tell
  /// from the axis. Closed-loop poles must satisfy Re p < -imaginary_axis_tolerance·max(1, |p|).
  /// Range (0, 1e-3]. Default 1e-10.
  double imaginary_axis_tolerance = 1e-10;
  /// Maximum Newton-Kleinman refinement steps after the Schur solution. >= 0. Default 10.
  int max_refinement_steps = 10;
  /// Required relative residual
  /// ||Res||_F / (||Q||_F + ||A'X||_F + ||XA||_F + ||(XB+N)R^-1(B'X+N')||_F).
  /// Range (0, 1). Default 1e-10.
  double relative_residual_tolerance = 1e-10;
  /// Apply symplectic diagonal scaling (balancing) to the Hamiltonian before the Schur step.
  bool scale_hamiltonian = true;
  /// Largest accepted condition-number estimate of U11, the top block of the (scaled) stable
  /// invariant subspace basis [U11; U21]. Above it the subspace is treated as not the graph of an
  /// X (unstabilizable mode, or X unbounded) -> kNoStabilizingSolution. cond(U11) is about
  /// sqrt(1 + ||X~||^2) for the scaled X~, so 1e12 accepts any X representable to ~4 digits.
  /// Range >= 1. Default 1e12.
  double max_subspace_condition = 1e12;
  /// A mode v of A - BR^-1N' with eigenvalue in the closed right half-plane (within
  /// imaginary_axis_tolerance) is undetectable when ||(Q - NR^-1N') v|| <= this times
  /// ||Q - NR^-1N'||_2 (v unit) -> kNoStabilizingSolution. Such a problem does have a stabilizing
  /// CARE solution, but it is not the LQ optimum (the unseen mode costs nothing uncontrolled), so
  /// it is refused by design. Relative to the BALANCED Q (state scaling does not change it) and
  /// only a few hundred ulps above rounding: a mode seen by an eigenvalue of Q twelve decades
  /// below ||Q|| (ratio 1e-12) is detectable. (The former default 1e-10 refused such Q.)
  /// A verdict of "undetectable" is confirmed in long double before the refusal (eigenvector
  /// and ||Q v|| recomputed from the exact double data, threshold scaled by eps_long/eps_double):
  /// a mode seen at the rounding level of double only (CAREX 2.6 at eps = 1e8, Q eigenvalues
  /// 1e-8 .. 1e8) is detectable and the problem is solved.
  /// Range (0, 1). Default 1e-13.
  double detectability_tolerance = 1e-13;
  /// Tolerance of the PBH rank tests that name the cause of a refusal: a mode lambda is
  /// uncontrollable (unobservable) when sigma_min of the scaled PBH matrix is below this times
  /// (||A~|| + |lambda|). Used only to diagnose, never to refuse a problem the Schur path solved.
  /// Range (0, 1). Default 1e-8 (square root of eps: the accuracy to which a singular value of a
  /// matrix perturbed by rounding can be resolved near a multiple eigenvalue). A failed test is
  /// confirmed in long double at this tolerance times sqrt(eps_long / eps) = 0.0156 -- or, when
  /// smaller, at the data-rounding level 100 n (1 + kappa) eps, kappa the mode's eigenvalue
  /// condition number (a well-conditioned mode's sigma_min above it is a property of the data as
  /// given) -- before a property is claimed (else the refusal is kIllConditioned, "numerically
  /// undecidable").
  double pbh_tolerance = 1e-8;
  /// A solution whose first-order relative error estimate of the GAIN (gain_error_estimate)
  /// exceeds this is refused as kIllConditioned instead of being returned. The gain, not X, is
  /// tested because K is what a design uses and is often far better conditioned than X (CAREX 2.8
  /// at eps = 1e-6: X error 4e-4, K error 3e-10). Range (0, 1]. Default 1e-6.
  double max_forward_error_estimate = 1e-6;
  /// General (not LQ) Riccati equation: accept an indefinite Q - N R^-1 N' (H-infinity type
  /// equations such as CAREX 2.5) and return the stabilizing solution if it exists; X need not
  /// be positive semidefinite and no detectability test is made. Default false (LQ contract:
  /// Q - N R^-1 N' >= 0, X >= 0).
  bool allow_indefinite_q = false;
  /// When eigenvalues within imaginary_axis_tolerance of the boundary are seen but the PBH
  /// tests show the problem stabilizable and detectable (so, with Q - NR^-1N' >= 0, a
  /// stabilizing solution exists), solve again with the boundary threshold at the rounding level
  /// (4 eps, and 100 eps ||H~||) and return that solution if it passes every check, the gain
  /// error estimate included (method gets the suffix "-near-axis"); otherwise kIllConditioned.
  /// CAREX 2.8 at eps = 1e-6 (eigenvalues 5e-13 from the axis) is solved so to K error 3e-10.
  /// false: refuse such problems as kIllConditioned. Default true.
  bool resolve_near_axis = true;
  /// When the double-precision result would be refused as kNotConverged (relative residual
  /// above relative_residual_tolerance) or kIllConditioned (gain_error_estimate above
  /// max_forward_error_estimate), refine it by Newton-Kleinman (CARE) / Hewer (DARE) steps whose
  /// residual, X and K are computed in long double (x87 80-bit extended precision, eps 5.4e-20;
  /// the correction equations stay in double: mixed-precision iterative refinement). The result
  /// is returned only if its extended-precision residual and its gain error estimate (plus one
  /// ulp for the rounding to double) pass the same tests; method gets the suffix "-extended" and
  /// residual_norm / relative_residual are those of the extended iterate. Runs only on the
  /// refusal path, so well-conditioned problems cost the same; max_refinement_steps = 0 turns it
  /// off like every other refinement. Up to 20 extended steps. Default true.
  bool extended_precision_refinement = true;
  /// The extended-precision refinement also runs on a result that would be accepted when its
  /// gain error estimate exceeds this, and is kept when it lowers the estimate. Range (0, 1].
  /// Default 1e-10: two decades under the 1e-8 K accuracy the benchmark collections are held to
  /// (tests/control/riccati_collections_test.cc), so that the returned accuracy does not depend
  /// on whether the double stage landed just below or just above max_forward_error_estimate
  /// (which differed between compilers on DAREX 2.1 at 1e12). Costs nothing on well-conditioned
  /// problems (their estimates are ~1e-14).
  double extended_refinement_gain_error = 1e-10;

  bool IsValid(std::string* error) const;
};

struct RiccatiSolution {
  Eigen::MatrixXd X;  ///< stabilizing solution, n×n symmetric positive semidefinite
  Eigen::MatrixXd K;  ///< optimal gain R^{-1}(B'X + N'), m×n
  Eigen::VectorXcd closed_loop_poles;  ///< eigenvalues of A - BK
  double residual_norm = 0.0;          ///< ||A'X + XA - (XB+N)R^{-1}(B'X+N') + Q||_F
  double relative_residual = 0.0;      ///< as in RiccatiOptions::relative_residual_tolerance
  int refinement_steps = 0;            ///< Newton-Kleinman (Hewer) steps taken
  /// Relative condition number estimate of X (see the header comment); >= 1.
  double condition_estimate = 0.0;
  /// Estimated relative error ||X - X_exact||_F / ||X||_F: the size of the next Newton
  /// correction ||Omega^{-1}(Res)||_F / ||X||_F (first order; includes the rounding of Res).
  double forward_error_estimate = 0.0;
  /// Estimated relative error ||K - K_exact||_F / ||K||_F, first order from the same correction
  /// dX (CARE dK = R^-1 B' dX; DARE dK = (R + B'XB)^-1 B' dX (A - BK)), relative to
  /// max(||K||_F, 1e-3 ||M||_F ||X||_F) with M the map X -> K (R^-1 B', or (R + B'XB)^-1 B' times
  /// ||A - BK||), so a gain that is zero to rounding (DAREX 4.1) is not "100% wrong".
  /// Compared with RiccatiOptions::max_forward_error_estimate.
  double gain_error_estimate = 0.0;
  /// Norm-based estimate of the same relative gain error, ||M||_F ||dX||_F / (gain scale), with
  /// M the map X -> K (CARE R^-1 B'; DARE (R + B'XB)^-1 B' times ||A - BK||_F); >=
  /// gain_error_estimate. It ignores the direction of dX, which the first-order estimate takes
  /// from the rounded residual: when that residual is rounding noise the first-order estimate
  /// can be far too low (measured on the CAREX, chain and wide-spectrum collections: actual K
  /// error up to 1e7 times gain_error_estimate (CAREX 2.7 at eps = 1e-9; 1.7e6 on the stiff
  /// chains), at most 11 times this one under GCC 12 -O3 and 32 times under clang 14 -O1), while this one can
  /// be far too high (up to ~1e5 times the actual error). Read the two as a range; only
  /// gain_error_estimate is compared with max_forward_error_estimate.
  double gain_error_norm_estimate = 0.0;
  /// theta = ||Omega^{-1}||_2 for the closed-loop Lyapunov (Stein) operator Omega; 1/theta is
  /// the separation sep(A_c', -A_c) (discrete: sep of the Stein operator).
  double inverse_separation = 0.0;
  /// How the solution was obtained: "schur", "schur-unbalanced" (fallback) or "newton-restart",
  /// with the suffixes "-near-axis" / "-extended" (see RiccatiOptions) and the prefix
  /// "long-double-" for the extended-precision Schur retry, or "long-double-schur-near-axis" for
  /// the certified long double solve, whose loop stability is certified in long double only
  /// (see the header comment).
  std::string method;
};

class ContinuousRiccatiSolver {
 public:
  explicit ContinuousRiccatiSolver(const RiccatiOptions& options = {});

  /// Solves; N may be an empty matrix (taken as zero). Returns *this.
  ContinuousRiccatiSolver& compute(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                   const Eigen::Ref<const Eigen::MatrixXd>& B,
                                   const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                   const Eigen::Ref<const Eigen::MatrixXd>& R,
                                   const Eigen::Ref<const Eigen::MatrixXd>& N = Eigen::MatrixXd());

  RiccatiStatus info() const { return status_; }
  /// Human-readable reason for a non-success status (names the violated condition and values).
  const std::string& message() const { return message_; }
  /// The solution; throws ContractError unless info() == kSuccess.
  const RiccatiSolution& solution() const;

 private:
  RiccatiOptions options_;
  RiccatiStatus status_ = RiccatiStatus::kInvalidInput;
  std::string message_ = "compute() not called";
  RiccatiSolution solution_;
};

/// Drake-style convenience: the solution, or throws std::runtime_error with the solver's
/// message when the status is not kSuccess.
RiccatiSolution SolveContinuousRiccati(
    const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
    const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
    const Eigen::Ref<const Eigen::MatrixXd>& N = Eigen::MatrixXd(),
    const RiccatiOptions& options = {});

/// Discrete-time algebraic Riccati equation (see the header comment). Shapes as for the CARE;
/// R must be symmetric positive definite (DARE problems with singular R, solvable when
/// R + B'XB > 0, need the extended pencil and are refused as kInvalidInput). The options are
/// those of the CARE with the unit circle for the imaginary axis: eigenvalues with
/// ||z| - 1| <= imaginary_axis_tolerance max(1, |z|) count as on the circle, closed-loop poles
/// must satisfy |p| < 1 - imaginary_axis_tolerance. residual and relative_residual refer to
///   Res = A'XA - (A'XB + N) K + Q - X,
///   relative = ||Res||_F / (||X||_F + ||A'XA||_F + ||(A'XB + N) K||_F + ||Q||_F).
class DiscreteRiccatiSolver {
 public:
  explicit DiscreteRiccatiSolver(const RiccatiOptions& options = {});

  /// Solves; N may be an empty matrix (taken as zero). Returns *this.
  DiscreteRiccatiSolver& compute(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                 const Eigen::Ref<const Eigen::MatrixXd>& B,
                                 const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                 const Eigen::Ref<const Eigen::MatrixXd>& R,
                                 const Eigen::Ref<const Eigen::MatrixXd>& N = Eigen::MatrixXd());

  RiccatiStatus info() const { return status_; }
  const std::string& message() const { return message_; }
  /// The solution; throws ContractError unless info() == kSuccess.
  const RiccatiSolution& solution() const;

 private:
  RiccatiOptions options_;
  RiccatiStatus status_ = RiccatiStatus::kInvalidInput;
  std::string message_ = "compute() not called";
  RiccatiSolution solution_;
};

/// The DARE solution, or throws std::runtime_error with the solver's message.
RiccatiSolution SolveDiscreteRiccati(
    const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
    const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
    const Eigen::Ref<const Eigen::MatrixXd>& N = Eigen::MatrixXd(),
    const RiccatiOptions& options = {});

}  // namespace frlq
