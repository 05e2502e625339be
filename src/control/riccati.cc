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
//  8. Fallback when the Schur solution is inaccurate (its gain does not stabilize, or X is not
//     finite): the Schur step is repeated WITHOUT balancing (for data whose balancing factors D
//     span many decades, the scaled subspace can be worse than the plain one); a stabilizing
//     result is then refined by Newton as above, which converges from any stabilizing gain.
//     Newton from the Schur gain is also the accuracy fallback for an X that is stabilizing but
//     inaccurate (the stiff 13-state chain with weight 1e10 needs it).
//  9. Only when no stabilizing iterate exists is the problem diagnosed (PBH tests on the
//     balanced, norm-scaled blocks, see the header): a mode on/outside the boundary that fails
//     a test is a property of the problem (kNoStabilizingSolution naming it); if all pass, Q >= 0
//     guarantees a stabilizing solution exists, so the failure is numerical (kIllConditioned).
// 10. Assessment: one more complex Schur form of the final closed loop gives the next Newton
//     correction Omega^{-1}(Res) (its size is the first-order forward error) and Omega^{-1}(I),
//     whose norm is ||Omega^{-1}|| exactly because Omega^{-1} is a positive map (Russo-Dye), so
//     the SB02RD-type condition estimate costs two triangular solves.
//
// DARE (same steps with the unit circle for the axis): with A_r, Q_r, G as in 1, the stable
// deflating subspace of L - zM, L = [A_r 0; -Q_r I], M = [I G; 0 A_r'], is the graph of X
// (L[I; X] = M[I; X](I + GX)^{-1}A_r). Eigen has no QZ with reordering, so the pencil is
// Cayley-transformed to the matrix (L + sM)^{-1}(L - sM), s = +-1 whichever factor is better
// conditioned (a pencil eigenvalue near -s makes L + sM nearly singular; both +1 and -1 cannot
// be near unless two eigenvalues are on the unit circle). This maps |z| < 1 onto Re < 0 with the
// same invariant subspace, so steps 3-5 apply unchanged, and it does not need A invertible
// (z = 0 maps to -s). The loss of accuracy from the inversion is repaired by Hewer's discrete
// Newton iteration D - A_k'D A_k = Res(X_k) (Stein equations, Bartels-Stewart on the complex
// Schur form), quadratically convergent from any stabilizing gain.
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
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "control/riccati_tolerances.h"
#include "core/input_error.h"

