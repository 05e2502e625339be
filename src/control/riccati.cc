// Continuous algebraic Riccati equation with cross term: Schur method on the scaled Hamiltonian,
// Newton-Kleinman refinement, explicit refusal when no stabilizing solution exists.
//
// Method (Laub 1979; Arnold & Laub 1984; Benner, Laub & Mehrmann 1995 for the benchmark cases):
//  1. Eliminate the cross term. With u = v - R^{-1}N'x the cost x'Qx + 2x'Nu + u'Ru becomes
//     x'(Q - NR^{-1}N')x + v'Rv and the dynamics x' = (A - BR^{-1}N')x + Bv, so
//       A_r = A - B R^{-1} N',  Q_r = Q - N R^{-1} N',  G = B R^{-1} B'
//     and the CARE reads A_r'X + X A_r - X G X + Q_r = 0 with the same X; K = R^{-1}(B'X + N').
//     Q_r must be positive semidefinite for X >= 0 (else the LQ problem is not a minimization).
//  2. Hamiltonian H = [A_r, -G; -Q_r, -A_r']. Its eigenvalues are symmetric about the imaginary
//     axis; a stabilizing X exists iff none lies on the axis and the n-dimensional stable invariant
//     subspace span[U11; U21] has U11 invertible, then X = U21 U11^{-1}.
//  3. Symplectic diagonal scaling: H~ = T^{-1} H T with T = diag(D, D^{-1}), D diagonal powers of
//     two, is the state scaling x = D x~ (A~ = D^{-1} A_r D, G~ = D^{-1} G D^{-1}, Q~ = D Q_r D),
//     so it keeps the Hamiltonian structure and X = D^{-1} X~ D^{-1} exactly. D is chosen by an
//     Osborne-type sweep that balances the 1-norms of the coupled row/column pairs (i, n+i); this
//     also equalizes ||Q|| against ||G||, which is what matters for badly scaled problems.
//  4. Real Schur form of H~ (Eigen's RealSchur), made triangular by one complex rotation per 2x2
//     block, then reordered by Givens swaps of adjacent 1x1
//     diagonal entries so that the n stable eigenvalues come first (Eigen does not reorder).
//  5. X from the graph of the stable subspace, symmetrized, real part; the estimated condition of
//     U11 is checked (an ill-conditioned U11 means the subspace is numerically not a graph).
//  6. Newton-Kleinman refinement: with A_k = A - B K(X_k) Hurwitz, Res(X_k + D) = Res(X_k) +
//     A_k'D + D A_k - D G D, so solving the Lyapunov equation A_k'D + D A_k = -Res(X_k) is one
//     Newton step (quadratic convergence). The Lyapunov equation is solved by Bartels-Stewart on
//     the complex Schur form of A_k.
//  7. Checks: closed-loop poles strictly in the left half-plane with the imaginary-axis margin,
//     X positive semidefinite, relative residual below tolerance.
//
// Decision (documented in the header too): a problem with an unstable mode of A_r that Q_r does
// not see, (Q_r, A_r) not detectable, HAS a stabilizing solution of the CARE, but it is not the
// LQ optimum (leaving the mode alone costs nothing) and not the unique PSD solution. The issue asks
// to refuse such problems, so the solver reports kNoStabilizingSolution naming the mode.
#include "control/riccati.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/input_error.h"

