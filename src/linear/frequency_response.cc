#include "linear/frequency_response.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "core/input_error.h"
#include "linear/balancing.h"

namespace frlq {
namespace {

using Complex = std::complex<double>;

// LU factorization of s I - H, H upper Hessenberg, in O(n^2). Gaussian elimination with partial
// pivoting: in column k only rows k and k+1 are nonzero at or below the diagonal, so each step
// compares two candidates, optionally swaps the two rows (the fill stays inside the Hessenberg
// band, so U is upper triangular), and eliminates one entry with one multiplier. At an exact pole
// on the contour a pivot is zero and the solve returns inf/nan, which is the right answer there.
struct HessenbergLu {
  Eigen::MatrixXcd U;
  Eigen::VectorXcd multipliers;
  std::vector<char> swapped;

  explicit HessenbergLu(Eigen::Index n) : U(n, n), multipliers(n), swapped(n, 0) {}

  void Factor(const Eigen::MatrixXcd& H, Complex s) {
    const Eigen::Index n = H.rows();
    U.noalias() = -H;
    U.diagonal().array() += s;
    for (Eigen::Index k = 0; k + 1 < n; ++k) {
      swapped[k] = std::abs(U(k + 1, k)) > std::abs(U(k, k));
      if (swapped[k]) {
        for (Eigen::Index j = k; j < n; ++j) std::swap(U(k, j), U(k + 1, j));
      }
      const Complex pivot = U(k, k);
      const Complex l = pivot == Complex(0.0, 0.0) ? Complex(0.0, 0.0) : U(k + 1, k) / pivot;
      multipliers(k) = l;
      U(k + 1, k) = 0.0;
      if (l != Complex(0.0, 0.0)) {
        for (Eigen::Index j = k + 1; j < n; ++j) U(k + 1, j) -= l * U(k, j);
      }
    }
  }

