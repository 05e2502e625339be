#include "control/small_riccati.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "control/riccati_tolerances.h"
#include "linear/real_eigenvalues.h"

namespace frlq {
namespace {

constexpr int kMaxN = kSmallRiccatiMaxStates;
constexpr int kMaxM = kSmallRiccatiMaxInputs;
constexpr int kMaxH = 2 * kMaxN;
constexpr int kMaxV = kMaxN * (kMaxN + 1) / 2;
constexpr double kEps = std::numeric_limits<double>::epsilon();

using Dyn = Eigen::Index;
template <int MaxRows, int MaxCols>
using Fixed = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxRows, MaxCols>;
using MatN = Fixed<kMaxN, kMaxN>;
using MatNM = Fixed<kMaxN, kMaxM>;
using MatMN = Fixed<kMaxM, kMaxN>;
using MatM = Fixed<kMaxM, kMaxM>;
using MatH = Fixed<kMaxH, kMaxH>;
using MatHN = Fixed<kMaxH, kMaxN>;
using MatV = Fixed<kMaxV, kMaxV>;
using VecV = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxV, 1>;
using VecCN = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, 1, 0, kMaxN, 1>;

// The full solver's acceptance tolerances (one definition: the fast path must not accept what
// the full solver refuses).
using riccati_tolerances::kAxisRoundoffFactor;
using riccati_tolerances::kGainScaleFloor;
using riccati_tolerances::kPsdTolerance;
using riccati_tolerances::kSymmetryTolerance;
// Fast-path-only limits (see the header): declined problems go to the full solver.
constexpr double kMinRcondR = 1e-8;
constexpr double kMinSeen = 1e-3;
constexpr double kMaxCondition = 1e8;
constexpr int kMaxSignIterations = 40;

// The LU factors of a matrix that is clearly invertible: every pivot of U above 1e3 eps times
// the largest (a cheap stand-in for a condition estimate, enough to decline: a nearly singular
// factor sends the problem to the full solver, it never decides a result).
template <typename Matrix>
bool PivotsClear(const Matrix& lu) {
  const auto pivots = lu.diagonal().cwiseAbs();
  const double largest = pivots.maxCoeff();
  return std::isfinite(largest) && largest > 0.0 && pivots.minCoeff() > 1e3 * kEps * largest;
}

// Inverse by Gauss-Jordan elimination with partial pivoting (for the 2n <= 12 iterates of the
// sign function; Eigen's blocked LU and triangular solves cost several times more at this
// size). Returns false when a pivot is not clearly nonzero (below 1e3 eps times the largest
// column-max seen), i.e. the matrix is numerically singular. log|det| for the scaling, when
// log_abs_det is not null (one log per pivot: skipped once the scaling is off).
bool InvertSmall(const MatH& M, MatH& inverse, double* log_abs_det) {
  const Dyn n = M.rows();
  double a[kMaxH][2 * kMaxH];
  for (Dyn i = 0; i < n; ++i) {
    for (Dyn j = 0; j < n; ++j) {
      a[i][j] = M(i, j);
      a[i][n + j] = i == j ? 1.0 : 0.0;
    }
  }
  double largest_pivot = 0.0, smallest_pivot = std::numeric_limits<double>::infinity();
  if (log_abs_det != nullptr) *log_abs_det = 0.0;
  for (Dyn col = 0; col < n; ++col) {
    Dyn pivot_row = col;
    for (Dyn r = col + 1; r < n; ++r) {
      if (std::abs(a[r][col]) > std::abs(a[pivot_row][col])) pivot_row = r;
    }
    const double pivot = a[pivot_row][col];
    if (!(pivot != 0.0) || !std::isfinite(pivot)) return false;
    if (pivot_row != col) {
      for (Dyn j = 0; j < 2 * n; ++j) std::swap(a[col][j], a[pivot_row][j]);
    }
    largest_pivot = std::max(largest_pivot, std::abs(pivot));
    smallest_pivot = std::min(smallest_pivot, std::abs(pivot));
    if (log_abs_det != nullptr) *log_abs_det += std::log(std::abs(pivot));
    const double inv = 1.0 / pivot;
    for (Dyn j = col; j < 2 * n; ++j) a[col][j] *= inv;
    for (Dyn r = 0; r < n; ++r) {
      if (r == col) continue;
      const double factor = a[r][col];
      if (factor == 0.0) continue;
      for (Dyn j = col; j < 2 * n; ++j) a[r][j] -= factor * a[col][j];
    }
  }
  if (!(smallest_pivot > 1e3 * kEps * largest_pivot)) return false;
  for (Dyn i = 0; i < n; ++i) {
    for (Dyn j = 0; j < n; ++j) inverse(i, j) = a[i][n + j];
  }
  return inverse.allFinite();
}

// Lyapunov operator Y -> Ac'Y + Y Ac on symmetric Y, as a matrix on the upper-triangular
// entries (row-major order of (i <= j)); invertible when Ac is stable (no l_i + l_j = 0).
class SymmetricLyapunov {
 public:
  bool Factor(const MatN& Ac) {
    n_ = Ac.rows();
    const Dyn v = n_ * (n_ + 1) / 2;
    MatV L(v, v);
    MatN S(n_, n_);
    Dyn column = 0;
    for (Dyn i = 0; i < n_; ++i) {
      for (Dyn j = i; j < n_; ++j, ++column) {
        // S = Ac'E + E Ac with E = e_i e_j' + e_j e_i' (i < j) or e_i e_i' (i = j).
        S.setZero();
        for (Dyn r = 0; r < n_; ++r) {
          S(r, j) += Ac(i, r);
          if (i != j) S(r, i) += Ac(j, r);
        }
        const MatN full = S + S.transpose();
        Dyn row = 0;
        for (Dyn r = 0; r < n_; ++r) {
          for (Dyn c = r; c < n_; ++c, ++row) L(row, column) = full(r, c);
        }
      }
    }
    lu_.compute(L);
    return PivotsClear(lu_.matrixLU());
  }
  // Y with Ac'Y + Y Ac = -C (C symmetric).
  MatN Solve(const MatN& C) const {
    const Dyn v = n_ * (n_ + 1) / 2;
    VecV rhs(v);
    Dyn row = 0;
    for (Dyn r = 0; r < n_; ++r) {
      for (Dyn c = r; c < n_; ++c, ++row) rhs(row) = -C(r, c);
    }
    const VecV y = lu_.solve(rhs);
    MatN Y(n_, n_);
    row = 0;
    for (Dyn r = 0; r < n_; ++r) {
      for (Dyn c = r; c < n_; ++c, ++row) Y(r, c) = Y(c, r) = y(row);
    }
    return Y;
  }