namespace frlq {
namespace {

using Complex = std::complex<double>;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Q and R must be symmetric up to rounding of whatever produced them (e.g. C'C, products of
// weights): asymmetry above 1e-10 relative is a modelling error, not rounding.
constexpr double kSymmetryTolerance = 1e-10;
// Q_r = Q - N R^-1 N' is often exactly singular by construction (the FRLQ weight makes it rank
// deficient), so rounding leaves eigenvalues of order eps·||Q||; 1e-10 relative leaves a margin
// of about 1e5 over that and still catches a genuinely indefinite Q_r.
constexpr double kPsdTolerance = 1e-10;
// R with reciprocal condition below this cannot be inverted to useful accuracy.
constexpr double kMinRcondR = 1e3 * kEps;
// A Hamiltonian eigenvalue whose real part is below this multiple of eps·||H~||_1 cannot be
// told from the imaginary axis by a backward-stable eigensolver, whatever the relative tolerance.
constexpr double kAxisRoundoffFactor = 100.0;
// Balancing sweeps: each sweep changes factors by powers of two; 30 sweeps move any scale by
// more than 2^30 and the loop stops much earlier in practice.
constexpr int kMaxBalancingSweeps = 30;

std::string Num(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

std::string Num(Complex z) {
  char buffer[80];
  std::snprintf(buffer, sizeof buffer, "%.3g%+.3gi", z.real(), z.imag());
  return buffer;
}

std::string Shape(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
}

// Threshold below which |Re λ| counts as "on the imaginary axis".
double AxisThreshold(Complex lambda, double tolerance, double roundoff) {
  return std::max(tolerance * std::max(1.0, std::abs(lambda)), roundoff);
}

// Osborne-type balancing restricted to symplectic diagonal similarities (see step 3 above).
// Scales H in place and returns D.
Eigen::VectorXd BalanceHamiltonian(Eigen::MatrixXd& H, int n) {
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  for (int sweep = 0; sweep < kMaxBalancingSweeps; ++sweep) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      const int j = n + i;
      // Entries multiplied by f (column i, row n+i) and by 1/f (row i, column n+i).
      const double c =
          H.col(i).lpNorm<1>() + H.row(j).lpNorm<1>() - std::abs(H(i, i)) - std::abs(H(j, j));
      const double r =
          H.row(i).lpNorm<1>() + H.col(j).lpNorm<1>() - std::abs(H(i, i)) - std::abs(H(j, j));
      if (c == 0.0 || r == 0.0) continue;
      const double f = std::exp2(std::round(0.5 * std::log2(r / c)));
      if (f == 1.0 || c * f + r / f >= 0.95 * (c + r)) continue;
      H.col(i) *= f;
      H.row(i) /= f;
      H.col(j) /= f;
      H.row(j) *= f;
      d(i) *= f;
      changed = true;
    }
    if (!changed) break;
  }
  return d;
}

// Applies the unitary similarity T <- G^H T G, U <- U G on rows/columns k, k+1, where
// G = [g1, -conj(g2); g2, conj(g1)] (|g1|^2 + |g2|^2 = 1), and zeroes T(k+1, k). The caller picks
// [g1; g2] as a unit eigenvector of the 2x2 diagonal block, so T stays upper triangular.
void RotateSchurPair(Eigen::MatrixXcd& T, Eigen::MatrixXcd& U, int k, Complex g11, Complex g21) {
  const Complex g12 = -std::conj(g21), g22 = std::conj(g11);
  const int size = static_cast<int>(T.rows());
  for (int c = k; c < size; ++c) {  // T <- G^H T on rows k, k+1 (columns before k are zero)
    const Complex a = T(k, c), b = T(k + 1, c);
    T(k, c) = std::conj(g11) * a + std::conj(g21) * b;
    T(k + 1, c) = std::conj(g12) * a + std::conj(g22) * b;
  }
  for (int r = 0; r <= k + 1; ++r) {  // T <- T G on columns k, k+1 (rows below k+1 are zero)
    const Complex a = T(r, k), b = T(r, k + 1);
    T(r, k) = a * g11 + b * g21;
    T(r, k + 1) = a * g12 + b * g22;
  }
  for (int r = 0; r < size; ++r) {
    const Complex a = U(r, k), b = U(r, k + 1);
    U(r, k) = a * g11 + b * g21;
    U(r, k + 1) = a * g12 + b * g22;
  }
  T(k + 1, k) = 0.0;
}

// Swaps the adjacent diagonal entries k, k+1 of the upper triangular T (A = U T U^H). The first
// column of the rotation is the eigenvector [t12; t22 - t11] of the 2x2 block for eigenvalue t22,
// so after the similarity t22 sits at position k (as in LAPACK ztrexc).
void SwapSchurEntries(Eigen::MatrixXcd& T, Eigen::MatrixXcd& U, int k) {
  const Complex t11 = T(k, k), t22 = T(k + 1, k + 1), t12 = T(k, k + 1);
  const Complex v1 = t12, v2 = t22 - t11;
  const double norm = std::hypot(std::abs(v1), std::abs(v2));
  if (norm == 0.0) return;  // equal eigenvalues in a diagonal block: nothing to swap
  RotateSchurPair(T, U, k, v1 / norm, v2 / norm);
  T(k, k) = t22;
  T(k + 1, k + 1) = t11;
}

// Real Schur form (quasi-triangular, 2x2 blocks for complex pairs) -> complex Schur form: each
// 2x2 block [a b; c d] with c != 0 has eigenvalue lambda with eigenvector [b; lambda - a]
// (b != 0 because bc < 0 for a complex pair). Cheaper than a complex QR iteration from scratch.
void RealToComplexSchur(const Eigen::MatrixXd& real_T, const Eigen::MatrixXd& real_U,
                        Eigen::MatrixXcd& T, Eigen::MatrixXcd& U) {
  T = real_T.cast<Complex>();
  U = real_U.cast<Complex>();
  const int size = static_cast<int>(T.rows());
  for (int k = 0; k + 1 < size; ++k) {
    if (real_T(k + 1, k) == 0.0) continue;
    const double a = real_T(k, k), b = real_T(k, k + 1), c = real_T(k + 1, k),
                 d = real_T(k + 1, k + 1);
    const double half_trace = 0.5 * (a + d);
    const double discriminant = 0.25 * (a - d) * (a - d) + b * c;  // < 0 for a complex pair
    const Complex lambda(half_trace, std::sqrt(std::max(-discriminant, 0.0)));
    const Complex v1 = b, v2 = lambda - a;
    const double norm = std::hypot(std::abs(v1), std::abs(v2));
    if (norm > 0.0) {
      RotateSchurPair(T, U, k, v1 / norm, v2 / norm);
      T(k, k) = lambda;
      T(k + 1, k + 1) = std::conj(lambda);
    }
    ++k;  // skip the second row of the block
  }
}

// Moves all diagonal entries with negative real part to the top, keeping their relative order.
void ReorderStableFirst(Eigen::MatrixXcd& T, Eigen::MatrixXcd& U) {
  const int size = static_cast<int>(T.rows());
  int next = 0;
  for (int k = 0; k < size; ++k) {
    if (T(k, k).real() < 0.0) {
      for (int j = k - 1; j >= next; --j) SwapSchurEntries(T, U, j);
      ++next;
    }
  }
}

// Bartels-Stewart for A'Y + Y A = -C with A real Hurwitz and C real symmetric. With the complex
// Schur form A = U T U^H the equation becomes T^H Z + Z T = F, F = -U^H C U, Z = U^H Y U, solved
// column by column: (T^H + t_jj I) z_j = f_j - sum_{k<j} z_k t_kj, a lower triangular system.
// Returns false when some conj(t_ii) + t_jj vanishes (A not Hurwitz to working precision).
bool SolveLyapunovComplexSchur(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C,
                               Eigen::MatrixXd& Y) {
  const int n = static_cast<int>(A.rows());
  Eigen::ComplexSchur<Eigen::MatrixXcd> schur(A.cast<Complex>());
  if (schur.info() != Eigen::Success) return false;
  const Eigen::MatrixXcd& T = schur.matrixT();
  const Eigen::MatrixXcd& U = schur.matrixU();
  Eigen::MatrixXcd Z = -(U.adjoint() * C * U);
  const double scale = std::max(T.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < j; ++k) Z.col(j) -= Z.col(k) * T(k, j);
    for (int i = 0; i < n; ++i) {
      Complex sum = Z(i, j);
      for (int l = 0; l < i; ++l) sum -= std::conj(T(l, i)) * Z(l, j);
      const Complex pivot = std::conj(T(i, i)) + T(j, j);
      if (std::abs(pivot) <= kEps * scale) return false;
      Z(i, j) = sum / pivot;
    }
  }
  Y = (U * Z * U.adjoint()).real();
  Y = 0.5 * (Y + Y.transpose()).eval();
  return true;
}

struct ResidualParts {
  double norm = 0.0;
  double relative = 0.0;
};

// Res = A'X + XA - (XB + N) K + Q with K = R^{-1}(B'X + N'), in the original (not reduced) data so
// that the reported residual does not hide the rounding of the cross-term elimination.
ResidualParts ComputeResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& N,
                              const Eigen::MatrixXd& X, const Eigen::MatrixXd& K,
                              Eigen::MatrixXd& residual) {
  const Eigen::MatrixXd XA = X * A;
  const Eigen::MatrixXd quadratic = (X * B + N) * K;
  residual = XA + XA.transpose() - quadratic + Q;
  residual = 0.5 * (residual + residual.transpose()).eval();
  ResidualParts parts;
  parts.norm = residual.norm();
  const double denominator = Q.norm() + 2.0 * XA.norm() + quadratic.norm();
  parts.relative = denominator > 0.0 ? parts.norm / denominator : parts.norm;
  return parts;
}

}  // namespace