  // Overwrites x (n) with (s I - H)^{-1} x: apply the row swaps and multipliers, then back
  // substitution with U.
  void Solve(Eigen::Ref<Eigen::VectorXcd> x) const {
    const Eigen::Index n = U.rows();
    for (Eigen::Index k = 0; k + 1 < n; ++k) {
      if (swapped[k]) std::swap(x(k), x(k + 1));
      x(k + 1) -= multipliers(k) * x(k);
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      Complex sum = x(i);
      for (Eigen::Index c = i + 1; c < n; ++c) sum -= U(i, c) * x(c);
      x(i) = sum / U(i, i);
    }
  }
};

// Fixed-precision iterative refinement. The Hessenberg reduction's rounding error is of size
// eps ||A_b|| in EVERY entry, including entries that are exactly zero or one in the physical
// model; for a stiff chain (||A_b|| ~ 1e8, slow modes ~ 1 rad/s) that costs up to 1e-7 relative
// accuracy at low frequency and all accuracy in a deep roll-off (measured: relative error > 1 at
// 1e8 rad/s, where the response is 27 decades below its DC value). Computing the residual
// r = b - (s I - A_b) x with the balanced matrix itself, whose rounding is componentwise
// (exact zeros contribute nothing), and correcting with the Hessenberg factorization brings the
// solution to the accuracy set by the componentwise conditioning (Skeel 1980; Higham, Accuracy and
// Stability, ch. 12). Each step costs O(n^2). Steps stop when the residual stops decreasing; a step
// that increased it is undone.
constexpr int kMaxRefinementSteps = 5;
// A correction below 4 unit roundoffs of the solution cannot improve it further.
constexpr double kConvergedCorrection = 4.0 * std::numeric_limits<double>::epsilon() / 2.0;

struct RefinementWorkspace {
  HessenbergLu lu;
  Eigen::VectorXcd x, x_previous, r, y;
  explicit RefinementWorkspace(Eigen::Index n) : lu(n), x(n), x_previous(n), r(n), y(n) {}
};

// On return ws.x holds (s I - A_b)^{-1} b in balanced coordinates; ws.lu must already be
// factored for s.
void SolveRefined(const Eigen::MatrixXd& A_balanced, const Eigen::MatrixXd& Q,
                  const Eigen::Ref<const Eigen::VectorXcd>& b,
                  const Eigen::Ref<const Eigen::VectorXcd>& Qtb, Complex s,
                  RefinementWorkspace& ws) {
  ws.y = Qtb;
  ws.lu.Solve(ws.y);
  ws.x.noalias() = Q * ws.y;
  double best_residual = std::numeric_limits<double>::infinity();
  for (int step = 0; step <= kMaxRefinementSteps; ++step) {
    ws.r.noalias() = A_balanced * ws.x;
    ws.r += b - s * ws.x;
    const double residual = ws.r.cwiseAbs().maxCoeff();
    if (!(residual < best_residual)) {
      if (step > 0) ws.x = ws.x_previous;  // the last correction did not help: undo it
      break;
    }
    best_residual = residual;
    if (step == kMaxRefinementSteps || residual == 0.0) break;
    ws.y.noalias() = Q.transpose() * ws.r;
    ws.lu.Solve(ws.y);
    ws.x_previous = ws.x;
    ws.x.noalias() += Q * ws.y;
    // Converged: the correction is at the rounding level of x (Q is orthogonal, so |y| ~ |dx|).
    if (ws.y.cwiseAbs().maxCoeff() <= kConvergedCorrection * ws.x.cwiseAbs().maxCoeff()) break;
  }
}

Complex FrequencyVariable(double omega_rad_s, double sample_time_s) {
  if (sample_time_s > 0.0) return std::polar(1.0, omega_rad_s * sample_time_s);
  return Complex(0.0, omega_rad_s);
}

}  // namespace

// Derivation: with D_b the balancing scaling (A = D_b A_b D_b^{-1}) and Q orthogonal with
// A_b = Q H Q^T, (sI - A)^{-1} = D_b Q (sI - H)^{-1} Q^T D_b^{-1}, so
//   G(s) = (C D_b Q) (sI - H)^{-1} (Q^T D_b^{-1} B) + D.
// Balancing first makes the Householder reduction's backward error (proportional to ||A_b||)
// small relative to every entry of the stiff model; the per-frequency solve is then backward
// stable for the Hessenberg matrix with partial pivoting.
FrequencyResponseEvaluator::FrequencyResponseEvaluator(const StateSpace& system) {
  std::string error;
  Require(system.IsValid(&error), "FrequencyResponseEvaluator: invalid system: " + error);
  sample_time_s_ = system.sample_time_s;
  D_ = system.D.cast<Complex>();
  const Eigen::Index n = system.num_states();
  if (n == 0) {
    H_.resize(0, 0);
    QtB_.resize(0, system.num_inputs());
    CQ_.resize(system.num_outputs(), 0);
    return;
  }
  const BalancedMatrix balanced = BalanceMatrix(system.A);
  const Eigen::MatrixXd Bb = balanced.scaling.cwiseInverse().asDiagonal() * system.B;
  const Eigen::MatrixXd Cb = system.C * balanced.scaling.asDiagonal();
  Eigen::HessenbergDecomposition<Eigen::MatrixXd> hessenberg(balanced.balanced);
  const Eigen::MatrixXd Q = hessenberg.matrixQ();
  Eigen::MatrixXd H = hessenberg.matrixH();
  // matrixH() returns exact zeros below the subdiagonal; make sure (the solver relies on it).
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 2; i < n; ++i) H(i, j) = 0.0;
  }
  H_ = H.cast<Complex>();
  QtB_ = (Q.transpose() * Bb).cast<Complex>();
  CQ_ = (Cb * Q).cast<Complex>();
  A_balanced_ = balanced.balanced;
  Q_ = Q;
  B_balanced_ = Bb.cast<Complex>();
  C_balanced_ = Cb.cast<Complex>();
}