 private:
  Dyn n_ = 0;
  Eigen::PartialPivLU<MatV> lu_;
};

struct Data {
  MatN A, Q, Ar, Qr, G;
  MatNM B, N;
  MatM R;
  Eigen::LLT<MatM> r_factor;
  MatMN Rinv_Bt;  // R^-1 B'
};

struct Iterate {
  MatN X, residual;
  MatMN K;
  double norm = 0.0, relative = 0.0;
  bool stable = false;
  VecCN poles;
};

// Gain, residual (the full solver's definitions, riccati.cc ResidualOf) and pole stability.
bool Evaluate(const Data& d, const RiccatiOptions& o, Iterate& it) {
  if (!it.X.allFinite()) return false;
  it.K = d.r_factor.solve(d.B.transpose() * it.X + d.N.transpose());
  if (!it.K.allFinite()) return false;
  const MatN XA = it.X * d.A;
  const MatN quadratic = (it.X * d.B + d.N) * it.K;
  MatN residual = XA + XA.transpose() - quadratic + d.Q;
  it.residual = 0.5 * (residual + residual.transpose());
  const double denominator = d.Q.norm() + 2.0 * XA.norm() + quadratic.norm();
  it.norm = it.residual.norm();
  it.relative = denominator > 0.0 ? it.norm / denominator : it.norm;
  const MatN Ac = d.A - d.B * it.K;
  // Eigenvalues only, by the allocation-free Hessenberg QR of linear/real_eigenvalues.h (the
  // same backward-stable class as Eigen::EigenSolver, whose RealSchur machinery cost about 1 us
  // per call at n = 3, the fast path's largest item); one solver per thread, reused.
  thread_local RealEigenvalueSolver eigen;
  if (eigen.compute(Ac) != Eigen::Success) return false;
  it.poles = eigen.eigenvalues();
  it.stable = true;
  for (Dyn i = 0; i < it.poles.size(); ++i) {
    const std::complex<double> p = it.poles(i);
    if (!(p.real() < -o.imaginary_axis_tolerance * std::max(1.0, std::abs(p)))) it.stable = false;
  }
  return true;
}

bool Symmetric(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  const double asymmetry = (M - M.transpose()).cwiseAbs().maxCoeff();
  return asymmetry <= kSymmetryTolerance * std::max(1.0, M.cwiseAbs().maxCoeff());
}

}  // namespace

std::optional<RiccatiSolution> TrySolveSmallContinuousRiccati(
    const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
    const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
    const Eigen::Ref<const Eigen::MatrixXd>& N, const RiccatiOptions& o) {
  const Dyn n = A.rows(), m = B.cols();
  if (n < 1 || n > kMaxN || m < 1 || m > kMaxM || A.cols() != n || B.rows() != n ||
      Q.rows() != n || Q.cols() != n || R.rows() != m || R.cols() != m) {
    return std::nullopt;
  }
  const bool has_cross_term = N.size() != 0;
  if (has_cross_term && (N.rows() != n || N.cols() != m)) return std::nullopt;
  if (o.allow_indefinite_q || o.max_refinement_steps < 1) return std::nullopt;
  if (!A.allFinite() || !B.allFinite() || !Q.allFinite() || !R.allFinite() || !N.allFinite()) {
    return std::nullopt;
  }
  if (!Symmetric(Q) || !Symmetric(R)) return std::nullopt;

  Data d;
  d.A = A;
  d.B = B;
  d.Q = 0.5 * (Q + Q.transpose());
  d.R = 0.5 * (R + R.transpose());
  d.N = has_cross_term ? MatNM(N) : MatNM(MatNM::Zero(n, m));
  // R clearly positive definite (equilibrated reciprocal condition well above rounding).
  if (!((d.R.diagonal().array() > 0.0).all())) return std::nullopt;
  {
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxM, 1> s_inv =
        d.R.diagonal().cwiseSqrt().cwiseInverse();
    const MatM R_eq = s_inv.asDiagonal() * d.R * s_inv.asDiagonal();
    const Eigen::LLT<MatM> eq_factor(R_eq);
    if (eq_factor.info() != Eigen::Success || !(eq_factor.rcond() > kMinRcondR)) {
      return std::nullopt;
    }
  }
  d.r_factor.compute(d.R);
  if (d.r_factor.info() != Eigen::Success) return std::nullopt;
  d.Rinv_Bt = d.r_factor.solve(d.B.transpose());
  d.G = d.B * d.Rinv_Bt;
  d.G = 0.5 * (d.G + d.G.transpose()).eval();
  d.Ar = d.A;
  d.Qr = d.Q;
  if (has_cross_term) {
    const MatMN Rinv_Nt = d.r_factor.solve(d.N.transpose());
    d.Ar.noalias() -= d.B * Rinv_Nt;
    d.Qr.noalias() -= d.N * Rinv_Nt;
    d.Qr = 0.5 * (d.Qr + d.Qr.transpose()).eval();
  }

  // Q_r >= 0, and every mode of A_r on or right of the axis clearly seen by Q_r.
  const Eigen::SelfAdjointEigenSolver<MatN> qr_eigen(d.Qr, Eigen::EigenvaluesOnly);
  if (qr_eigen.info() != Eigen::Success) return std::nullopt;
  const double q_scale =
      std::max(d.Q.cwiseAbs().maxCoeff(), qr_eigen.eigenvalues().cwiseAbs().maxCoeff());
  if (!(q_scale > 0.0)) return std::nullopt;
  if (qr_eigen.eigenvalues().minCoeff() < -kPsdTolerance * q_scale) return std::nullopt;
  const double q_norm = d.Qr.cwiseAbs().colwise().sum().maxCoeff();
  if (qr_eigen.eigenvalues().minCoeff() <= kMinSeen * q_norm) {
    const Eigen::ComplexEigenSolver<MatN> a_eigen(d.Ar, /*computeEigenvectors=*/true);
    if (a_eigen.info() != Eigen::Success) return std::nullopt;
    for (Dyn i = 0; i < n; ++i) {
      const std::complex<double> lambda = a_eigen.eigenvalues()(i);
      const double threshold = o.imaginary_axis_tolerance * std::max(1.0, std::abs(lambda));
      if (lambda.real() < -threshold) continue;
      const VecCN v = a_eigen.eigenvectors().col(i).normalized();
      const double seen = (d.Qr.cast<std::complex<double>>() * v).norm();
      if (!(seen > kMinSeen * q_norm)) return std::nullopt;
    }
  }

  // Sign function of the Hamiltonian.
  const Dyn n2 = 2 * n;
  MatH H(n2, n2);
  H.topLeftCorner(n, n) = d.Ar;
  H.topRightCorner(n, n) = -d.G;
  H.bottomLeftCorner(n, n) = -d.Qr;
  H.bottomRightCorner(n, n) = -d.Ar.transpose();
  const double h_norm = H.cwiseAbs().colwise().sum().maxCoeff();
  if (!(h_norm > 0.0) || !std::isfinite(h_norm)) return std::nullopt;
  MatH Z = H, Z_inverse(n2, n2);
  bool converged = false;
  bool scaling = true;
  for (int k = 0; k < kMaxSignIterations; ++k) {
    double log_abs_det = 0.0;
    // A nearly singular iterate means an eigenvalue at (or near) the axis: declined.
    if (!InvertSmall(Z, Z_inverse, scaling ? &log_abs_det : nullptr)) return std::nullopt;
    double c = 1.0;
    if (scaling) {
      c = std::exp(-log_abs_det / static_cast<double>(n2));
      if (!std::isfinite(c) || !(c > 0.0)) c = 1.0;
    }
    const MatH Z_next = 0.5 * (c * Z + Z_inverse / c);
    const double change = (Z_next - Z).cwiseAbs().colwise().sum().maxCoeff();
    const double size = Z_next.cwiseAbs().colwise().sum().maxCoeff();
    Z = Z_next;
    if (!std::isfinite(size)) return std::nullopt;
    if (change <= 1e-2 * size) scaling = false;  // near convergence: plain Newton (quadratic)
    if (change <= 1e3 * kEps * size) {
      converged = true;
      break;
    }
    if (change <= 1e-8 * size) {  // quadratic convergence: one more step reaches rounding
      if (!InvertSmall(Z, Z_inverse, nullptr)) return std::nullopt;
      Z = 0.5 * (Z + Z_inverse);
      converged = true;
      break;
    }
  }
  if (!converged) return std::nullopt;
  MatHN lhs(n2, n);
  lhs.topRows(n) = Z.topRightCorner(n, n);
  lhs.bottomRows(n) = Z.bottomRightCorner(n, n) + MatN::Identity(n, n);
  MatHN rhs(n2, n);
  rhs.topRows(n) = -(Z.topLeftCorner(n, n) + MatN::Identity(n, n));
  rhs.bottomRows(n) = -Z.bottomLeftCorner(n, n);
  const Eigen::ColPivHouseholderQR<MatHN> qr(lhs);
  if (qr.rank() < n) return std::nullopt;
  Iterate current;
  current.X = qr.solve(rhs);
  current.X = 0.5 * (current.X + current.X.transpose()).eval();
  if (!Evaluate(d, o, current) || !current.stable) return std::nullopt;

  // Newton-Kleinman: at least one step, then while above the tolerance; a step that does not
  // lower the residual ends it (rounding floor), the best iterate is kept.
  Iterate best = current;
  int steps = 0;
  SymmetricLyapunov lyapunov;
  while (steps < 1 ||
         (best.relative > o.relative_residual_tolerance && steps < o.max_refinement_steps)) {
    if (!lyapunov.Factor(d.A - d.B * best.K)) break;
    Iterate next;
    next.X = best.X + lyapunov.Solve(best.residual);
    next.X = 0.5 * (next.X + next.X.transpose()).eval();
    ++steps;
    if (!Evaluate(d, o, next) || !next.stable || !(next.norm < best.norm)) break;
    best = next;
  }
  if (!best.stable || !(best.relative <= o.relative_residual_tolerance)) return std::nullopt;
  for (Dyn i = 0; i < best.poles.size(); ++i) {
    if (!(std::abs(best.poles(i).real()) > kAxisRoundoffFactor * kEps * h_norm)) {
      return std::nullopt;
    }
  }

  // Assessment (riccati.cc Assess, same definitions, unbalanced coordinates: the operator
  // commutes with the state scaling, so the numbers are the same up to rounding).
  if (!lyapunov.Factor(d.A - d.B * best.K)) return std::nullopt;
  const MatN correction = lyapunov.Solve(best.residual);
  const MatN Y = lyapunov.Solve(MatN::Identity(n, n));
  if (!correction.allFinite() || !Y.allFinite()) return std::nullopt;
  const double x_norm = std::max(best.X.norm(), std::numeric_limits<double>::min());
  const double theta = Y.norm();
  const double numerator =
      d.Q.norm() + 2.0 * d.A.norm() * x_norm + d.G.norm() * x_norm * x_norm;
  const double condition = std::max(1.0, theta * numerator / x_norm);
  if (!(condition <= kMaxCondition)) return std::nullopt;
  const double forward_error = correction.norm() / x_norm;
  const MatMN dK = d.Rinv_Bt * correction;
  const double correction_to_gain = d.Rinv_Bt.norm();
  const double k_scale = std::max(best.K.norm(), kGainScaleFloor * correction_to_gain * x_norm);
  const double gain_error = k_scale > 0.0 ? dK.norm() / k_scale : 0.0;
  const double gain_error_norm = std::max(
      k_scale > 0.0 ? correction_to_gain * correction.norm() / k_scale : 0.0, gain_error);
  if (!(gain_error <= o.max_forward_error_estimate)) return std::nullopt;
  if (o.extended_precision_refinement && !(gain_error <= o.extended_refinement_gain_error)) {
    return std::nullopt;
  }

  // X positive semidefinite (as the full solver requires of an LQ solution): lambda_min(X) >=
  // -kPsdTolerance max|lambda(X)|. A Cholesky factorization that completes certifies it: then
  // X + dX = R'R with |dX| <= gamma_{n+1} |R'||R| (Higham, Accuracy and Stability, Thm 10.5),
  // so lambda_min(X) >= -(n+1) n eps ||X||_2 / (1 - (n+1) eps) > -5e-15 ||X||_2 for n <= 6,
  // five orders inside the tolerance; the symmetric eigenvalues (about 0.3 us at n = 3, the
  // factorization a few tens of ns) are computed only when the factorization breaks down (X
  // singular or indefinite), and then decide as before. Same acceptance set.
  const Eigen::LLT<MatN> x_factor(best.X);
  if (x_factor.info() != Eigen::Success) {
    const Eigen::SelfAdjointEigenSolver<MatN> x_eigen(best.X, Eigen::EigenvaluesOnly);
    if (x_eigen.info() != Eigen::Success) return std::nullopt;
    const double x_max = x_eigen.eigenvalues().cwiseAbs().maxCoeff();
    if (x_eigen.eigenvalues().minCoeff() <
        -kPsdTolerance * std::max(x_max, std::numeric_limits<double>::min())) {
      return std::nullopt;
    }
  }

  RiccatiSolution solution;
  solution.X = best.X;
  solution.K = best.K;
  solution.closed_loop_poles = best.poles;
  solution.residual_norm = best.norm;
  solution.relative_residual = best.relative;
  solution.refinement_steps = steps;
  solution.condition_estimate = condition;
  solution.forward_error_estimate = forward_error;
  solution.gain_error_estimate = gain_error;
  solution.gain_error_norm_estimate = gain_error_norm;
  solution.inverse_separation = theta;
  solution.method = "sign-newton";
  return solution;
}

}  // namespace frlq