const char* ToString(RiccatiStatus status) {
  switch (status) {
    case RiccatiStatus::kSuccess:
      return "success";
    case RiccatiStatus::kInvalidInput:
      return "invalid input";
    case RiccatiStatus::kNoStabilizingSolution:
      return "no stabilizing solution";
    case RiccatiStatus::kNotConverged:
      return "not converged";
  }
  return "unknown";
}

bool RiccatiOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error != nullptr) *error = text;
    return false;
  };
  if (!(imaginary_axis_tolerance > 0.0 && imaginary_axis_tolerance <= 1e-3)) {
    return fail("RiccatiOptions::imaginary_axis_tolerance = " + Num(imaginary_axis_tolerance) +
                ": expected a value in (0, 1e-3]");
  }
  if (max_refinement_steps < 0) {
    return fail("RiccatiOptions::max_refinement_steps = " + std::to_string(max_refinement_steps) +
                ": expected >= 0");
  }
  if (!(relative_residual_tolerance > 0.0 && relative_residual_tolerance < 1.0)) {
    return fail("RiccatiOptions::relative_residual_tolerance = " +
                Num(relative_residual_tolerance) + ": expected a value in (0, 1)");
  }
  if (!(max_subspace_condition >= 1.0)) {
    return fail("RiccatiOptions::max_subspace_condition = " + Num(max_subspace_condition) +
                ": expected >= 1");
  }
  if (!(detectability_tolerance > 0.0 && detectability_tolerance < 1.0)) {
    return fail("RiccatiOptions::detectability_tolerance = " + Num(detectability_tolerance) +
                ": expected a value in (0, 1)");
  }
  if (error != nullptr) error->clear();
  return true;
}