namespace frlq {
namespace {

using Complex = std::complex<double>;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Symmetry, PSD, gain-scale and imaginary-axis tolerances: shared with the fast path.
using riccati_tolerances::kAxisRoundoffFactor;
using riccati_tolerances::kGainScaleFloor;
using riccati_tolerances::kPsdTolerance;
using riccati_tolerances::kSymmetryTolerance;
// R with reciprocal condition below this cannot be inverted to useful accuracy. Measured on the
// equilibrated R~ = S R S, S = diag(R_ii^-1/2) (an input scaling u = S v, which Cholesky is
// insensitive to): a diagonal R with entries 1e-7 and 1e6 (DAREX 2.2) is exactly invertible.
constexpr double kMinRcondR = 1e3 * kEps;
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

// The Schur machinery below is templated on the real scalar: double for the ordinary path,
// long double (x87 extended) for the extended-precision Schur retry (see SolveCore).
template <typename Scalar>
using MatrixT = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <typename Scalar>
using ComplexMatrixT = MatrixT<std::complex<Scalar>>;

// Osborne-type balancing restricted to symplectic diagonal similarities (see step 3 above).
// Scales H in place and returns D (powers of two, so the same D scales double and long double
// data exactly).
template <typename Scalar>
Eigen::VectorXd BalanceHamiltonian(MatrixT<Scalar>& H, int n) {
  Eigen::VectorXd d = Eigen::VectorXd::Ones(n);
  for (int sweep = 0; sweep < kMaxBalancingSweeps; ++sweep) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      const int j = n + i;
      // Entries multiplied by f (column i, row n+i) and by 1/f (row i, column n+i).
      const double c = static_cast<double>(H.col(i).template lpNorm<1>() +
                                           H.row(j).template lpNorm<1>() - std::abs(H(i, i)) -
                                           std::abs(H(j, j)));
      const double r = static_cast<double>(H.row(i).template lpNorm<1>() +
                                           H.col(j).template lpNorm<1>() - std::abs(H(i, i)) -
                                           std::abs(H(j, j)));
      if (c == 0.0 || r == 0.0) continue;
      const double f = std::exp2(std::round(0.5 * std::log2(r / c)));
      if (f == 1.0 || c * f + r / f >= 0.95 * (c + r)) continue;
      H.col(i) *= Scalar(f);
      H.row(i) /= Scalar(f);
      H.col(j) /= Scalar(f);
      H.row(j) *= Scalar(f);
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
template <typename Scalar>
void RotateSchurPair(ComplexMatrixT<Scalar>& T, ComplexMatrixT<Scalar>& U, int k,
                     std::complex<Scalar> g11, std::complex<Scalar> g21) {
  using C = std::complex<Scalar>;
  const C g12 = -std::conj(g21), g22 = std::conj(g11);
  const int size = static_cast<int>(T.rows());
  for (int c = k; c < size; ++c) {  // T <- G^H T on rows k, k+1 (columns before k are zero)
    const C a = T(k, c), b = T(k + 1, c);
    T(k, c) = std::conj(g11) * a + std::conj(g21) * b;
    T(k + 1, c) = std::conj(g12) * a + std::conj(g22) * b;
  }
  for (int r = 0; r <= k + 1; ++r) {  // T <- T G on columns k, k+1 (rows below k+1 are zero)
    const C a = T(r, k), b = T(r, k + 1);
    T(r, k) = a * g11 + b * g21;
    T(r, k + 1) = a * g12 + b * g22;
  }
  for (int r = 0; r < size; ++r) {
    const C a = U(r, k), b = U(r, k + 1);
    U(r, k) = a * g11 + b * g21;
    U(r, k + 1) = a * g12 + b * g22;
  }
  T(k + 1, k) = C(0);
}

// Swaps the adjacent diagonal entries k, k+1 of the upper triangular T (A = U T U^H). The first
// column of the rotation is the eigenvector [t12; t22 - t11] of the 2x2 block for eigenvalue t22,
// so after the similarity t22 sits at position k (as in LAPACK ztrexc).
template <typename Scalar>
void SwapSchurEntries(ComplexMatrixT<Scalar>& T, ComplexMatrixT<Scalar>& U, int k) {
  using C = std::complex<Scalar>;
  const C t11 = T(k, k), t22 = T(k + 1, k + 1), t12 = T(k, k + 1);
  const C v1 = t12, v2 = t22 - t11;
  const Scalar norm = std::hypot(std::abs(v1), std::abs(v2));
  if (norm == Scalar(0)) return;  // equal eigenvalues in a diagonal block: nothing to swap
  RotateSchurPair<Scalar>(T, U, k, v1 / norm, v2 / norm);
  T(k, k) = t22;
  T(k + 1, k + 1) = t11;
}

// Real Schur form (quasi-triangular, 2x2 blocks for complex pairs) -> complex Schur form: each
// 2x2 block [a b; c d] with c != 0 has eigenvalue lambda with eigenvector [b; lambda - a]
// (b != 0 because bc < 0 for a complex pair). Cheaper than a complex QR iteration from scratch.
template <typename Scalar>
void RealToComplexSchur(const MatrixT<Scalar>& real_T, const MatrixT<Scalar>& real_U,
                        ComplexMatrixT<Scalar>& T, ComplexMatrixT<Scalar>& U) {
  using C = std::complex<Scalar>;
  T = real_T.template cast<C>();
  U = real_U.template cast<C>();
  const int size = static_cast<int>(T.rows());
  for (int k = 0; k + 1 < size; ++k) {
    if (real_T(k + 1, k) == Scalar(0)) continue;
    const Scalar a = real_T(k, k), b = real_T(k, k + 1), c = real_T(k + 1, k),
                 d = real_T(k + 1, k + 1);
    const Scalar half_trace = Scalar(0.5) * (a + d);
    const Scalar discriminant = Scalar(0.25) * (a - d) * (a - d) + b * c;  // < 0: complex pair
    const C lambda(half_trace, std::sqrt(std::max(-discriminant, Scalar(0))));
    const C v1 = b, v2 = lambda - a;
    const Scalar norm = std::hypot(std::abs(v1), std::abs(v2));
    if (norm > Scalar(0)) {
      RotateSchurPair<Scalar>(T, U, k, v1 / norm, v2 / norm);
      T(k, k) = lambda;
      T(k + 1, k + 1) = std::conj(lambda);
    }
    ++k;  // skip the second row of the block
  }
}

// Moves all diagonal entries with negative real part to the top, keeping their relative order.
template <typename Scalar>
void ReorderStableFirst(ComplexMatrixT<Scalar>& T, ComplexMatrixT<Scalar>& U) {
  const int size = static_cast<int>(T.rows());
  int next = 0;
  for (int k = 0; k < size; ++k) {
    if (T(k, k).real() < Scalar(0)) {
      for (int j = k - 1; j >= next; --j) SwapSchurEntries<Scalar>(T, U, j);
      ++next;
    }
  }
}

// Complex Schur form of a closed-loop matrix, shared by the Lyapunov/Stein solves of one step.
// Templated on the real scalar like the Hamiltonian machinery: double for every ordinary step,
// long double for the certified near-axis solve (CertifiedExtendedSolve), whose closed loop is
// stable by less than double precision resolves, so its Lyapunov operator is singular in double.
template <typename Scalar>
struct ClosedLoopSchurT {
  ComplexMatrixT<Scalar> T, U;
  Scalar scale = 0;
  bool ok = false;
};
using ClosedLoopSchur = ClosedLoopSchurT<double>;

template <typename Scalar>
ClosedLoopSchurT<Scalar> ComputeClosedLoopSchurT(const MatrixT<Scalar>& Ac) {
  ClosedLoopSchurT<Scalar> s;
  Eigen::ComplexSchur<ComplexMatrixT<Scalar>> schur(Ac.template cast<std::complex<Scalar>>());
  if (schur.info() != Eigen::Success) return s;
  s.T = schur.matrixT();
  s.U = schur.matrixU();
  s.scale = std::max(s.T.cwiseAbs().maxCoeff(), std::numeric_limits<Scalar>::min());
  s.ok = true;
  return s;
}

ClosedLoopSchur ComputeClosedLoopSchur(const Eigen::MatrixXd& Ac) {
  return ComputeClosedLoopSchurT<double>(Ac);
}

// Bartels-Stewart for Ac'Y + Y Ac = -C (continuous) with Ac = U T U^H: T^H Z + Z T = F,
// F = -U^H C U, Z = U^H Y U, column by column: (T^H + t_jj I) z_j = f_j - sum_{k<j} z_k t_kj.
// Discrete (Stein) Y - Ac'Y Ac = C: Z - T^H Z T = F, F = U^H C U, column by column:
// (I - t_jj T^H) z_j = f_j + T^H sum_{k<j} z_k t_kj. Both are lower triangular systems.
// Returns false when a pivot vanishes (Ac not stable to working precision).
template <typename Scalar>
bool SolveClosedLoopEquationT(const ClosedLoopSchurT<Scalar>& s, const MatrixT<Scalar>& C,
                              bool discrete, MatrixT<Scalar>& Y) {
  using ScalarComplex = std::complex<Scalar>;
  constexpr Scalar eps = std::numeric_limits<Scalar>::epsilon();
  if (!s.ok) return false;
  const ComplexMatrixT<Scalar>& T = s.T;
  const ComplexMatrixT<Scalar>& U = s.U;
  const int n = static_cast<int>(T.rows());
  ComplexMatrixT<Scalar> Z = U.adjoint() * C * U;
  if (!discrete) Z = -Z;
  Eigen::Matrix<ScalarComplex, Eigen::Dynamic, 1> carry(n);
  for (int j = 0; j < n; ++j) {
    if (discrete) {
      carry.setZero();
      for (int k = 0; k < j; ++k) carry += Z.col(k) * T(k, j);
      // f_j + T^H carry, T^H lower triangular
      for (int i = 0; i < n; ++i) {
        ScalarComplex sum = Scalar(0);
        for (int l = 0; l <= i; ++l) sum += std::conj(T(l, i)) * carry(l);
        Z(i, j) += sum;
      }
      for (int i = 0; i < n; ++i) {
        ScalarComplex sum = Z(i, j);
        for (int l = 0; l < i; ++l) sum += T(j, j) * std::conj(T(l, i)) * Z(l, j);
        const ScalarComplex pivot = Scalar(1) - T(j, j) * std::conj(T(i, i));
        if (std::abs(pivot) <= eps) return false;
        Z(i, j) = sum / pivot;
      }
    } else {
      for (int k = 0; k < j; ++k) Z.col(j) -= Z.col(k) * T(k, j);
      for (int i = 0; i < n; ++i) {
        ScalarComplex sum = Z(i, j);
        for (int l = 0; l < i; ++l) sum -= std::conj(T(l, i)) * Z(l, j);
        const ScalarComplex pivot = std::conj(T(i, i)) + T(j, j);
        if (std::abs(pivot) <= eps * s.scale) return false;
        Z(i, j) = sum / pivot;
      }
    }
  }
  Y = (U * Z * U.adjoint()).real();
  Y = (Scalar(0.5) * (Y + Y.transpose())).eval();
  return Y.allFinite();
}

bool SolveClosedLoopEquation(const ClosedLoopSchur& s, const Eigen::MatrixXd& C, bool discrete,
                             Eigen::MatrixXd& Y) {
  return SolveClosedLoopEquationT<double>(s, C, discrete, Y);
}

struct ResidualParts {
  double norm = 0.0;
  double relative = 0.0;
};

// The problem in the original data (the reported residual does not hide the rounding of the
// cross-term elimination) plus the reduced blocks used by the Schur step.
struct Problem {
  bool discrete = false;
  Eigen::MatrixXd A, B, Q, N;  // Q symmetrized; N zero when absent
  Eigen::LLT<Eigen::MatrixXd> r_factor;
  Eigen::MatrixXd R;
  Eigen::MatrixXd Ar, Qr, G;  // A - BR^-1N', Q - NR^-1N', BR^-1B'
  Eigen::MatrixXd E;          // A - I (DARE residual, see ResidualOf)
  bool has_cross_term = false;
};

// The reduced blocks of the subspace matrix in a given precision (see step 1): double from
// Problem, long double recomputed from the exact double data (ExtendedBlocks).
template <typename Scalar>
struct Blocks {
  MatrixT<Scalar> Ar, Qr, G;
};

Blocks<double> DoubleBlocks(const Problem& p) { return Blocks<double>{p.Ar, p.Qr, p.G}; }

Blocks<long double> ExtendedBlocks(const Problem& p) {
  using Matrix = MatrixT<long double>;
  const Matrix A = p.A.cast<long double>(), B = p.B.cast<long double>(),
               Q = p.Q.cast<long double>(), R = p.R.cast<long double>(),
               N = p.N.cast<long double>();
  Eigen::LLT<Matrix> r_factor(R);
  Blocks<long double> b;
  b.G = B * r_factor.solve(B.transpose());
  b.G = (0.5L * (b.G + b.G.transpose())).eval();
  b.Ar = A;
  b.Qr = Q;
  if (p.has_cross_term) {
    const Matrix Rinv_Nt = r_factor.solve(N.transpose());
    b.Ar -= B * Rinv_Nt;
    b.Qr -= N * Rinv_Nt;
    b.Qr = (0.5L * (b.Qr + b.Qr.transpose())).eval();
  }
  return b;
}

// Gain for X: CARE K = R^-1(B'X + N'); DARE K = (R + B'XB)^-1 (B'XA + N').
bool Gain(const Problem& p, const Eigen::MatrixXd& X, Eigen::MatrixXd& K) {
  if (!p.discrete) {
    K = p.r_factor.solve(p.B.transpose() * X + p.N.transpose());
    return K.allFinite();
  }
  const Eigen::MatrixXd XB = X * p.B;
  Eigen::MatrixXd S = p.R + p.B.transpose() * XB;
  S = 0.5 * (S + S.transpose()).eval();
  Eigen::LDLT<Eigen::MatrixXd> factor(S);
  if (factor.info() != Eigen::Success) return false;
  K = factor.solve(XB.transpose() * p.A + p.N.transpose());
  return K.allFinite();
}

// CARE: Res = A'X + XA - (XB + N) K + Q. DARE: Res = A'XA - (A'XB + N) K + Q - X, evaluated as
// E'X + XE + E'XE - (A'XB + N) K + Q with E = A - I (exact in double for diagonal entries in
// [0.5, 2], Sterbenz): A'XA - X cancels terms of size ||X|| whenever A has modes near z = 1 (a
// fast sampling rate, A = I + h A_c; DAREX 2.5 at 1e12 has X(1,1) = 3e11 and A(1,1) = 1 - 1e-12,
// where A'XA - X loses 12 digits even in long double and Hewer converged to K with error 2e-8),
// while the E form only rounds terms of the size of the result. Same rounding otherwise. The
// denominator of the relative residual keeps the documented terms (||A'XA||, ||X||).
// Shared by the double and the long double (extended) evaluations.
template <typename Matrix>
ResidualParts ResidualOf(bool discrete, const Matrix& A, const Matrix& E, const Matrix& B,
                         const Matrix& Q, const Matrix& N, const Matrix& X, const Matrix& K,
                         Matrix& residual) {
  using Scalar = typename Matrix::Scalar;
  ResidualParts parts;
  Scalar denominator = 0;
  if (!discrete) {
    const Matrix XA = X * A;
    const Matrix quadratic = (X * B + N) * K;
    residual = XA + XA.transpose() - quadratic + Q;
    denominator = Q.norm() + Scalar(2) * XA.norm() + quadratic.norm();
  } else {
    const Matrix XA = X * A;
    const Matrix XE = X * E;
    const Matrix quadratic = (XA.transpose() * B + N) * K;
    residual = XE + XE.transpose() + E.transpose() * XE - quadratic + Q;
    denominator = X.norm() + (A.transpose() * XA).norm() + quadratic.norm() + Q.norm();
  }
  residual = (Scalar(0.5) * (residual + residual.transpose())).eval();
  const Scalar norm = residual.norm();
  parts.norm = static_cast<double>(norm);
  parts.relative = static_cast<double>(denominator > 0 ? norm / denominator : norm);
  return parts;
}

ResidualParts ComputeResidual(const Problem& p, const Eigen::MatrixXd& X, const Eigen::MatrixXd& K,
                              Eigen::MatrixXd& residual) {
  return ResidualOf(p.discrete, p.A, p.E, p.B, p.Q, p.N, X, K, residual);
}

// Largest "instability" of a closed-loop pole: Re p (continuous) or |p| - 1 (discrete), compared
// with the margin tolerance * max(1, |p|) (continuous) or tolerance (discrete).
bool PoleIsStable(Complex p, bool discrete, double tolerance) {
  if (discrete) return std::abs(p) < 1.0 - tolerance;
  return p.real() < -AxisThreshold(p, tolerance, 0.0);
}

std::string BoundaryName(bool discrete) {
  return discrete ? "unit circle" : "imaginary axis";
}

// sigma_min of the PBH matrix [A_s - lambda I, M] (controllability, M = G~ scaled) or
// [A_s - lambda I; M] (observability, M = Q~ scaled) recomputed in long double from the same
// double data, at the eigenvalue of A_s computed in long double that is closest to lambda, and
// that eigenvalue's condition number kappa = ||y|| ||x|| / |y'x| (rows of V^-1 are the left
// eigenvectors; infinite when V is singular, i.e. a Jordan block).
// A near-multiple eigenvalue is resolved to sqrt(eps_long) = 2.3e-10 instead of sqrt(eps) = 1.5e-8,
// and so is the singular value.
struct ExtendedPbh {
  double sigma = 0.0;
  double kappa = std::numeric_limits<double>::infinity();
};

ExtendedPbh ExtendedPbhSigma(const Eigen::MatrixXd& A_s, const Eigen::MatrixXd& M, Complex lambda,
                             bool controllability) {
  using LongComplex = std::complex<long double>;
  using LongComplexMatrix = ComplexMatrixT<long double>;
  ExtendedPbh out;
  const Eigen::Index n = A_s.rows();
  const MatrixT<long double> A_l = A_s.cast<long double>();
  Eigen::ComplexEigenSolver<MatrixT<long double>> eigen(A_l, /*computeEigenvectors=*/true);
  if (eigen.info() != Eigen::Success) return out;
  const LongComplex target(lambda.real(), lambda.imag());
  Eigen::Index closest = 0;
  for (Eigen::Index i = 1; i < n; ++i) {
    if (std::abs(eigen.eigenvalues()(i) - target) <
        std::abs(eigen.eigenvalues()(closest) - target)) {
      closest = i;
    }
  }
  const LongComplex mode = eigen.eigenvalues()(closest);
  Eigen::PartialPivLU<LongComplexMatrix> v_factor(eigen.eigenvectors());
  const LongComplexMatrix W = v_factor.inverse();
  const long double kappa = W.row(closest).norm() * eigen.eigenvectors().col(closest).norm();
  if (W.allFinite() && std::isfinite(static_cast<double>(kappa))) {
    out.kappa = static_cast<double>(kappa);
  }
  LongComplexMatrix shifted = A_l.cast<LongComplex>();
  shifted.diagonal().array() -= mode;
  const LongComplexMatrix M_l = M.cast<long double>().cast<LongComplex>();
  LongComplexMatrix pbh;
  if (controllability) {
    pbh.resize(n, 2 * n);
    pbh << shifted, M_l;
  } else {
    pbh.resize(2 * n, n);
    pbh << shifted, M_l;
  }
  out.sigma =
      static_cast<double>(Eigen::JacobiSVD<LongComplexMatrix>(pbh).singularValues()(n - 1));
  return out;
}

// PBH tolerance in long double: pbh_tolerance is sqrt(eps)-based (see RiccatiOptions), so it
// scales with sqrt(eps_long / eps) = 0.0156. For a well-conditioned mode this is still far above
// what the data can support: the data are exact doubles, their rounding (eps ||A~||) moves the
// eigenvalue by kappa eps ||A~|| and sigma_min by at most about (1 + kappa) eps (||A~|| + |lambda|),
// so a sigma_min above kPbhRoundingFactor n (1 + kappa) eps is a property of the data as given
// (controllable), however small. The confirmation threshold is the smaller of the two: a Jordan
// block (kappa infinite) keeps the sqrt-based one. CAREX 2.8 at eps = 1e-10 (normal A, kappa = 1,
// sigma_min 1.4e-10) was confirmed "not stabilizable" by the sqrt threshold alone (6.6e-10),
// although it is stabilizable; with the data-rounding threshold (1.8e-13) it is undecidable.
constexpr double kPbhRoundingFactor = 100.0;
double ExtendedPbhTolerance(const RiccatiOptions& o) {
  return o.pbh_tolerance *
         std::sqrt(static_cast<double>(std::numeric_limits<long double>::epsilon()) / kEps);
}
double ExtendedPbhTolerance(const RiccatiOptions& o, const ExtendedPbh& pbh, Eigen::Index n) {
  return std::min(ExtendedPbhTolerance(o), kPbhRoundingFactor * static_cast<double>(n) *
                                               (1.0 + pbh.kappa) * kEps);
}

struct Diagnosis {
  std::string cause;        ///< a confirmed property of the problem (empty if none)
  std::string undecidable;  ///< a test failed in double but passed in long double
};

// Scale-invariant PBH diagnosis on the balanced blocks (see the header). A property (a test that
// fails) is claimed only when the long double recomputation confirms it at the long double
// tolerance; a mode that fails in double only is "numerically undecidable in double precision"
// (Diagnosis::undecidable, with both margins and tolerances): CAREX 2.8 at eps = 1e-8, the pair
// 1e-8 +- i controllable with sigma_min = 1.4e-8, at the double tolerance 1e-8 x 3. Both empty
// when every mode on/outside the stability boundary passes both tests (a numerical failure).
Diagnosis DiagnoseByPbh(const Problem& p, const Eigen::VectorXd& d, const RiccatiOptions& o) {
  const Eigen::Index n = p.A.rows();
  const Eigen::MatrixXd A_s = d.cwiseInverse().asDiagonal() * p.Ar * d.asDiagonal();
  const Eigen::MatrixXd G_s = d.cwiseInverse().asDiagonal() * p.G * d.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd Q_s = d.asDiagonal() * p.Qr * d.asDiagonal();
  const double a_norm = std::max(A_s.norm(), std::numeric_limits<double>::min());
  const double g_norm = G_s.norm(), q_norm = Q_s.norm();
  const Eigen::MatrixXd G_scaled =
      g_norm > 0.0 ? Eigen::MatrixXd(G_s * (a_norm / g_norm)) : Eigen::MatrixXd::Zero(n, n);
  const Eigen::MatrixXd Q_scaled =
      q_norm > 0.0 ? Eigen::MatrixXd(Q_s * (a_norm / q_norm)) : Eigen::MatrixXd::Zero(n, n);
  Eigen::ComplexEigenSolver<Eigen::MatrixXd> eigen(A_s, /*computeEigenvectors=*/false);
  Diagnosis out;
  if (eigen.info() != Eigen::Success) return out;
  const char* a_name = p.has_cross_term ? "A - B R^-1 N'" : "A";
  auto undecidable = [&](const std::string& test, Complex lambda, double sigma, double sigma_long,
                         double long_tolerance, double reference) {
    if (!out.undecidable.empty()) return;
    out.undecidable = "the " + test + " of mode " + Num(lambda) + " of " + a_name +
                      " cannot be decided in double precision: PBH sigma_min = " + Num(sigma) +
                      " <= tolerance " + Num(o.pbh_tolerance) + " x " + Num(reference) +
                      " (margin " + Num(sigma / (o.pbh_tolerance * reference)) +
                      "), but in long double sigma_min = " + Num(sigma_long) + " > " +
                      Num(long_tolerance) + " x " + Num(reference) + " (balanced and scaled)";
  };
  std::string detect_failure;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Complex lambda = eigen.eigenvalues()(i);
    const bool on_boundary =
        p.discrete ? std::abs(std::abs(lambda) - 1.0) <= o.imaginary_axis_tolerance * 10.0 + 1e-9
                   : std::abs(lambda.real()) <= std::max(o.imaginary_axis_tolerance * 10.0, 1e-9) *
                                                    std::max(1.0, std::abs(lambda));
    const bool unstable = p.discrete ? std::abs(lambda) >= 1.0 : lambda.real() >= 0.0;
    if (!on_boundary && !unstable) continue;
    const double reference = a_norm + std::abs(lambda);
    Eigen::MatrixXcd shifted = A_s.cast<Complex>();
    shifted.diagonal().array() -= lambda;
    // Controllability: [A~ - lambda I, G~ ||A~||/||G~||] has full row rank.
    Eigen::MatrixXcd ctrb(n, 2 * n);
    ctrb << shifted, G_scaled.cast<Complex>();
    const double sigma_c = Eigen::JacobiSVD<Eigen::MatrixXcd>(ctrb).singularValues()(n - 1);
    if (sigma_c <= o.pbh_tolerance * reference) {
      const ExtendedPbh pbh = ExtendedPbhSigma(A_s, G_scaled, lambda, /*controllability=*/true);
      const double sigma_long = pbh.sigma;
      const double long_tolerance = ExtendedPbhTolerance(o, pbh, n);
      if (sigma_long <= long_tolerance * reference) {
        out.cause = "not stabilizable: mode " + Num(lambda) + " of " + a_name + " is " +
                    (on_boundary ? "on the " + BoundaryName(p.discrete) : "unstable") +
                    " and uncontrollable (PBH: sigma_min[A - lambda I, B] = " + Num(sigma_c) +
                    " <= " + Num(o.pbh_tolerance) + " x " + Num(reference) +
                    ", balanced and scaled; confirmed in long double: " + Num(sigma_long) +
                    " <= " + Num(long_tolerance) + " x " + Num(reference) + ")";
        return out;
      }
      undecidable("stabilizability", lambda, sigma_c, sigma_long, long_tolerance, reference);
    }
    if (on_boundary && detect_failure.empty()) {
      Eigen::MatrixXcd obsv(2 * n, n);
      obsv << shifted, Q_scaled.cast<Complex>();
      const double sigma_o = Eigen::JacobiSVD<Eigen::MatrixXcd>(obsv).singularValues()(n - 1);
      if (sigma_o <= o.pbh_tolerance * reference) {
        const ExtendedPbh pbh =
            ExtendedPbhSigma(A_s, Q_scaled, lambda, /*controllability=*/false);
        const double sigma_long = pbh.sigma;
        const double long_tolerance = ExtendedPbhTolerance(o, pbh, n);
        if (sigma_long <= long_tolerance * reference) {
          detect_failure = "not detectable: mode " + Num(lambda) + " of " + a_name + " on the " +
                           BoundaryName(p.discrete) +
                           " is unobservable from Q (PBH: sigma_min[A - lambda I; Q] = " +
                           Num(sigma_o) + " <= " + Num(o.pbh_tolerance) + " x " +
                           Num(reference) + ", balanced and scaled; confirmed in long double: " +
                           Num(sigma_long) + " <= " + Num(long_tolerance) + " x " +
                           Num(reference) + ")";
        } else {
          undecidable("detectability", lambda, sigma_o, sigma_long, long_tolerance, reference);
        }
      }
    }
  }
  out.cause = detect_failure;
  return out;
}

struct CoreResult {
  RiccatiStatus status = RiccatiStatus::kInvalidInput;
  std::string message;
  RiccatiSolution solution;
  /// Why the first Schur attempt failed (empty if it did not), for the messages of a retry.
  std::string schur_error;
};

// Validates the input and fills the Problem; returns an empty message on success.
std::string Prepare(const Eigen::Ref<const Eigen::MatrixXd>& A,
                    const Eigen::Ref<const Eigen::MatrixXd>& B,
                    const Eigen::Ref<const Eigen::MatrixXd>& Q,
                    const Eigen::Ref<const Eigen::MatrixXd>& R,
                    const Eigen::Ref<const Eigen::MatrixXd>& N_in, bool allow_indefinite_q,
                    Problem& p) {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (n == 0 || A.cols() != n) return "A is " + Shape(A) + ": expected a non-empty square matrix";
  if (B.rows() != n || m == 0) {
    return "B is " + Shape(B) + ": expected " + std::to_string(n) + "xm with m >= 1";
  }
  if (Q.rows() != n || Q.cols() != n) {
    return "Q is " + Shape(Q) + ": expected " + std::to_string(n) + "x" + std::to_string(n);
  }
  if (R.rows() != m || R.cols() != m) {
    return "R is " + Shape(R) + ": expected " + std::to_string(m) + "x" + std::to_string(m);
  }
  p.has_cross_term = N_in.size() != 0;
  if (p.has_cross_term && (N_in.rows() != n || N_in.cols() != m)) {
    return "N is " + Shape(N_in) + ": expected " + std::to_string(n) + "x" + std::to_string(m) +
           " or empty (no cross term)";
  }
  struct Named {
    const char* name;
    const Eigen::Ref<const Eigen::MatrixXd>* matrix;
  };
  for (const Named& item :
       {Named{"A", &A}, Named{"B", &B}, Named{"Q", &Q}, Named{"R", &R}, Named{"N", &N_in}}) {
    if (!item.matrix->allFinite()) {
      return std::string(item.name) + " has a non-finite entry (NaN or Inf)";
    }
  }
  const double q_asymmetry = (Q - Q.transpose()).cwiseAbs().maxCoeff();
  if (q_asymmetry > kSymmetryTolerance * std::max(1.0, Q.cwiseAbs().maxCoeff())) {
    return "Q is not symmetric: max |Q - Q'| = " + Num(q_asymmetry) + " exceeds " +
           Num(kSymmetryTolerance) + " relative";
  }
  const double r_asymmetry = (R - R.transpose()).cwiseAbs().maxCoeff();
  if (r_asymmetry > kSymmetryTolerance * std::max(1.0, R.cwiseAbs().maxCoeff())) {
    return "R is not symmetric: max |R - R'| = " + Num(r_asymmetry) + " exceeds " +
           Num(kSymmetryTolerance) + " relative";
  }
  p.R = 0.5 * (R + R.transpose());
  p.r_factor.compute(p.R);
  double r_equilibrated_rcond = 0.0;
  if (p.r_factor.info() == Eigen::Success && (p.R.diagonal().array() > 0.0).all()) {
    const Eigen::VectorXd s_inv = p.R.diagonal().cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd R_eq = s_inv.asDiagonal() * p.R * s_inv.asDiagonal();
    Eigen::LLT<Eigen::MatrixXd> eq_factor(R_eq);
    if (eq_factor.info() == Eigen::Success) r_equilibrated_rcond = eq_factor.rcond();
  }
  if (p.r_factor.info() != Eigen::Success || !(r_equilibrated_rcond > kMinRcondR)) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> r_eigen(p.R, Eigen::EigenvaluesOnly);
    return "R is not positive definite: eigenvalues in [" +
           Num(r_eigen.eigenvalues().minCoeff()) + ", " + Num(r_eigen.eigenvalues().maxCoeff()) +
           "], expected all > 0 with reciprocal condition (after diagonal equilibration) above " +
           Num(kMinRcondR);
  }
  p.A = A;
  p.E = p.A - Eigen::MatrixXd::Identity(n, n);
  p.B = B;
  p.Q = 0.5 * (Q + Q.transpose());
  p.N = p.has_cross_term ? Eigen::MatrixXd(N_in) : Eigen::MatrixXd::Zero(n, m);
  const Eigen::MatrixXd Rinv_Bt = p.r_factor.solve(B.transpose());
  p.G = B * Rinv_Bt;
  p.G = 0.5 * (p.G + p.G.transpose()).eval();
  p.Ar = p.A;
  p.Qr = p.Q;
  if (p.has_cross_term) {
    const Eigen::MatrixXd Rinv_Nt = p.r_factor.solve(p.N.transpose());
    p.Ar.noalias() -= B * Rinv_Nt;
    p.Qr.noalias() -= p.N * Rinv_Nt;
    p.Qr = 0.5 * (p.Qr + p.Qr.transpose()).eval();
  }
  if (!allow_indefinite_q) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> qr_eigen(p.Qr, Eigen::EigenvaluesOnly);
    const double qr_min = qr_eigen.eigenvalues().minCoeff();
    const double q_scale =
        std::max(p.Q.cwiseAbs().maxCoeff(), qr_eigen.eigenvalues().cwiseAbs().maxCoeff());
    if (qr_min < -kPsdTolerance * q_scale) {
      return std::string(p.has_cross_term ? "Q - N R^-1 N'" : "Q") +
             " is not positive semidefinite: minimum eigenvalue " + Num(qr_min) + " below -" +
             Num(kPsdTolerance) + " x " + Num(q_scale) +
             " (set RiccatiOptions::allow_indefinite_q for a general, non-LQ equation)";
    }
  }
  return "";
}