Eigen::MatrixXcd FrequencyResponseEvaluator::Evaluate(double omega_rad_s) const {
  Require(std::isfinite(omega_rad_s), "FrequencyResponseEvaluator::Evaluate: omega not finite");
  const Eigen::Index n = H_.rows();
  if (n == 0) return D_;
  const Complex s = FrequencyVariable(omega_rad_s, sample_time_s_);
  RefinementWorkspace ws(n);
  ws.lu.Factor(H_, s);
  Eigen::MatrixXcd G = D_;
  for (Eigen::Index j = 0; j < D_.cols(); ++j) {
    SolveRefined(A_balanced_, Q_, B_balanced_.col(j), QtB_.col(j), s, ws);
    G.col(j).noalias() += C_balanced_ * ws.x;
  }
  return G;
}

Eigen::VectorXcd FrequencyResponseEvaluator::Evaluate(
    const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s, Eigen::Index output,
    Eigen::Index input) const {
  Require(output >= 0 && output < D_.rows(), "FrequencyResponseEvaluator::Evaluate: output index " +
                                                 std::to_string(output) + " outside [0, " +
                                                 std::to_string(D_.rows()) + ")");
  Require(input >= 0 && input < D_.cols(), "FrequencyResponseEvaluator::Evaluate: input index " +
                                               std::to_string(input) + " outside [0, " +
                                               std::to_string(D_.cols()) + ")");
  Require(omega_rad_s.allFinite(), "FrequencyResponseEvaluator::Evaluate: omega not finite");
  const Eigen::Index n = H_.rows();
  Eigen::VectorXcd response(omega_rad_s.size());
  if (n == 0) {
    response.setConstant(D_(output, input));
    return response;
  }
  RefinementWorkspace ws(n);  // allocated once for all frequencies
  for (Eigen::Index k = 0; k < omega_rad_s.size(); ++k) {
    const Complex s = FrequencyVariable(omega_rad_s(k), sample_time_s_);
    ws.lu.Factor(H_, s);
    SolveRefined(A_balanced_, Q_, B_balanced_.col(input), QtB_.col(input), s, ws);
    response(k) = C_balanced_.row(output).transpose().cwiseProduct(ws.x).sum() + D_(output, input);
  }
  return response;
}

Eigen::VectorXcd FrequencyResponse(const StateSpace& system,
                                   const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
                                   Eigen::Index output, Eigen::Index input) {
  return FrequencyResponseEvaluator(system).Evaluate(omega_rad_s, output, input);
}

Eigen::VectorXd LogSpace(double lo, double hi, int n) {
  Require(std::isfinite(lo) && std::isfinite(hi) && lo > 0.0 && hi > 0.0,
          "LogSpace: lo and hi must be finite and positive, got lo = " + std::to_string(lo) +
              ", hi = " + std::to_string(hi));
  Require(n >= 1, "LogSpace: n must be >= 1, got " + std::to_string(n));
  Eigen::VectorXd values(n);
  if (n == 1) {
    values(0) = lo;
    return values;
  }
  const double log_lo = std::log10(lo), log_hi = std::log10(hi);
  for (int i = 0; i < n; ++i) {
    values(i) = std::pow(10.0, log_lo + (log_hi - log_lo) * i / (n - 1));
  }
  values(0) = lo;  // exact endpoints, independent of rounding in pow/log10
  values(n - 1) = hi;
  return values;
}

BodeData Bode(const StateSpace& system, const Eigen::Ref<const Eigen::VectorXd>& omega_rad_s,
              Eigen::Index output, Eigen::Index input) {
  const Eigen::VectorXcd response = FrequencyResponse(system, omega_rad_s, output, input);
  BodeData bode;
  bode.omega_rad_s = omega_rad_s;
  bode.magnitude_db.resize(response.size());
  bode.phase_deg.resize(response.size());
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double previous = 0.0;
  for (Eigen::Index k = 0; k < response.size(); ++k) {
    bode.magnitude_db(k) = 20.0 * std::log10(std::abs(response(k)));
    double phase = std::arg(response(k));
    if (k > 0) {
      // Unwrap: add the multiple of 2 pi that brings the jump from the previous sample into
      // [-pi, pi).
      phase -= kTwoPi * std::floor((phase - previous + std::numbers::pi) / kTwoPi);
    }
    previous = phase;
    bode.phase_deg(k) = phase * 180.0 / std::numbers::pi;
  }
  return bode;
}

}  // namespace frlq