ContinuousRiccatiSolver::ContinuousRiccatiSolver(const RiccatiOptions& options)
    : options_(options) {
  std::string error;
  Require(options_.IsValid(&error), error);
}

const RiccatiSolution& ContinuousRiccatiSolver::solution() const {
  Require(status_ == RiccatiStatus::kSuccess,
          std::string("ContinuousRiccatiSolver::solution() called with status '") +
              ToString(status_) + "': " + message_);
  return solution_;
}

ContinuousRiccatiSolver& ContinuousRiccatiSolver::compute(
    const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
    const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
    const Eigen::Ref<const Eigen::MatrixXd>& N_in) {
  auto fail = [&](RiccatiStatus status, std::string text) -> ContinuousRiccatiSolver& {
    status_ = status;
    message_ = std::move(text);
    return *this;
  };
  status_ = RiccatiStatus::kInvalidInput;
  solution_.refinement_steps = 0;

  // ---- Shapes and finiteness ----
  const Eigen::Index n = A.rows(), m = B.cols();
  if (n == 0 || A.cols() != n) {
    return fail(RiccatiStatus::kInvalidInput,
                "A is " + Shape(A) + ": expected a non-empty square matrix");
  }
  if (B.rows() != n || m == 0) {
    return fail(RiccatiStatus::kInvalidInput,
                "B is " + Shape(B) + ": expected " + std::to_string(n) + "xm with m >= 1");
  }
  if (Q.rows() != n || Q.cols() != n) {
    return fail(RiccatiStatus::kInvalidInput,
                "Q is " + Shape(Q) + ": expected " + std::to_string(n) + "x" + std::to_string(n));
  }
  if (R.rows() != m || R.cols() != m) {
    return fail(RiccatiStatus::kInvalidInput,
                "R is " + Shape(R) + ": expected " + std::to_string(m) + "x" + std::to_string(m));
  }
  const bool has_cross_term = N_in.size() != 0;
  if (has_cross_term && (N_in.rows() != n || N_in.cols() != m)) {
    return fail(RiccatiStatus::kInvalidInput, "N is " + Shape(N_in) + ": expected " +
                                                  std::to_string(n) + "x" + std::to_string(m) +
                                                  " or empty (no cross term)");
  }
  struct Named {
    const char* name;
    const Eigen::Ref<const Eigen::MatrixXd>* matrix;
  };
  for (const Named& item :
       {Named{"A", &A}, Named{"B", &B}, Named{"Q", &Q}, Named{"R", &R}, Named{"N", &N_in}}) {
    if (!item.matrix->allFinite()) {
      return fail(RiccatiStatus::kInvalidInput,
                  std::string(item.name) + " has a non-finite entry (NaN or Inf)");
    }
  }
  const double q_asymmetry = (Q - Q.transpose()).cwiseAbs().maxCoeff();
  if (q_asymmetry > kSymmetryTolerance * std::max(1.0, Q.cwiseAbs().maxCoeff())) {
    return fail(RiccatiStatus::kInvalidInput,
                "Q is not symmetric: max |Q - Q'| = " + Num(q_asymmetry) + " exceeds " +
                    Num(kSymmetryTolerance) + " relative");
  }
  const double r_asymmetry = (R - R.transpose()).cwiseAbs().maxCoeff();
  if (r_asymmetry > kSymmetryTolerance * std::max(1.0, R.cwiseAbs().maxCoeff())) {
    return fail(RiccatiStatus::kInvalidInput,
                "R is not symmetric: max |R - R'| = " + Num(r_asymmetry) + " exceeds " +
                    Num(kSymmetryTolerance) + " relative");
  }

  // ---- R positive definite ----
  const Eigen::MatrixXd Rs = 0.5 * (R + R.transpose());
  Eigen::LLT<Eigen::MatrixXd> r_factor(Rs);
  if (r_factor.info() != Eigen::Success || !(r_factor.rcond() > kMinRcondR)) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> r_eigen(Rs, Eigen::EigenvaluesOnly);
    return fail(RiccatiStatus::kInvalidInput,
                "R is not positive definite: eigenvalues in [" +
                    Num(r_eigen.eigenvalues().minCoeff()) + ", " +
                    Num(r_eigen.eigenvalues().maxCoeff()) +
                    "], expected all > 0 with reciprocal condition above " + Num(kMinRcondR));
  }

  // ---- Cross-term elimination ----
  const Eigen::MatrixXd N = has_cross_term ? Eigen::MatrixXd(N_in) : Eigen::MatrixXd::Zero(n, m);
  const Eigen::MatrixXd Qs = 0.5 * (Q + Q.transpose());
  const Eigen::MatrixXd Rinv_Bt = r_factor.solve(B.transpose());  // m×n
  Eigen::MatrixXd G = B * Rinv_Bt;
  G = 0.5 * (G + G.transpose()).eval();
  Eigen::MatrixXd Ar = A;
  Eigen::MatrixXd Qr = Qs;
  if (has_cross_term) {
    const Eigen::MatrixXd Rinv_Nt = r_factor.solve(N.transpose());  // m×n
    Ar.noalias() -= B * Rinv_Nt;
    Qr.noalias() -= N * Rinv_Nt;
    Qr = 0.5 * (Qr + Qr.transpose()).eval();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> qr_eigen(Qr, Eigen::EigenvaluesOnly);
  const double qr_min = qr_eigen.eigenvalues().minCoeff();
  const double qr_norm = qr_eigen.eigenvalues().cwiseAbs().maxCoeff();
  const double q_scale = std::max(Qs.cwiseAbs().maxCoeff(), qr_norm);
  if (qr_min < -kPsdTolerance * q_scale) {
    return fail(RiccatiStatus::kInvalidInput,
                std::string(has_cross_term ? "Q - N R^-1 N'" : "Q") +
                    " is not positive semidefinite: minimum eigenvalue " + Num(qr_min) +
                    " below -" + Num(kPsdTolerance) + " x " + Num(q_scale));
  }

  // ---- Scaled Hamiltonian and its ordered complex Schur form ----
  const Eigen::Index n2 = 2 * n;
  Eigen::MatrixXd H(n2, n2);
  H.topLeftCorner(n, n) = Ar;
  H.topRightCorner(n, n) = -G;
  H.bottomLeftCorner(n, n) = -Qr;
  H.bottomRightCorner(n, n) = -Ar.transpose();
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  if (options_.scale_hamiltonian) d = BalanceHamiltonian(H, static_cast<int>(n));
  const double h_norm = H.cwiseAbs().colwise().sum().maxCoeff();
  const double roundoff = kAxisRoundoffFactor * kEps * h_norm;

  // ---- Detectability of (Q_r, A_r) on modes in the closed right half-plane ----
  // Tested on the balanced blocks A~ = D^-1 A_r D, Q~ = D Q_r D: detectability is invariant under
  // the state scaling, but the norms that define "zero" are only meaningful once scaled.
  if (qr_min <= options_.detectability_tolerance * qr_norm) {
    const Eigen::MatrixXd A_scaled = H.topLeftCorner(n, n);
    const Eigen::MatrixXd Q_scaled = -H.bottomLeftCorner(n, n);
    const double q_scaled_norm = Q_scaled.cwiseAbs().colwise().sum().maxCoeff();
    Eigen::ComplexEigenSolver<Eigen::MatrixXd> a_eigen(A_scaled, /*computeEigenvectors=*/true);
    if (a_eigen.info() == Eigen::Success) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const Complex lambda = a_eigen.eigenvalues()(i);
        if (lambda.real() < -AxisThreshold(lambda, options_.imaginary_axis_tolerance, roundoff)) {
          continue;  // stable mode: need not be observed
        }
        const Eigen::VectorXcd v = a_eigen.eigenvectors().col(i).normalized();
        const double seen = (Q_scaled.cast<Complex>() * v).norm();
        if (seen <= options_.detectability_tolerance * q_scaled_norm) {
          return fail(RiccatiStatus::kNoStabilizingSolution,
                      "(Q, A) not detectable: mode " + Num(lambda) + " of " +
                          std::string(has_cross_term ? "A - B R^-1 N'" : "A") +
                          " is not in the open left half-plane and ||Q v|| = " + Num(seen) +
                          " <= " + Num(options_.detectability_tolerance) +
                          " x ||Q|| = " + Num(q_scaled_norm) +
                          " (after scaling; the CARE's stabilizing solution would not be the LQ "
                          "optimum)");
        }
      }
    }
  }

  Eigen::RealSchur<Eigen::MatrixXd> schur(H);
  if (schur.info() != Eigen::Success) {
    return fail(RiccatiStatus::kNotConverged,
                "Schur (QR) iteration on the Hamiltonian did not converge");
  }
  Eigen::MatrixXcd T, U;
  RealToComplexSchur(schur.matrixT(), schur.matrixU(), T, U);
  int stable_count = 0;
  for (Eigen::Index k = 0; k < n2; ++k) {
    const Complex lambda = T(k, k);
    const double threshold = AxisThreshold(lambda, options_.imaginary_axis_tolerance, roundoff);
    if (std::abs(lambda.real()) <= threshold) {
      return fail(RiccatiStatus::kNoStabilizingSolution,
                  "Hamiltonian eigenvalue " + Num(lambda) + " within " + Num(threshold) +
                      " of the imaginary axis: (A,B) not stabilizable or (Q,A) not detectable "
                      "on that mode");
    }
    if (lambda.real() < 0.0) ++stable_count;
  }
  if (stable_count != n) {
    return fail(RiccatiStatus::kNoStabilizingSolution,
                "Hamiltonian has " + std::to_string(stable_count) +
                    " stable eigenvalues, expected " + std::to_string(n) +
                    " (loss of Hamiltonian symmetry)");
  }
  ReorderStableFirst(T, U);

  // ---- X = U21 U11^{-1} (in scaled coordinates), from U11' X' = U21' ----
  Eigen::PartialPivLU<Eigen::MatrixXcd> u11_factor(U.topLeftCorner(n, n).transpose());
  const double u11_rcond = u11_factor.rcond();
  if (!(u11_rcond * options_.max_subspace_condition >= 1.0)) {
    return fail(RiccatiStatus::kNoStabilizingSolution,
                "stable invariant subspace of the Hamiltonian is not a graph: condition of U11 "
                "about " +
                    Num(1.0 / u11_rcond) + " exceeds " + Num(options_.max_subspace_condition) +
                    " ((A,B) not stabilizable or X unbounded)");
  }
  Eigen::MatrixXd X = u11_factor.solve(U.bottomLeftCorner(n, n).transpose()).transpose().real();
  X = d.cwiseInverse().asDiagonal() * X * d.cwiseInverse().asDiagonal();
  X = 0.5 * (X + X.transpose()).eval();

  if (!X.allFinite()) {
    return fail(RiccatiStatus::kNoStabilizingSolution,
                "X = U21 U11^-1 is not finite: U11 is singular, the stable invariant subspace "
                "of the Hamiltonian is not a graph ((A,B) not stabilizable)");
  }

  // ---- Closed-loop stability (Newton-Kleinman needs a stabilizing start), residual ----
  const Eigen::MatrixXd A_full = A, B_full = B, Q_full = Qs;
  Eigen::MatrixXd K = r_factor.solve(B.transpose() * X + N.transpose());
  Eigen::VectorXcd poles;
  auto closed_loop_is_stable = [&]() -> bool {
    Eigen::EigenSolver<Eigen::MatrixXd> closed_loop_eigen(A_full - B_full * K,
                                                          /*computeEigenvectors=*/false);
    if (closed_loop_eigen.info() != Eigen::Success) {
      fail(RiccatiStatus::kNotConverged, "eigenvalues of A - BK did not converge");
      return false;
    }
    poles = closed_loop_eigen.eigenvalues();
    for (Eigen::Index i = 0; i < n; ++i) {
      const Complex p = poles(i);
      const double threshold = AxisThreshold(p, options_.imaginary_axis_tolerance, 0.0);
      if (!(p.real() < -threshold)) {
        fail(RiccatiStatus::kNoStabilizingSolution,
             "closed-loop pole " + Num(p) + " of A - BK is not in the open left half-plane " +
                 (std::abs(p.real()) <= threshold
                      ? "(on the imaginary axis within " + Num(threshold) + ")"
                      : "(margin " + Num(threshold) + ")") +
                 ": a mode on or right of the imaginary axis is not stabilizable by (A,B)");
        return false;
      }
    }
    return true;
  };
  if (!closed_loop_is_stable()) return *this;
  Eigen::MatrixXd residual;
  ResidualParts parts = ComputeResidual(A_full, B_full, Q_full, N, X, K, residual);

  // ---- Newton-Kleinman refinement ----
  int steps = 0;
  bool refined = false;
  while (parts.relative > options_.relative_residual_tolerance &&
         steps < options_.max_refinement_steps) {
    const Eigen::MatrixXd closed_loop = A_full - B_full * K;
    Eigen::MatrixXd delta;
    if (!SolveLyapunovComplexSchur(closed_loop, residual, delta)) break;
    const Eigen::MatrixXd X_next = X + delta;
    const Eigen::MatrixXd K_next = r_factor.solve(B.transpose() * X_next + N.transpose());
    Eigen::MatrixXd residual_next;
    const ResidualParts next =
        ComputeResidual(A_full, B_full, Q_full, N, X_next, K_next, residual_next);
    ++steps;
    if (!(next.norm < parts.norm)) break;  // no progress: keep the better iterate
    X = X_next;
    K = K_next;
    residual.swap(residual_next);
    parts = next;
    refined = true;
  }
  if (refined && !closed_loop_is_stable()) return *this;

  // ---- X >= 0 ----
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> x_eigen(X, Eigen::EigenvaluesOnly);
  const double x_min = x_eigen.eigenvalues().minCoeff();
  const double x_norm = x_eigen.eigenvalues().cwiseAbs().maxCoeff();
  if (x_min < -kPsdTolerance * std::max(x_norm, std::numeric_limits<double>::min())) {
    return fail(RiccatiStatus::kNoStabilizingSolution,
                "X is not positive semidefinite: minimum eigenvalue " + Num(x_min) + " below -" +
                    Num(kPsdTolerance) + " x ||X|| = " + Num(x_norm));
  }

  solution_.X = std::move(X);
  solution_.K = std::move(K);
  solution_.closed_loop_poles = poles;
  solution_.residual_norm = parts.norm;
  solution_.relative_residual = parts.relative;
  solution_.refinement_steps = steps;
  if (parts.relative > options_.relative_residual_tolerance) {
    return fail(RiccatiStatus::kNotConverged,
                "relative residual " + Num(parts.relative) + " above tolerance " +
                    Num(options_.relative_residual_tolerance) + " after " + std::to_string(steps) +
                    " Newton-Kleinman steps");
  }
  status_ = RiccatiStatus::kSuccess;
  message_.clear();
  return *this;
}

RiccatiSolution SolveContinuousRiccati(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& B,
                                       const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                       const Eigen::Ref<const Eigen::MatrixXd>& R,
                                       const Eigen::Ref<const Eigen::MatrixXd>& N,
                                       const RiccatiOptions& options) {
  ContinuousRiccatiSolver solver(options);
  solver.compute(A, B, Q, R, N);
  if (solver.info() != RiccatiStatus::kSuccess) {
    throw std::runtime_error(std::string("SolveContinuousRiccati: ") + ToString(solver.info()) +
                             ": " + solver.message());
  }
  return solver.solution();
}

}  // namespace frlq