// The 2n x 2n matrix whose stable invariant subspace is the graph of X:
// CARE the Hamiltonian [Ar, -G; -Qr, -Ar'];
// DARE the Cayley transform (L + sM)^-1 (L - sM) of the symplectic pencil L - zM,
// L = [Ar, 0; -Qr, I], M = [I, G; 0, Ar'], with s = +1 or -1, whichever gives the better
// conditioned L + sM: z -> s(z - s)/(z + s)... maps |z| < 1 to Re < 0 for both signs, and
// L [I; X] = M [I; X] (I + GX)^-1 Ar shows the deflating subspace is the graph of X.
template <typename Scalar>
bool BuildSubspaceMatrix(const Problem& p, const Blocks<Scalar>& b, MatrixT<Scalar>& H,
                         std::string* error) {
  using Matrix = MatrixT<Scalar>;
  const Eigen::Index n = p.A.rows();
  H.resize(2 * n, 2 * n);
  if (!p.discrete) {
    H.topLeftCorner(n, n) = b.Ar;
    H.topRightCorner(n, n) = -b.G;
    H.bottomLeftCorner(n, n) = -b.Qr;
    H.bottomRightCorner(n, n) = -b.Ar.transpose();
    return true;
  }
  Matrix L = Matrix::Zero(2 * n, 2 * n), M = L;
  L.topLeftCorner(n, n) = b.Ar;
  L.bottomLeftCorner(n, n) = -b.Qr;
  L.bottomRightCorner(n, n).setIdentity();
  M.topLeftCorner(n, n).setIdentity();
  M.topRightCorner(n, n) = b.G;
  M.bottomRightCorner(n, n) = b.Ar.transpose();
  Eigen::PartialPivLU<Matrix> plus(L + M), minus(L - M);
  const double rc_plus = static_cast<double>(plus.rcond()),
               rc_minus = static_cast<double>(minus.rcond());
  // Only an exactly singular pair is refused here: rcond is not scale invariant (DAREX 2.3 with
  // entries 1e8 has rcond ~ 1e-16 and is fine); inaccuracy is caught by the checks downstream.
  if (!(std::max(rc_plus, rc_minus) > 0.0)) {
    *error = "symplectic pencil has eigenvalues at both +1 and -1 (on the unit circle): "
             "reciprocal conditions of L + M and L - M are " + Num(rc_plus) + " and " +
             Num(rc_minus);
    return false;
  }
  // s = +1: (L + M)^-1 (L - M), eigenvalue (z - 1)/(z + 1).
  // s = -1: (L - M)^-1 (L + M), eigenvalue (z + 1)/(z - 1). Both send |z| < 1 to Re < 0.
  if (rc_plus >= rc_minus) {
    H = plus.solve(L - M);
  } else {
    H = minus.solve(L + M);
  }
  if (!H.allFinite()) {
    *error = "Cayley transform of the symplectic pencil is not finite (L + M and L - M singular "
             "to working precision: pencil eigenvalues at +1 and -1, on the unit circle)";
    return false;
  }
  return true;
}

// One Schur attempt: X from the stable invariant subspace of H (balanced when `balance`).
// Returns an empty string on success (X finite), else the reason; sets *property when the
// reason is a property of the spectrum (eigenvalues on the boundary / wrong count).
// Scalar = long double: the extended-precision Schur retry (blocks formed in long double from
// the exact double data; X rounded to double on return). axis_roundoff_factor: |Re lambda| up to
// this times eps ||H~||_1 counts as on the boundary (kAxisRoundoffFactor everywhere except the
// certified near-axis solve, which certifies its closed loop afterwards and so needs only the
// sign of each eigenvalue, see CertifiedExtendedSolve).
template <typename Scalar>
std::string SchurSolve(const Problem& p, const Blocks<Scalar>& blocks, const RiccatiOptions& o,
                       bool balance, Eigen::MatrixXd& X, Eigen::VectorXd& d, bool* on_boundary,
                       double axis_roundoff_factor = kAxisRoundoffFactor) {
  using Matrix = MatrixT<Scalar>;
  using ComplexMatrix = ComplexMatrixT<Scalar>;
  constexpr double eps = static_cast<double>(std::numeric_limits<Scalar>::epsilon());
  const Eigen::Index n = p.A.rows(), n2 = 2 * n;
  *on_boundary = false;
  d = Eigen::VectorXd::Ones(n);
  Matrix H;
  std::string error;
  if (!BuildSubspaceMatrix(p, blocks, H, &error)) {
    *on_boundary = true;
    return error;
  }
  d = Eigen::VectorXd::Ones(n);
  if (balance) d = BalanceHamiltonian<Scalar>(H, static_cast<int>(n));
  const double h_norm = static_cast<double>(H.cwiseAbs().colwise().sum().maxCoeff());
  const double roundoff = axis_roundoff_factor * eps * h_norm;
  Eigen::RealSchur<Matrix> schur(H);
  if (schur.info() != Eigen::Success) return "Schur (QR) iteration did not converge";
  ComplexMatrix T, U;
  RealToComplexSchur<Scalar>(schur.matrixT(), schur.matrixU(), T, U);
  int stable_count = 0;
  for (Eigen::Index k = 0; k < n2; ++k) {
    const Complex lambda(static_cast<double>(T(k, k).real()), static_cast<double>(T(k, k).imag()));
    const double threshold = AxisThreshold(lambda, o.imaginary_axis_tolerance, roundoff);
    if (std::abs(lambda.real()) <= threshold) {
      *on_boundary = true;
      return std::string(p.discrete ? "Cayley-transformed symplectic pencil" : "Hamiltonian") +
             " eigenvalue " + Num(lambda) + " within " + Num(threshold) + " of the imaginary axis" +
             (p.discrete ? " (pencil eigenvalue on the unit circle)" : "");
    }
    if (lambda.real() < 0.0) ++stable_count;
  }
  if (stable_count != n) {
    *on_boundary = true;
    return std::to_string(stable_count) + " stable eigenvalues, expected " + std::to_string(n) +
           " (loss of Hamiltonian symmetry)";
  }
  ReorderStableFirst<Scalar>(T, U);
  Eigen::PartialPivLU<ComplexMatrix> u11_factor(U.topLeftCorner(n, n).transpose());
  const double u11_rcond = static_cast<double>(u11_factor.rcond());
  if (!(u11_rcond * o.max_subspace_condition >= 1.0)) {
    return "stable invariant subspace is not a graph: condition of U11 about " +
           Num(1.0 / u11_rcond) + " exceeds " + Num(o.max_subspace_condition);
  }
  const Matrix X_scalar = u11_factor.solve(U.bottomLeftCorner(n, n).transpose()).transpose().real();
  X = X_scalar.template cast<double>();
  X = d.cwiseInverse().asDiagonal() * X * d.cwiseInverse().asDiagonal();
  X = 0.5 * (X + X.transpose()).eval();
  if (!X.allFinite()) return "X = U21 U11^-1 is not finite (U11 singular)";
  return "";
}

struct Iterate {
  Eigen::MatrixXd X, K, residual;
  ResidualParts parts;
  Eigen::VectorXcd poles;
  bool stable = false;
  int steps = 0;
};

bool EvaluateIterate(const Problem& p, const RiccatiOptions& o, Iterate& it) {
  if (!it.X.allFinite() || !Gain(p, it.X, it.K)) return false;
  Eigen::EigenSolver<Eigen::MatrixXd> eigen(p.A - p.B * it.K, /*computeEigenvectors=*/false);
  if (eigen.info() != Eigen::Success) return false;
  it.poles = eigen.eigenvalues();
  it.stable = true;
  for (Eigen::Index i = 0; i < it.poles.size(); ++i) {
    if (!PoleIsStable(it.poles(i), p.discrete, o.imaginary_axis_tolerance)) it.stable = false;
  }
  it.parts = ComputeResidual(p, it.X, it.K, it.residual);
  return true;
}

// Newton-Kleinman (CARE) / Hewer (DARE) in correction form from a stabilizing iterate:
// Ac'D + D Ac = -Res (CARE) or D - Ac'D Ac = Res (DARE), X <- X + D. Returns the iterate with the
// smallest residual. The equations are solved in the balanced coordinates x = D x~ (see the
// assessment in SolveCore). Far from the solution (relative residual above kFarResidual) the
// residual of Newton's iterates need not decrease -- in exact arithmetic X decreases
// monotonically from any stabilizing start, the residual only near the end -- so up to
// kMaxNonMonotoneSteps steps that do not reduce it are accepted there; near the solution a step
// without progress ends the refinement (rounding floor reached).
constexpr double kFarResidual = 1e-6;
constexpr int kMaxNonMonotoneSteps = 40;
void Refine(const Problem& p, const RiccatiOptions& o, const Eigen::VectorXd& d, int max_steps,
            Iterate& it) {
  const Eigen::VectorXd d_inv = d.cwiseInverse();
  Iterate best = it, current = it;
  int non_monotone = 0;
  while (current.parts.relative > o.relative_residual_tolerance && current.steps < max_steps) {
    const ClosedLoopSchur schur =
        ComputeClosedLoopSchur(d_inv.asDiagonal() * (p.A - p.B * current.K) * d.asDiagonal());
    Eigen::MatrixXd delta;
    if (!SolveClosedLoopEquation(schur, d.asDiagonal() * current.residual * d.asDiagonal(),
                                 p.discrete, delta)) {
      break;
    }
    delta = d_inv.asDiagonal() * delta * d_inv.asDiagonal();
    Iterate next;
    next.X = current.X + delta;
    next.steps = current.steps + 1;
    best.steps = next.steps;
    if (!EvaluateIterate(p, o, next) || !next.stable) break;
    if (!(next.parts.norm < current.parts.norm)) {
      if (current.parts.relative <= kFarResidual || ++non_monotone > kMaxNonMonotoneSteps) break;
    }
    current = std::move(next);
    if (current.parts.norm < best.parts.norm) best = current;
    best.steps = current.steps;
  }
  it = std::move(best);
}

// A stabilizing gain for the CARE without the Riccati solution (Bass's method on the unstable
// part; e.g. Sima 1996, sec. 4.3), the start of Newton-Kleinman when the Schur solution is not
// stabilizing. A_r = U T U^H with the modes of Re >= -margin last; the left invariant subspace of
// those modes has a real orthonormal basis W (n x k), W'A_r = F W'. With beta > ||F||_F,
// (F + beta I) is anti-stable and P from (F + beta I) P + P (F + beta I)' = 2 W'GW is positive
// definite when the modes are controllable; K_k = R^-1 B'W P^-1 puts the eigenvalues of
// F - W'B K_k on Re = -beta, the other modes of A_r are untouched, so K = K_k W' + R^-1 N'
// stabilizes A - BK. Returns false when no such gain was found (then the problem is diagnosed).
bool BassStabilizingGain(const Problem& p, const RiccatiOptions& o, Eigen::MatrixXd& K) {
  const Eigen::Index n = p.A.rows();
  const double a_norm = std::max(p.Ar.norm(), std::numeric_limits<double>::min());
  const double margin = std::max(o.imaginary_axis_tolerance, 1e-8) * a_norm;
  Eigen::ComplexSchur<Eigen::MatrixXcd> schur(
      (p.Ar + margin * Eigen::MatrixXd::Identity(n, n)).cast<Complex>());
  if (schur.info() != Eigen::Success) return false;
  Eigen::MatrixXcd T = schur.matrixT(), U = schur.matrixU();
  ReorderStableFirst<double>(T, U);
  Eigen::Index stable = 0;
  while (stable < n && T(stable, stable).real() < 0.0) ++stable;
  const Eigen::Index k = n - stable;
  const Eigen::MatrixXd Rinv_Nt = p.r_factor.solve(p.N.transpose());
  if (k == 0) {
    K = Rinv_Nt;
    return true;
  }
  Eigen::MatrixXd span(n, 2 * k);
  span.leftCols(k) = U.rightCols(k).real();
  span.rightCols(k) = U.rightCols(k).imag();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(span, Eigen::ComputeThinU);
  const Eigen::MatrixXd W = svd.matrixU().leftCols(k);
  const Eigen::MatrixXd F = W.transpose() * p.Ar * W;
  const double beta = F.norm() + margin;
  const Eigen::MatrixXd shifted = -(F + beta * Eigen::MatrixXd::Identity(k, k)).transpose();
  Eigen::MatrixXd P;
  if (!SolveClosedLoopEquation(ComputeClosedLoopSchur(shifted), 2.0 * W.transpose() * p.G * W,
                               /*discrete=*/false, P)) {
    return false;
  }
  Eigen::LLT<Eigen::MatrixXd> p_factor(P);
  if (p_factor.info() != Eigen::Success) return false;
  const Eigen::MatrixXd Kk = p.r_factor.solve((p_factor.solve(W.transpose() * p.B)).transpose());
  K = Kk * W.transpose() + Rinv_Nt;
  return K.allFinite();
}

// X of a stabilizing gain K (CARE): (A - BK)'X + X(A - BK) + Q - NK - K'N' + K'RK = 0.
bool CostOfGain(const Problem& p, const Eigen::VectorXd& d, const Eigen::MatrixXd& K,
                Eigen::MatrixXd& X) {
  const Eigen::MatrixXd C =
      p.Q - p.N * K - K.transpose() * p.N.transpose() + K.transpose() * p.R * K;
  const Eigen::VectorXd d_inv = d.cwiseInverse();
  const ClosedLoopSchur schur =
      ComputeClosedLoopSchur(d_inv.asDiagonal() * (p.A - p.B * K) * d.asDiagonal());
  if (!SolveClosedLoopEquation(schur, d.asDiagonal() * C * d.asDiagonal(), false, X)) return false;
  X = d_inv.asDiagonal() * X * d_inv.asDiagonal();
  return X.allFinite();
}

// Newton steps allowed after the Bass restart: from a far start Newton needs about
// log2(||X0|| / ||X||) + 6 steps; 60 covers starts 1e15 too large.
constexpr int kMaxRestartNewtonSteps = 60;

// Boundary threshold of the near-axis retry (RiccatiOptions::resolve_near_axis): a few ulps; the
// rounding threshold 100 eps ||H~|| of AxisThreshold still applies.
constexpr double kNearAxisTolerance = 4 * kEps;

// Condition and forward error estimates of an iterate (step 10 of the method).
struct Assessment {
  double condition = 0.0, forward_error = 0.0, gain_error = 0.0, gain_error_norm = 0.0,
         theta = 0.0;
};

// The solution record of an accepted iterate, shared by the double/extended path (SolveCore)
// and the certified long double path (CertifiedExtendedSolve), so both fill every field alike.
RiccatiSolution SolutionFrom(const Iterate& it, const Assessment& a, std::string method) {
  RiccatiSolution s;
  s.X = it.X;
  s.K = it.K;
  s.closed_loop_poles = it.poles;
  s.residual_norm = it.parts.norm;
  s.relative_residual = it.parts.relative;
  s.refinement_steps = it.steps;
  s.condition_estimate = a.condition;
  s.forward_error_estimate = a.forward_error;
  s.gain_error_estimate = a.gain_error;
  s.gain_error_norm_estimate = a.gain_error_norm;
  s.inverse_separation = a.theta;
  s.method = std::move(method);
  return s;
}

// X >= 0 within kPsdTolerance relative to ||X|| (the stabilizing solution of an LQ problem with
// Q >= 0 is positive semidefinite). Returns the extreme eigenvalues for the message.
struct PsdCheck {
  bool ok = true;
  double min_eigenvalue = 0.0, max_abs_eigenvalue = 0.0;
};
PsdCheck CheckPositiveSemidefinite(const Eigen::MatrixXd& X) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> x_eigen(X, Eigen::EigenvaluesOnly);
  PsdCheck c;
  c.min_eigenvalue = x_eigen.eigenvalues().minCoeff();
  c.max_abs_eigenvalue = x_eigen.eigenvalues().cwiseAbs().maxCoeff();
  c.ok = !(c.min_eigenvalue <
           -kPsdTolerance * std::max(c.max_abs_eigenvalue, std::numeric_limits<double>::min()));
  return c;
}

Assessment Assess(const Problem& p, const Eigen::VectorXd& d, const Iterate& best) {
  // Computed in the balanced state coordinates x = D x~ (Ac~ = D^-1 Ac D): the Lyapunov/Stein
  // operator commutes with the congruence, Omega~^-1(D C D) = D Omega^-1(C) D, so the results are
  // the same matrices, but a closed loop whose entries span 16 decades (badly scaled data) has a
  // Schur form whose small pivots are lost against the large ones when left unscaled.
  Assessment a;
  const Eigen::VectorXd d_inv = d.cwiseInverse();
  const ClosedLoopSchur schur =
      ComputeClosedLoopSchur(d_inv.asDiagonal() * (p.A - p.B * best.K) * d.asDiagonal());
  Eigen::MatrixXd correction, Y;
  const bool solved_correction = SolveClosedLoopEquation(
      schur, d.asDiagonal() * best.residual * d.asDiagonal(), p.discrete, correction);
  const Eigen::MatrixXd d_squared = d.cwiseAbs2().asDiagonal();
  const bool solved_identity = SolveClosedLoopEquation(schur, d_squared, p.discrete, Y);
  if (solved_correction) correction = d_inv.asDiagonal() * correction * d_inv.asDiagonal();
  if (solved_identity) Y = d_inv.asDiagonal() * Y * d_inv.asDiagonal();
  const double x_norm = std::max(best.X.norm(), std::numeric_limits<double>::min());
  const double theta = solved_identity ? Y.norm() : std::numeric_limits<double>::infinity();
  const double a_norm = p.A.norm(), g_norm = p.G.norm(), q_norm = p.Q.norm();
  const double numerator =
      p.discrete ? q_norm + a_norm * a_norm * x_norm + a_norm * a_norm * g_norm * x_norm * x_norm
                 : q_norm + 2.0 * a_norm * x_norm + g_norm * x_norm * x_norm;
  a.condition = std::max(1.0, theta * numerator / x_norm);
  a.theta = theta;
  // The next Newton correction, computed from the rounded residual, already contains the
  // rounding floor; the norm-based cond * eps is far too pessimistic to add (measured: 1e13 and
  // more on stiff chains whose X is accurate to 1e-12).
  a.forward_error =
      solved_correction ? correction.norm() / x_norm : std::numeric_limits<double>::infinity();
  // First-order error of the gain from the same correction dX: CARE dK = R^-1 B' dX; DARE
  // dK = (R + B'XB)^-1 B' dX (A - BK). K is often far better conditioned than X (CAREX 2.8 at
  // eps = 1e-6: X error 4e-4, K error 3e-10, both predicted), and K is what a design uses.
  //
  // The first-order estimate takes the direction of dX from the rounded residual. When that
  // residual is rounding noise (stiff chains, Schur X with no Newton step left to take), its
  // direction is not the error's, and B' can annihilate most of it: measured on the chain and
  // CAREX collections, the actual K error was up to 1e7 times the first-order estimate. The
  // norm-based estimate ||M|| ||dX|| / ||K|| (M the map X -> K) ignores the direction; it is
  // reported beside the first one (gain_error_norm_estimate), not used for acceptance, because
  // it overestimates by up to ~1e5 when B' does annihilate the error (CAREX 4.1: 1.8e-5 for an
  // actual 3.8e-9), and would then refuse good gains.
  double gain_error = std::numeric_limits<double>::infinity();
  double gain_error_norm = std::numeric_limits<double>::infinity();
  if (solved_correction) {
    Eigen::MatrixXd dK;
    double natural_scale = 0.0;  // size of the map X -> K times ||X||
    double correction_to_gain = 0.0;  // ||M||_F (times ||A - BK||_F for DARE)
    if (!p.discrete) {
      const Eigen::MatrixXd map = p.r_factor.solve(p.B.transpose());
      dK = map * correction;
      correction_to_gain = map.norm();
    } else {
      Eigen::MatrixXd S = p.R + p.B.transpose() * best.X * p.B;
      S = 0.5 * (S + S.transpose()).eval();
      const Eigen::MatrixXd map = S.ldlt().solve(p.B.transpose());
      const Eigen::MatrixXd closed_loop = p.A - p.B * best.K;
      dK = map * correction * closed_loop;
      correction_to_gain = map.norm() * closed_loop.norm();
    }
    natural_scale = correction_to_gain * x_norm;
    // A gain far below its natural scale (DAREX 4.1: K = 0 exactly, computed as 1e-18) has no
    // meaningful relative error; it is measured against kGainScaleFloor times that scale.
    const double k_scale = std::max(best.K.norm(), kGainScaleFloor * natural_scale);
    gain_error = k_scale > 0.0 ? dK.norm() / k_scale : 0.0;
    if (!std::isfinite(gain_error)) gain_error = std::numeric_limits<double>::infinity();
    gain_error_norm = k_scale > 0.0 ? correction_to_gain * correction.norm() / k_scale : 0.0;
    if (!std::isfinite(gain_error_norm)) gain_error_norm = std::numeric_limits<double>::infinity();
    gain_error_norm = std::max(gain_error_norm, gain_error);
  }
  a.gain_error = gain_error;
  a.gain_error_norm = gain_error_norm;
  return a;
}

// ---- Extended-precision refinement (x87 80-bit long double, eps 5.4e-20) ----
// Newton-Kleinman / Hewer as mixed-precision iterative refinement: X, K and the residual are
// kept and computed in long double from the exact double data, the correction equation is
// solved in double (Bartels-Stewart as in Refine). A correction computed to relative accuracy
// delta < 1 still contracts the error by about delta per step, so the iteration converges to
// the accuracy at which the residual is computed (about 1e3 times better than in double), as long
// as the double Lyapunov/Stein solve is not hopeless. This is what the badly conditioned cases
// need: their double residual is dominated by cancellation of terms of size ||X|| ||A||, not by
// an inaccurate correction. Products use Eigen's generic (non-BLAS) kernels; the stage runs only
// when the double result would be refused, so ordinary problems pay nothing.
using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
constexpr long double kLongEps = std::numeric_limits<long double>::epsilon();
// Steps of the extended stage: linear convergence with a factor of at most about 1e-3 (the
// double correction's accuracy on the cases that need it) reaches the long double floor from a
// double-accurate start in a few steps; two steps without a smaller residual end it.
constexpr int kMaxExtendedSteps = 20;
constexpr int kMaxExtendedStalls = 2;

struct ExtendedProblem {
  LongMatrix A, E, B, Q, R, N;
  Eigen::LLT<LongMatrix> r_factor;
};

// The problem data in long double (exact: they are doubles); check r_factor.info() before use.
ExtendedProblem MakeExtendedProblem(const Problem& p) {
  ExtendedProblem e;
  e.A = p.A.cast<long double>();
  e.E = p.E.cast<long double>();
  e.B = p.B.cast<long double>();
  e.Q = p.Q.cast<long double>();
  e.R = p.R.cast<long double>();
  e.N = p.N.cast<long double>();
  e.r_factor.compute(e.R);
  return e;
}

bool ExtendedGain(const Problem& p, const ExtendedProblem& e, const LongMatrix& X,
                  LongMatrix& K) {
  if (!p.discrete) {
    K = e.r_factor.solve(e.B.transpose() * X + e.N.transpose());
  } else {
    const LongMatrix XB = X * e.B;
    LongMatrix S = e.R + e.B.transpose() * XB;
    S = (0.5L * (S + S.transpose())).eval();
    Eigen::LDLT<LongMatrix> factor(S);
    if (factor.info() != Eigen::Success) return false;
    K = factor.solve(XB.transpose() * e.A + e.N.transpose());
  }
  return K.allFinite();
}

// Same residual and relative residual as ComputeResidual, in long double.
ResidualParts ExtendedResidual(const Problem& p, const ExtendedProblem& e, const LongMatrix& X,
                               const LongMatrix& K, LongMatrix& residual) {
  return ResidualOf(p.discrete, e.A, e.E, e.B, e.Q, e.N, X, K, residual);
}

bool AllPolesStable(const Problem& p, const RiccatiOptions& o, const Eigen::MatrixXd& K,
                    Eigen::VectorXcd* poles) {
  Eigen::EigenSolver<Eigen::MatrixXd> eigen(p.A - p.B * K, /*computeEigenvectors=*/false);
  if (eigen.info() != Eigen::Success) return false;
  *poles = eigen.eigenvalues();
  for (Eigen::Index i = 0; i < poles->size(); ++i) {
    if (!PoleIsStable((*poles)(i), p.discrete, o.imaginary_axis_tolerance)) return false;
  }
  return true;
}

// Refines a stabilizing iterate in extended precision; on return `it` holds the best iterate
// rounded to double with its extended-precision residual (rounded). Returns false when no
// stabilizing iterate with a finite gain came out.
bool ExtendedRefine(const Problem& p, const RiccatiOptions& o, const Eigen::VectorXd& d,
                    Iterate& it) {
  const ExtendedProblem e = MakeExtendedProblem(p);
  if (e.r_factor.info() != Eigen::Success) return false;
  const Eigen::VectorXd d_inv = d.cwiseInverse();
  LongMatrix X = it.X.cast<long double>(), K, residual;
  if (!ExtendedGain(p, e, X, K)) return false;
  ResidualParts parts = ExtendedResidual(p, e, X, K, residual);
  LongMatrix best_X = X, best_K = K, best_residual = residual;
  ResidualParts best_parts = parts;
  int steps = 0, stalls = 0;
  while (steps < kMaxExtendedSteps && parts.relative > 10.0 * static_cast<double>(kLongEps)) {
    const Eigen::MatrixXd Ac = (e.A - e.B * K).cast<double>();
    const ClosedLoopSchur schur = ComputeClosedLoopSchur(d_inv.asDiagonal() * Ac * d.asDiagonal());
    const Eigen::MatrixXd r = residual.cast<double>();
    Eigen::MatrixXd delta;
    if (!SolveClosedLoopEquation(schur, d.asDiagonal() * r * d.asDiagonal(), p.discrete, delta)) {
      break;
    }
    delta = d_inv.asDiagonal() * delta * d_inv.asDiagonal();
    LongMatrix next_X = X + delta.cast<long double>();
    next_X = (0.5L * (next_X + next_X.transpose())).eval();
    LongMatrix next_K, next_residual;
    if (!next_X.allFinite() || !ExtendedGain(p, e, next_X, next_K)) break;
    Eigen::VectorXcd poles;
    if (!AllPolesStable(p, o, next_K.cast<double>(), &poles)) break;
    const ResidualParts next_parts = ExtendedResidual(p, e, next_X, next_K, next_residual);
    ++steps;
    if (!(next_parts.norm < parts.norm) && ++stalls >= kMaxExtendedStalls) break;
    X = std::move(next_X);
    K = std::move(next_K);
    residual = std::move(next_residual);
    parts = next_parts;
    if (parts.norm < best_parts.norm) {
      best_X = X;
      best_K = K;
      best_residual = residual;
      best_parts = parts;
    }
  }
  it.X = best_X.cast<double>();
  it.K = best_K.cast<double>();
  it.residual = best_residual.cast<double>();
  it.parts = best_parts;
  it.steps += steps;
  it.stable = AllPolesStable(p, o, it.K, &it.poles);
  return it.stable && it.X.allFinite() && it.K.allFinite();
}

// Confirmation of an undetectability verdict in extended precision. detectability_tolerance is
// a few hundred ulps of double above rounding; a mode seen only through an eigenvalue of Q 16
// decades below ||Q|| (CAREX 2.6 at eps = 1e8: ||Qv|| / ||Q|| = 1.5e-16) is at the rounding
// level of double, where the test cannot tell "seen weakly" from "unseen". The data are exact
// doubles, so the eigenvector v of the mode and ||Q v|| are recomputed in long double and the
// mode counts as seen when ||Q v|| exceeds the same number of ulps of long double, i.e. the
// threshold scaled by eps_long / eps_double = 2.4e-4. A truly unseen mode (Q v = 0 up to
// rounding) stays at the long double rounding level and is still refused.
bool SeenInExtendedPrecision(const Eigen::MatrixXd& A_s, const Eigen::MatrixXd& Q_s,
                             Complex lambda, double threshold) {
  using LongComplex = std::complex<long double>;
  const LongMatrix A_l = A_s.cast<long double>();
  Eigen::ComplexEigenSolver<LongMatrix> eigen(A_l, /*computeEigenvectors=*/true);
  if (eigen.info() != Eigen::Success) return false;
  Eigen::Index closest = 0;
  for (Eigen::Index i = 1; i < eigen.eigenvalues().size(); ++i) {
    const LongComplex target(lambda.real(), lambda.imag());
    if (std::abs(eigen.eigenvalues()(i) - target) <
        std::abs(eigen.eigenvalues()(closest) - target)) {
      closest = i;
    }
  }
  const Eigen::Matrix<LongComplex, Eigen::Dynamic, 1> v =
      eigen.eigenvectors().col(closest).normalized();
  const long double seen = (Q_s.cast<long double>().cast<LongComplex>() * v).norm();
  const long double scaled = static_cast<long double>(threshold) * (kLongEps / kEps);
  return std::isfinite(static_cast<double>(seen)) && seen > scaled;
}

// Precision of the Schur step (the refinement and the checks are the same for both).
enum class SchurPrecision { kDouble, kExtended };

CoreResult SolveCore(const Problem& p, const RiccatiOptions& o, SchurPrecision precision);

// The near-axis retry (RiccatiOptions::resolve_near_axis): the whole solve again with the
// boundary threshold at the rounding level. The extended stage stays on: with the DARE residual
// in the E = A - I form and the rounding of the residual in the error estimate (see Assess), the
// estimate is an upper bound there too (DAREX 2.5 at 1e12, closed-loop pole 2e-12 inside the
// circle). Returns true with *result set when the retry succeeded.
bool NearAxisRetry(const Problem& p, const RiccatiOptions& o, SchurPrecision precision,
                   CoreResult* result) {
  if (!o.resolve_near_axis || !(o.imaginary_axis_tolerance > kNearAxisTolerance)) return false;
  RiccatiOptions near = o;
  near.imaginary_axis_tolerance = kNearAxisTolerance;
  CoreResult retry = SolveCore(p, near, precision);
  if (retry.status != RiccatiStatus::kSuccess) return false;
  const std::string suffix = "-near-axis";  // the certified solve (nested) already has it
  const std::string& m = retry.solution.method;
  if (m.size() < suffix.size() || m.compare(m.size() - suffix.size(), suffix.size(), suffix) != 0) {
    retry.solution.method += suffix;
  }
  *result = std::move(retry);
  return true;
}

// The extended-precision Schur retry: the whole solve again with the Hamiltonian (Cayley
// matrix) formed, balanced, Schur-decomposed and reordered in long double (eps 5.4e-20), X
// rounded to double, then the same refinement and checks. A near-multiple eigenvalue pair at
// distance delta from the boundary is resolved when delta >> sqrt(eps ||H||): CAREX 2.8 at
// eps = 1e-8 has the pairs +-1e-8 + i, at sqrt(eps) in double but 50 x sqrt(eps_long). Runs only
// on a refusal path that no confirmed property of the problem explains, and only with
// extended_precision_refinement (and max_refinement_steps > 0). Method prefix "long-double-".
// On failure *result keeps the retry's status and message (schur_error says what long double
// saw) and false is returned.
bool ExtendedSchurRetry(const Problem& p, const RiccatiOptions& o, SchurPrecision precision,
                        CoreResult* result) {
  if (precision != SchurPrecision::kDouble || !o.extended_precision_refinement ||
      o.max_refinement_steps <= 0) {
    return false;
  }
  CoreResult retry = SolveCore(p, o, SchurPrecision::kExtended);
  if (retry.status != RiccatiStatus::kSuccess) {
    result->schur_error = retry.schur_error;
    return false;
  }
  retry.solution.method = "long-double-" + retry.solution.method;
  *result = std::move(retry);
  return true;
}

// ---- Certified near-axis solve in long double ----
// CAREX 2.8 at eps = 1e-8: the PBH tests cannot decide stabilizability in double (sigma_min 1.4e-8
// at the tolerance), long double shows the problem stabilizable, and the Hamiltonian eigenvalues
// are -5e-17 +- i: the optimal closed loop is stable by 5e-17. Double precision cannot resolve
// that margin (eigenvalues of A - BK computed in double carry errors of ~1e-16, the closed-loop
// Lyapunov operator has sep ~1e-16, so Newton corrections and error estimates in double are
// noise), which is why every double-precision path refuses the case. Long double (eps 1.1e-19)
// resolves it, so the solution is computed AND certified there:
//  1. the Hamiltonian (Cayley matrix) is Schur-decomposed in long double with the boundary
//     threshold at rounding level (4 eps_long relative, 1 x eps_long ||H~||): only the sign of
//     each eigenvalue matters, because step 3 certifies the result;
//  2. Newton-Kleinman (Hewer) steps with X, K, the residual AND the Lyapunov (Stein) correction
//     in long double, until the correction stops shrinking; the last correction dX is the
//     first-order error estimate (as in Assess, now resolved: sep ~1e-16 >> eps_long);
//  3. certification of the gain actually returned (K rounded to double): the eigenvalues of
//     A - B K are computed in long double from the exact double data, each with its condition
//     number kappa_i = ||y_i|| ||x_i|| / |y_i' x_i| (rows of V^-1 are the left eigenvectors), and
//     the loop is accepted only when Re lambda_i + c kappa_i eps_long ||A - BK||_F < 0 (discrete:
//     |lambda_i| + ... < 1) for every i, c = kCertificationFactor x n: the first-order
//     (Wilkinson) perturbation bound for a backward error c eps_long ||A_c|| of the QR
//     eigensolver, with a margin of about 10 over its usual n eps ||A|| backward error. For
//     CAREX 2.8 at 1e-8: kappa = 1.0 for the pair at -5.006e-17 +- i, bound 1.9e-17 (measured
//     with mpmath at 200 bits: the eigenvalues of A - B K for the rounded K are -5.006e-17 +- i).
//  4. the same acceptance as every other path: relative residual (in long double), X >= 0, gain
//     error estimate <= max_forward_error_estimate.
// A stable X of the CARE (DARE) that satisfies the equation is the unique stabilizing solution,
// so 3 + 4 certify the result whatever step 1 picked. Method "long-double-schur-near-axis";
// closed_loop_poles are the long double eigenvalues rounded to double (a double eigenvalue
// solver applied to A - BK may see them on either side of the axis). Runs only on the refusal
// paths where no property of the problem is confirmed, after every double and extended retry.
constexpr double kCertificationFactor = 10.0;
constexpr double kLongNearAxisTolerance = 4 * static_cast<double>(kLongEps);

bool CertifiedExtendedSolve(const Problem& p, const RiccatiOptions& o, CoreResult* result,
                            std::string* why) {
  using LongComplex = std::complex<long double>;
  using LongComplexMatrix = ComplexMatrixT<long double>;
  if (!o.resolve_near_axis || !o.extended_precision_refinement || o.max_refinement_steps <= 0) {
    *why = "certified long double solve disabled by the options";
    return false;
  }
  const Eigen::Index n = p.A.rows();
  RiccatiOptions near = o;
  near.imaginary_axis_tolerance = kLongNearAxisTolerance;
  Eigen::MatrixXd X_schur;
  Eigen::VectorXd d;
  bool on_boundary = false;
  const std::string schur_error =
      SchurSolve<long double>(p, ExtendedBlocks(p), near, o.scale_hamiltonian, X_schur, d,
                              &on_boundary, /*axis_roundoff_factor=*/1.0);
  if (!schur_error.empty()) {
    *why = "long double Schur at rounding-level threshold: " + schur_error;
    return false;
  }
  const ExtendedProblem e = MakeExtendedProblem(p);
  if (e.r_factor.info() != Eigen::Success) {
    *why = "R not factorizable in long double";
    return false;
  }
  const LongMatrix D = d.cast<long double>().asDiagonal();
  const LongMatrix D_inv = d.cwiseInverse().cast<long double>().asDiagonal();
  // Step 2: Newton in long double; keep the iterate whose correction is smallest.
  LongMatrix X = X_schur.cast<long double>();
  LongMatrix best_X, best_K, best_residual, best_dX;
  ResidualParts best_parts;
  long double best_dX_norm = std::numeric_limits<long double>::infinity();
  int steps = 0, best_steps = 0;
  for (int iteration = 0; iteration <= kMaxExtendedSteps; ++iteration) {
    LongMatrix K, residual;
    if (!X.allFinite() || !ExtendedGain(p, e, X, K)) break;
    const ResidualParts parts = ExtendedResidual(p, e, X, K, residual);
    const ClosedLoopSchurT<long double> schur =
        ComputeClosedLoopSchurT<long double>(D_inv * (e.A - e.B * K) * D);
    LongMatrix dX;
    if (!SolveClosedLoopEquationT<long double>(schur, LongMatrix(D * residual * D), p.discrete,
                                               dX)) {
      break;
    }
    dX = (D_inv * dX * D_inv).eval();
    const long double dX_norm = dX.norm();
    if (!(dX_norm < best_dX_norm)) break;
    best_X = X;
    best_K = K;
    best_residual = residual;
    best_dX = dX;
    best_parts = parts;
    best_dX_norm = dX_norm;
    best_steps = steps;
    if (dX_norm <= kLongEps * X.norm()) break;
    X = X + dX;
    X = (0.5L * (X + X.transpose())).eval();
    ++steps;
  }
  if (!std::isfinite(static_cast<double>(best_dX_norm))) {
    *why = "no long double iterate with a solvable closed-loop Lyapunov equation";
    return false;
  }
  Iterate it;
  it.X = best_X.cast<double>();
  it.X = 0.5 * (it.X + it.X.transpose()).eval();
  it.K = best_K.cast<double>();
  it.residual = best_residual.cast<double>();
  it.parts = best_parts;
  it.steps = best_steps;
  // Step 3: certify the closed loop of the returned (double) gain in long double.
  const LongMatrix Ac = e.A - e.B * it.K.cast<long double>();
  Eigen::ComplexEigenSolver<LongMatrix> eigen(Ac, /*computeEigenvectors=*/true);
  if (eigen.info() != Eigen::Success) {
    *why = "long double eigenvalues of A - BK did not converge";
    return false;
  }
  const LongComplexMatrix& V = eigen.eigenvectors();
  Eigen::PartialPivLU<LongComplexMatrix> v_factor(V);
  const LongComplexMatrix W = v_factor.inverse();
  const long double ac_norm = Ac.norm();
  it.poles.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const LongComplex lambda = eigen.eigenvalues()(i);
    const long double kappa = W.row(i).norm() * V.col(i).norm();
    const long double bound = static_cast<long double>(kCertificationFactor) *
                              static_cast<long double>(n) * kLongEps * ac_norm * kappa;
    const long double excess = p.discrete ? std::abs(lambda) + bound - 1.0L : lambda.real() + bound;
    it.poles(i) = Complex(static_cast<double>(lambda.real()), static_cast<double>(lambda.imag()));
    if (!std::isfinite(static_cast<double>(kappa)) || !(excess < 0.0L)) {
      *why = "closed-loop pole " + Num(it.poles(i)) + " of the long double solution not certified " +
             (p.discrete ? "inside the unit circle" : "in the open left half-plane") +
             " (eigenvalue condition " + Num(static_cast<double>(kappa)) + ", bound " +
             Num(static_cast<double>(bound)) + ")";
      return false;
    }
  }
  it.stable = true;
  // Step 4: estimates from the last long double correction, acceptance as in SolveCore.
  const double x_norm = std::max(it.X.norm(), std::numeric_limits<double>::min());
  const ClosedLoopSchurT<long double> final_schur =
      ComputeClosedLoopSchurT<long double>(D_inv * Ac * D);
  LongMatrix Y;
  const bool solved_identity = SolveClosedLoopEquationT<long double>(
      final_schur, LongMatrix(D * D), p.discrete, Y);
  const double theta = solved_identity ? static_cast<double>((D_inv * Y * D_inv).norm())
                                       : std::numeric_limits<double>::infinity();
  const double a_norm = p.A.norm(), g_norm = p.G.norm(), q_norm = p.Q.norm();
  const double numerator =
      p.discrete ? q_norm + a_norm * a_norm * x_norm + a_norm * a_norm * g_norm * x_norm * x_norm
                 : q_norm + 2.0 * a_norm * x_norm + g_norm * x_norm * x_norm;
  LongMatrix dK;
  long double correction_to_gain = 0;
  if (!p.discrete) {
    const LongMatrix map = e.r_factor.solve(e.B.transpose());
    dK = map * best_dX;
    correction_to_gain = map.norm();
  } else {
    LongMatrix S = e.R + e.B.transpose() * best_X * e.B;
    S = (0.5L * (S + S.transpose())).eval();
    const LongMatrix map = S.ldlt().solve(e.B.transpose());
    dK = map * best_dX * Ac;
    correction_to_gain = map.norm() * ac_norm;
  }
  const double natural_scale = static_cast<double>(correction_to_gain) * x_norm;
  const double k_scale = std::max(it.K.norm(), kGainScaleFloor * natural_scale);
  // The returned X and K are rounded to double: one ulp added, as in the extended refinement.
  const double gain_error =
      (k_scale > 0.0 ? static_cast<double>(dK.norm()) / k_scale : 0.0) + kEps;
  const double gain_error_norm = std::max(
      gain_error,
      (k_scale > 0.0 ? static_cast<double>(correction_to_gain * best_dX_norm) / k_scale : 0.0) +
          kEps);
  const double forward_error = static_cast<double>(best_dX_norm) / x_norm + kEps;
  if (it.parts.relative > o.relative_residual_tolerance ||
      !(gain_error <= o.max_forward_error_estimate)) {
    *why = "long double solution: relative residual " + Num(it.parts.relative) +
           ", gain error estimate " + Num(gain_error);
    return false;
  }
  if (!o.allow_indefinite_q && !CheckPositiveSemidefinite(it.X).ok) {
    *why = "long double solution: X not positive semidefinite";
    return false;
  }
  Assessment assessment;
  assessment.condition = std::max(1.0, theta * numerator / x_norm);
  assessment.forward_error = forward_error;
  assessment.gain_error = gain_error;
  assessment.gain_error_norm = gain_error_norm;
  assessment.theta = theta;
  CoreResult out;
  out.status = RiccatiStatus::kSuccess;
  out.solution = SolutionFrom(it, assessment, "long-double-schur-near-axis");
  *result = std::move(out);
  return true;
}

std::string RunSchur(const Problem& p, const RiccatiOptions& o, SchurPrecision precision,
                     bool balance, Eigen::MatrixXd& X, Eigen::VectorXd& d, bool* on_boundary) {
  if (precision == SchurPrecision::kExtended) {
    return SchurSolve<long double>(p, ExtendedBlocks(p), o, balance, X, d, on_boundary);
  }
  return SchurSolve<double>(p, DoubleBlocks(p), o, balance, X, d, on_boundary);
}

CoreResult SolveCore(const Problem& p, const RiccatiOptions& o, SchurPrecision precision) {
  CoreResult out;
  const Eigen::Index n = p.A.rows();
  auto fail = [&](RiccatiStatus status, std::string text) {
    out.status = status;
    out.message = std::move(text);
    return out;
  };

  // ---- Detectability of (Q_r, A_r) on unstable modes (refused by design, see header) ----
  // On the state-scaled blocks from the balancing of the subspace matrix: invariant under state
  // scaling, and the tolerance is relative to the balanced ||Q~||.
  Eigen::MatrixXd X;
  Eigen::VectorXd d;
  bool on_boundary = false;
  std::string schur_error = RunSchur(p, o, precision, o.scale_hamiltonian, X, d, &on_boundary);
  out.schur_error = schur_error;
  if (!o.allow_indefinite_q) {
    const Eigen::MatrixXd A_s = d.cwiseInverse().asDiagonal() * p.Ar * d.asDiagonal();
    const Eigen::MatrixXd Q_s = d.asDiagonal() * p.Qr * d.asDiagonal();
    const double q_norm = Q_s.cwiseAbs().colwise().sum().maxCoeff();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> q_eigen(Q_s, Eigen::EigenvaluesOnly);
    if (q_eigen.eigenvalues().minCoeff() <= o.detectability_tolerance * q_norm) {
      Eigen::ComplexEigenSolver<Eigen::MatrixXd> a_eigen(A_s, /*computeEigenvectors=*/true);
      if (a_eigen.info() == Eigen::Success) {
        for (Eigen::Index i = 0; i < n; ++i) {
          const Complex lambda = a_eigen.eigenvalues()(i);
          const bool unstable = p.discrete ? std::abs(lambda) >= 1.0 - o.imaginary_axis_tolerance
                                           : lambda.real() >= -AxisThreshold(
                                                                  lambda,
                                                                  o.imaginary_axis_tolerance,
                                                                  0.0);
          if (!unstable) continue;
          const Eigen::VectorXcd v = a_eigen.eigenvectors().col(i).normalized();
          const double seen = (Q_s.cast<Complex>() * v).norm();
          if (seen <= o.detectability_tolerance * q_norm &&
              !SeenInExtendedPrecision(A_s, Q_s, lambda, o.detectability_tolerance * q_norm)) {
            return fail(RiccatiStatus::kNoStabilizingSolution,
                        "(Q, A) not detectable: mode " + Num(lambda) + " of " +
                            std::string(p.has_cross_term ? "A - B R^-1 N'" : "A") +
                            (p.discrete ? " is not inside the unit circle"
                                        : " is not in the open left half-plane") +
                            " and ||Q v|| = " + Num(seen) + " <= " +
                            Num(o.detectability_tolerance) + " x ||Q|| = " + Num(q_norm) +
                            " (after scaling; the stabilizing solution would not be the LQ "
                            "optimum)");
          }
        }
      }
    }
  }

  // ---- Schur solution, fallback to the unbalanced Schur step ----
  Iterate best;
  std::string method = "schur";
  if (schur_error.empty()) {
    best.X = X;
    if (!EvaluateIterate(p, o, best)) best.stable = false;
  }
  if ((!schur_error.empty() || !best.stable) && o.scale_hamiltonian && !on_boundary) {
    Eigen::VectorXd d_plain;
    bool boundary_plain = false;
    Eigen::MatrixXd X_plain;
    const std::string error_plain =
        RunSchur(p, o, precision, false, X_plain, d_plain, &boundary_plain);
    if (error_plain.empty()) {
      Iterate alt;
      alt.X = X_plain;
      if (EvaluateIterate(p, o, alt) && alt.stable) {
        best = std::move(alt);
        method = "schur-unbalanced";
        schur_error.clear();
      }
    }
  }
  // ---- Newton-Kleinman restart from a stabilizing gain (CARE) ----
  // When the Schur X does not stabilize, or Newton from it stalls above the tolerance (an
  // inaccurate subspace of a badly conditioned Hamiltonian), Newton is restarted from Bass's
  // stabilizing gain and the better of the two results is kept.
  if (schur_error.empty() && best.stable) Refine(p, o, d, o.max_refinement_steps, best);
  const bool schur_ok = schur_error.empty() && best.stable &&
                        best.parts.relative <= o.relative_residual_tolerance;
  if (!schur_ok && !p.discrete && !on_boundary && o.max_refinement_steps > 0) {
    Iterate restart;
    if (BassStabilizingGain(p, o, restart.K) && CostOfGain(p, d, restart.K, restart.X) &&
        EvaluateIterate(p, o, restart) && restart.stable) {
      Refine(p, o, d, std::max(o.max_refinement_steps, kMaxRestartNewtonSteps), restart);
      const bool better = !(schur_error.empty() && best.stable) ||
                          restart.parts.relative < best.parts.relative;
      if (better) {
        best = std::move(restart);
        method = "newton-restart";
        schur_error.clear();
      }
    }
  }
  if (!schur_error.empty() || !best.stable) {
    const Diagnosis diagnosis = DiagnoseByPbh(p, d, o);
    if (!diagnosis.cause.empty()) {
      // The PBH tests work at a fixed relative tolerance, so a mode at that distance from the
      // claimed property (a mode 1e-12 inside the unit circle, DAREX 2.5 at 1e12, fails the
      // balanced detectability test) may be classified as one although a stabilizing solution
      // exists. Before claiming the property, the near-axis retry (rounding-level boundary
      // threshold) is tried: a solution that passes every check (stable loop, residual, gain
      // error estimate) disproves the claim -- its gain stabilizes (A, B), and a mode on the
      // boundary unobservable from Q would put Hamiltonian eigenvalues on the boundary, where no
      // stabilizing solution exists.
      if (CoreResult retry; NearAxisRetry(p, o, precision, &retry)) return retry;
      return fail(RiccatiStatus::kNoStabilizingSolution, diagnosis.cause);
    }
    // From here on no property of the problem is confirmed: with Q >= 0 a stabilizing solution
    // exists (or, undecidable, cannot be excluded), so the Schur step is repeated in long double
    // (ExtendedSchurRetry) before a numerical refusal.
    if (!diagnosis.undecidable.empty()) {
      if (CoreResult retry; NearAxisRetry(p, o, precision, &retry)) return retry;
      CoreResult extended;
      if (ExtendedSchurRetry(p, o, precision, &extended)) return extended;
      std::string certified_why;
      if (CoreResult certified; precision == SchurPrecision::kDouble &&
                                CertifiedExtendedSolve(p, o, &certified, &certified_why)) {
        return certified;
      }
      // CAREX 2.8 at eps = 1e-8 (Hamiltonian eigenvalues -5e-17 +- i) is solved by the certified
      // solve above. What reaches this refusal has a margin the long double certification cannot
      // resolve either (CAREX 2.8 at eps = 1e-9: 5e-19), or failed another of its checks.
      return fail(RiccatiStatus::kIllConditioned,
                  "numerically undecidable at double precision (no property of the problem is "
                  "confirmed in long double): " + diagnosis.undecidable + "; " +
                  (schur_error.empty() ? std::string("the Schur solution is not stabilizing")
                                       : schur_error) +
                  (extended.schur_error.empty()
                       ? std::string("; the long double Schur retry did not pass the checks")
                       : "; in long double: " + extended.schur_error +
                             " (a stabilizing solution whose closed-loop stability margin is "
                             "below the double precision threshold)") +
                  "; certified long double solve: " + certified_why);
    }
    if (on_boundary && o.allow_indefinite_q) {
      // With an indefinite Q, boundary eigenvalues are possible for a stabilizable and
      // detectable problem: a property of the problem.
      return fail(RiccatiStatus::kNoStabilizingSolution,
                  schur_error + ": no stabilizing solution (every mode on or outside the " +
                      BoundaryName(p.discrete) + " is controllable and observable; with an "
                      "indefinite Q the eigenvalues can lie on the " + BoundaryName(p.discrete) +
                      ")");
    }
    if (on_boundary) {
      // Q >= 0, (A, B) stabilizable and (Q, A) detectable imply no eigenvalue on the boundary
      // (e.g. Lancaster & Rodman 1995, Thm. 8.3.2): seeing one within tolerance is numerical.
      // A stabilizing solution therefore exists; with resolve_near_axis it is computed with the
      // boundary threshold at the rounding level only and returned if it passes every check
      // (residual, stable loop, X >= 0, gain error estimate), which is what guards accuracy.
      if (CoreResult retry; NearAxisRetry(p, o, precision, &retry)) return retry;
      if (CoreResult retry; ExtendedSchurRetry(p, o, precision, &retry)) return retry;
      std::string certified_why;
      if (CoreResult certified; precision == SchurPrecision::kDouble &&
                                CertifiedExtendedSolve(p, o, &certified, &certified_why)) {
        return certified;
      }
      return fail(RiccatiStatus::kIllConditioned,
                  "numerical failure (ill-conditioned): " + schur_error +
                      ", yet every mode on or outside the " + BoundaryName(p.discrete) +
                      " passes the PBH stabilizability and detectability tests, so a stabilizing "
                      "solution exists but is too close to the boundary to be resolved in double "
                      "precision (lower RiccatiOptions::imaginary_axis_tolerance to try); "
                      "certified long double solve: " + certified_why);
    }
    std::string why = !schur_error.empty() ? schur_error : std::string();
    if (why.empty()) {
      for (Eigen::Index i = 0; i < best.poles.size(); ++i) {
        if (!PoleIsStable(best.poles(i), p.discrete, o.imaginary_axis_tolerance)) {
          why = "closed-loop pole " + Num(best.poles(i)) + " of A - BK from the Schur solution "
                "is not " + (p.discrete ? "inside the unit circle" : "in the open left half-plane");
          break;
        }
      }
    }
    if (CoreResult retry; ExtendedSchurRetry(p, o, precision, &retry)) return retry;
    return fail(RiccatiStatus::kIllConditioned,
                "numerical failure (inaccurate invariant subspace): " + why +
                    "; the problem passes the stabilizability and detectability (PBH) tests, so "
                    "a stabilizing solution should exist but the Schur method could not resolve "
                    "it");
  }


  // ---- Assessment: condition and forward error estimates from the final closed loop ----
  Assessment assessment = Assess(p, d, best);
  // ---- Extended-precision refinement: when the double result would be refused, and when it
  // would be accepted but its gain error estimate is above extended_refinement_gain_error. The
  // second trigger exists because acceptance alone made the returned accuracy depend on the
  // compiler: DAREX 2.1 at 1e12 (condition 7.5e8) came out of the double stage with a K error of
  // 8.0e-7 under clang -O1 (estimate 8.0e-7, accepted: below 1e-6) but above 1e-6 under GCC -O3
  // (refused, hence refined to 1e-11). Now both builds refine it. ----
  const bool would_refuse = best.parts.relative > o.relative_residual_tolerance ||
                            !(assessment.gain_error <= o.max_forward_error_estimate);
  if (o.extended_precision_refinement && o.max_refinement_steps > 0 &&
      (would_refuse || !(assessment.gain_error <= o.extended_refinement_gain_error))) {
    Iterate extended = best;
    if (ExtendedRefine(p, o, d, extended)) {
      Assessment extended_assessment = Assess(p, d, extended);
      // The extended iterate is rounded to double on return: add that rounding (one ulp).
      extended_assessment.forward_error += kEps;
      extended_assessment.gain_error += kEps;
      extended_assessment.gain_error_norm += kEps;
      if (extended.parts.relative <= o.relative_residual_tolerance &&
          extended_assessment.gain_error <= o.max_forward_error_estimate &&
          (would_refuse || extended_assessment.gain_error < assessment.gain_error)) {
        best = std::move(extended);
        assessment = extended_assessment;
        method += "-extended";
      }
    }
  }
  const double condition = assessment.condition;
  const double forward_error = assessment.forward_error;
  const double gain_error = assessment.gain_error;
  const double theta = assessment.theta;

  out.solution = SolutionFrom(best, assessment, method);

  if (!o.allow_indefinite_q) {
    if (const PsdCheck psd = CheckPositiveSemidefinite(best.X); !psd.ok) {
      return fail(RiccatiStatus::kIllConditioned,
                  "numerical failure: X is not positive semidefinite (minimum eigenvalue " +
                      Num(psd.min_eigenvalue) + " below -" + Num(kPsdTolerance) +
                      " x ||X|| = " + Num(psd.max_abs_eigenvalue) +
                      "), impossible for the stabilizing solution of an LQ problem");
    }
  }
  if (best.parts.relative > o.relative_residual_tolerance) {
    return fail(RiccatiStatus::kNotConverged,
                "relative residual " + Num(best.parts.relative) + " above tolerance " +
                    Num(o.relative_residual_tolerance) + " after " + std::to_string(best.steps) +
                    (p.discrete ? " Hewer (discrete Newton) steps" : " Newton-Kleinman steps") +
                    " (condition estimate " + Num(condition) + ")");
  }
  if (!(gain_error <= o.max_forward_error_estimate)) {
    return fail(RiccatiStatus::kIllConditioned,
                "numerical failure: ill-conditioned equation, estimated relative error of K " +
                    Num(gain_error) + " above " + Num(o.max_forward_error_estimate) +
                    " (of X: " + Num(forward_error) + ")" +
                    " (condition estimate " + Num(condition) + ", 1/sep = " + Num(theta) + ")");
  }
  out.status = RiccatiStatus::kSuccess;
  return out;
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
    case RiccatiStatus::kIllConditioned:
      return "ill-conditioned (numerical failure)";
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
  if (!(pbh_tolerance > 0.0 && pbh_tolerance < 1.0)) {
    return fail("RiccatiOptions::pbh_tolerance = " + Num(pbh_tolerance) +
                ": expected a value in (0, 1)");
  }
  if (!(extended_refinement_gain_error > 0.0 && extended_refinement_gain_error <= 1.0)) {
    return fail("RiccatiOptions::extended_refinement_gain_error = " +
                Num(extended_refinement_gain_error) + ": expected a value in (0, 1]");
  }
  if (!(max_forward_error_estimate > 0.0 && max_forward_error_estimate <= 1.0)) {
    return fail("RiccatiOptions::max_forward_error_estimate = " +
                Num(max_forward_error_estimate) + ": expected a value in (0, 1]");
  }
  if (error != nullptr) error->clear();
  return true;
}

namespace {

// The pieces the two solver classes share (they differ only in the equation they name).
enum class Equation { kContinuous, kDiscrete };

const char* SolverName(Equation equation) {
  return equation == Equation::kContinuous ? "ContinuousRiccatiSolver" : "DiscreteRiccatiSolver";
}

void RequireValidOptions(const RiccatiOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
}

CoreResult SolveEquation(Equation equation, const Eigen::Ref<const Eigen::MatrixXd>& A,
                         const Eigen::Ref<const Eigen::MatrixXd>& B,
                         const Eigen::Ref<const Eigen::MatrixXd>& Q,
                         const Eigen::Ref<const Eigen::MatrixXd>& R,
                         const Eigen::Ref<const Eigen::MatrixXd>& N,
                         const RiccatiOptions& options) {
  Problem p;
  p.discrete = equation == Equation::kDiscrete;
  std::string error = Prepare(A, B, Q, R, N, options.allow_indefinite_q, p);
  if (!error.empty()) {
    CoreResult invalid;
    invalid.status = RiccatiStatus::kInvalidInput;
    invalid.message = std::move(error);
    return invalid;
  }
  return SolveCore(p, options, SchurPrecision::kDouble);
}

void RequireSuccess(Equation equation, RiccatiStatus status, const std::string& message) {
  Require(status == RiccatiStatus::kSuccess,
          std::string(SolverName(equation)) + "::solution() called with status '" +
              ToString(status) + "': " + message);
}

// Drake-style convenience functions: the solution or a std::runtime_error with the message.
template <typename Solver>
RiccatiSolution SolveOrThrow(const char* function, const Eigen::Ref<const Eigen::MatrixXd>& A,
                             const Eigen::Ref<const Eigen::MatrixXd>& B,
                             const Eigen::Ref<const Eigen::MatrixXd>& Q,
                             const Eigen::Ref<const Eigen::MatrixXd>& R,
                             const Eigen::Ref<const Eigen::MatrixXd>& N,
                             const RiccatiOptions& options) {
  Solver solver(options);
  solver.compute(A, B, Q, R, N);
  if (solver.info() != RiccatiStatus::kSuccess) {
    throw std::runtime_error(std::string(function) + ": " + ToString(solver.info()) + ": " +
                             solver.message());
  }
  return solver.solution();
}

}  // namespace

ContinuousRiccatiSolver::ContinuousRiccatiSolver(const RiccatiOptions& options)
    : options_(options) {
  RequireValidOptions(options_);
}

const RiccatiSolution& ContinuousRiccatiSolver::solution() const {
  RequireSuccess(Equation::kContinuous, status_, message_);
  return solution_;
}

ContinuousRiccatiSolver& ContinuousRiccatiSolver::compute(
    const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
    const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
    const Eigen::Ref<const Eigen::MatrixXd>& N) {
  CoreResult result = SolveEquation(Equation::kContinuous, A, B, Q, R, N, options_);
  status_ = result.status;
  message_ = std::move(result.message);
  solution_ = std::move(result.solution);
  return *this;
}

RiccatiSolution SolveContinuousRiccati(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& B,
                                       const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                       const Eigen::Ref<const Eigen::MatrixXd>& R,
                                       const Eigen::Ref<const Eigen::MatrixXd>& N,
                                       const RiccatiOptions& options) {
  return SolveOrThrow<ContinuousRiccatiSolver>("SolveContinuousRiccati", A, B, Q, R, N, options);
}

DiscreteRiccatiSolver::DiscreteRiccatiSolver(const RiccatiOptions& options) : options_(options) {
  RequireValidOptions(options_);
}

const RiccatiSolution& DiscreteRiccatiSolver::solution() const {
  RequireSuccess(Equation::kDiscrete, status_, message_);
  return solution_;
}

DiscreteRiccatiSolver& DiscreteRiccatiSolver::compute(
    const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
    const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
    const Eigen::Ref<const Eigen::MatrixXd>& N) {
  CoreResult result = SolveEquation(Equation::kDiscrete, A, B, Q, R, N, options_);
  status_ = result.status;
  message_ = std::move(result.message);
  solution_ = std::move(result.solution);
  return *this;
}

RiccatiSolution SolveDiscreteRiccati(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                     const Eigen::Ref<const Eigen::MatrixXd>& B,
                                     const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                     const Eigen::Ref<const Eigen::MatrixXd>& R,
                                     const Eigen::Ref<const Eigen::MatrixXd>& N,
                                     const RiccatiOptions& options) {
  return SolveOrThrow<DiscreteRiccatiSolver>("SolveDiscreteRiccati", A, B, Q, R, N, options);
}

}  // namespace frlq
