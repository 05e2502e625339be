#include "linear/discretization.h"

#include <array>
#include <cmath>
#include <numbers>

#include "core/input_error.h"
#include "linear/balancing.h"

namespace frlq {
namespace {

// Pade coefficients b_0..b_m of the diagonal [m/m] approximant of e^x (Higham 2005, eq. (2.4)
// and Table 2.3's source code; identical to those in scipy.linalg.expm).
constexpr std::array<double, 4> kPade3 = {120.0, 60.0, 12.0, 1.0};
constexpr std::array<double, 6> kPade5 = {30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0};
constexpr std::array<double, 8> kPade7 = {17297280.0, 8648640.0, 1995840.0, 277200.0,
                                          25200.0,    1512.0,    56.0,      1.0};
constexpr std::array<double, 10> kPade9 = {17643225600.0, 8821612800.0, 2075673600.0, 302702400.0,
                                           30270240.0,    2162160.0,    110880.0,     3960.0,
                                           90.0,          1.0};
constexpr std::array<double, 14> kPade13 = {64764752532480000.0,
                                            32382376266240000.0,
                                            7771770303897600.0,
                                            1187353796428800.0,
                                            129060195264000.0,
                                            10559470521600.0,
                                            670442572800.0,
                                            33522128640.0,
                                            1323241920.0,
                                            40840800.0,
                                            960960.0,
                                            16380.0,
                                            182.0,
                                            1.0};

// theta_m: the largest 1-norm for which the [m/m] Pade approximant has backward error below the
// unit roundoff 2^-53 (Higham 2005, Table 2.3).
constexpr double kTheta3 = 1.495585217958292e-2;
constexpr double kTheta5 = 2.539398330063230e-1;
constexpr double kTheta7 = 9.504178996162932e-1;
constexpr double kTheta9 = 2.097847961257068e0;
constexpr double kTheta13 = 5.371920351148152e0;

// The Pade kernels are templated on the matrix type: Eigen::MatrixXd, or a fixed-size square
// matrix into which a smaller one is zero-padded (see MatrixExponential).

// A B: for fixed sizes the coefficient-based unrolled kernel (operator* would take the general
// GEMM path with its blocking setup, which for 16 x 16 costs about as much as the arithmetic).
template <typename Left, typename Right>
auto Multiply(const Left& A, const Right& B) {
  using Result = typename Left::PlainObject;
  if constexpr (Result::RowsAtCompileTime != Eigen::Dynamic) {
    return Result(A.lazyProduct(B));
  } else {
    return Result(A * B);
  }
}

// (V - U)^{-1} (V + U). Dynamic sizes: Eigen's LU solve. Fixed sizes: Gaussian elimination with
// partial pivoting (the same pivot choice as Eigen's PartialPivLU: the largest magnitude in the
// column) on row-major copies, each elimination and substitution step one whole-row update of
// both the matrix and the right-hand sides. At 16 x 16 this measured 0.56 us against 1.7-2.0 us
// for PartialPivLU + solve, whose general triangular-solve kernel spends more on setup than on
// arithmetic at this size (and whose unblocked LU alone took 0.68 us). Rounding differs from
// Eigen's only in operation order; MatrixExponentialTest.FixedSizeKernelAgreesWithTheDynamicOne
// holds the two to 1e-13 on 60 draws. (An earlier column-update version, 643b562, did twice the
// necessary work and measured no faster.)
template <typename Matrix>
Matrix SolvePade(const Matrix& P, const Matrix& Q) {
  if constexpr (Matrix::RowsAtCompileTime == Eigen::Dynamic) {
    return P.partialPivLu().solve(Q);
  } else {
    constexpr int n = Matrix::RowsAtCompileTime;
    using RowMajor = Eigen::Matrix<double, n, n, Eigen::RowMajor>;
    RowMajor a = P, x = Q;
    for (int k = 0; k < n; ++k) {
      int pivot = k;
      double largest = std::abs(a(k, k));
      for (int i = k + 1; i < n; ++i) {
        if (std::abs(a(i, k)) > largest) {
          largest = std::abs(a(i, k));
          pivot = i;
        }
      }
      if (pivot != k) {
        a.row(k).swap(a.row(pivot));
        x.row(k).swap(x.row(pivot));
      }
      if (a(k, k) == 0.0) continue;  // exactly singular column: left as Eigen's LU leaves it
      // Whole rows (entries left of k are never read again): fixed-length vector updates.
      for (int i = k + 1; i < n; ++i) {
        const double factor = a(i, k) / a(k, k);
        a.row(i) -= factor * a.row(k);
        x.row(i) -= factor * x.row(k);
      }
    }
    for (int k = n - 1; k >= 0; --k) {
      x.row(k) /= a(k, k);
      for (int i = 0; i < k; ++i) x.row(i) -= a(i, k) * x.row(k);
    }
    return Matrix(x);
  }
}

// r_m(A) = (V - U)^{-1} (V + U), U the odd and V the even part of the numerator polynomial,
// for m in {3, 5, 7, 9}: powers A^2, A^4, ... are formed explicitly.
template <typename Matrix, std::size_t N>
Matrix PadeLowDegree(const Matrix& A, const std::array<double, N>& b) {
  const Eigen::Index n = A.rows();
  const Matrix I = Matrix::Identity(n, n);
  const Matrix A2 = Multiply(A, A);
  Matrix power = I;  // A^(2j)
  Matrix odd = Matrix::Zero(n, n);
  Matrix V = Matrix::Zero(n, n);
  for (std::size_t j = 0; 2 * j + 1 < N; ++j) {
    V += b[2 * j] * power;
    odd += b[2 * j + 1] * power;
    power = Multiply(power, A2);
  }
  const Matrix U = Multiply(A, odd);
  return SolvePade<Matrix>(V - U, V + U);
}

// Degree 13 with Higham's grouping, which needs only six matrix products.
template <typename Matrix>
Matrix Pade13(const Matrix& A) {
  const auto& b = kPade13;
  const Eigen::Index n = A.rows();
  const Matrix I = Matrix::Identity(n, n);
  const Matrix A2 = Multiply(A, A);
  const Matrix A4 = Multiply(A2, A2);
  const Matrix A6 = Multiply(A4, A2);
  const Matrix U = Multiply(A, Matrix(Multiply(A6, Matrix(b[13] * A6 + b[11] * A4 + b[9] * A2)) +
                                      b[7] * A6 + b[5] * A4 + b[3] * A2 + b[1] * I));
  const Matrix V = Multiply(A6, Matrix(b[12] * A6 + b[10] * A4 + b[8] * A2)) + b[6] * A6 +
                   b[4] * A4 + b[2] * A2 + b[0] * I;
  return SolvePade<Matrix>(V - U, V + U);
}

template <typename Matrix>
double OneNorm(const Matrix& M) {
  return M.cwiseAbs().colwise().sum().maxCoeff();
}

// Scaling and squaring (Higham 2005, Algorithm 2.3) on an already balanced matrix.
template <typename Matrix>
Matrix ExpmScalingSquaring(const Matrix& A) {
  const double norm = OneNorm(A);
  if (norm <= kTheta3) return PadeLowDegree(A, kPade3);
  if (norm <= kTheta5) return PadeLowDegree(A, kPade5);
  if (norm <= kTheta7) return PadeLowDegree(A, kPade7);
  if (norm <= kTheta9) return PadeLowDegree(A, kPade9);
  const int s = std::max(0, static_cast<int>(std::ceil(std::log2(norm / kTheta13))));
  Matrix R = Pade13(Matrix(std::ldexp(1.0, -s) * A));
  for (int i = 0; i < s; ++i) {
    const Matrix squared = Multiply(R, R);
    R = squared;
  }
  return R;
}

// Zero padding to the fixed size P is exact: with A = [A11 0; 0 0], every power and Pade
// polynomial keeps the block structure, the padded block of V - U is b_0 I (never a pivot for
// the first n columns, whose padded rows are zero), and the squarings keep it at I; the 1-norm,
// hence the degree and the number of squarings, is that of A11. The fixed-size products avoid
// every heap allocation (the continuous-controller evaluation takes one 15-square exponential
// per design).
template <int P>
Eigen::MatrixXd ExpmPadded(const Eigen::MatrixXd& A) {
  using Fixed = Eigen::Matrix<double, P, P>;
  const Eigen::Index n = A.rows();
  Fixed padded = Fixed::Zero();
  padded.topLeftCorner(n, n) = A;
  const Fixed E = ExpmScalingSquaring(padded);
  return E.topLeftCorner(n, n);
}

Eigen::MatrixXd ExpmDispatch(const Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows();
  if (n <= 4) return ExpmPadded<4>(A);
  if (n <= 8) return ExpmPadded<8>(A);
  if (n <= 16) return ExpmPadded<16>(A);
  return ExpmScalingSquaring(A);
}

void RequireContinuousAndPeriod(const StateSpace& continuous, double sample_time_s,
                                const char* function) {
  std::string error;
  if (!continuous.IsValid(&error)) {
    throw ContractError(std::string(function) + ": invalid system: " + error);
  }
  if (continuous.is_discrete()) {
    throw ContractError(std::string(function) + ": system is already discrete (sample_time_s = " +
                        std::to_string(continuous.sample_time_s) +
                        "); expected a continuous system");
  }
  if (!(std::isfinite(sample_time_s) && sample_time_s > 0.0)) {
    throw ContractError(std::string(function) + ": sample_time_s = " +
                        std::to_string(sample_time_s) + "; expected a finite positive period");
  }
}

}  // namespace

// Balancing: e^A = D e^{A_b} D^{-1} for A = D A_b D^{-1}. The scaling-and-squaring error bound is
// in terms of ||A_b||_1, and the number of squarings grows with log2 of it, so a smaller norm
// means fewer squarings and less rounding error. Balancing does not always reduce the 1-norm
// (Higham 2009 notes cases where it increases it), so the balanced matrix is used only when its
// norm is smaller. D has power-of-2 entries, so the back transformation is exact.
Eigen::MatrixXd MatrixExponential(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  if (!(M.rows() == M.cols())) {
    throw ContractError("MatrixExponential: M must be square, got " + std::to_string(M.rows()) +
                        "x" + std::to_string(M.cols()));
  }
  if (!M.allFinite()) {
    throw ContractError("MatrixExponential: M has non-finite entries");
  }
  if (M.rows() == 0) return Eigen::MatrixXd(0, 0);
  const Eigen::MatrixXd A = M;
  const BalancedMatrix balanced = BalanceMatrix(A);
  if (OneNorm(balanced.balanced) < OneNorm(A)) {
    const Eigen::MatrixXd E = ExpmDispatch(balanced.balanced);
    return balanced.scaling.asDiagonal() * E * balanced.scaling.cwiseInverse().asDiagonal();
  }
  return ExpmDispatch(A);
}

// For piecewise-constant u on [kT, (k+1)T): x((k+1)T) = e^{AT} x(kT) + (int_0^T e^{As} ds) B u.
// Both blocks are read off the exponential of the augmented generator
//   expm([A B; 0 0] T) = [e^{AT}  int_0^T e^{As} ds B; 0 I]   (Van Loan 1978),
// which avoids inverting A (singular for the rigid-body mode of the belt drive).
StateSpace DiscretizeZeroOrderHold(const StateSpace& continuous, double sample_time_s) {
  RequireContinuousAndPeriod(continuous, sample_time_s, "DiscretizeZeroOrderHold");
  const Eigen::Index n = continuous.num_states(), m = continuous.num_inputs();
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = continuous.A * sample_time_s;
  augmented.topRightCorner(n, m) = continuous.B * sample_time_s;
  const Eigen::MatrixXd E = MatrixExponential(augmented);
  StateSpace discrete = continuous;
  discrete.A = E.topLeftCorner(n, n);
  discrete.B = E.topRightCorner(n, m);
  discrete.sample_time_s = sample_time_s;
  return discrete;
}

// Bilinear map s = k (z - 1)/(z + 1) with k = 2/T, or k = w / tan(w T / 2) when prewarped at w
// (so that the discrete response equals the continuous one exactly at w). Writing h = 2/k, the
// state-space form (as in scipy.signal.cont2discrete's "bilinear" with alpha = 1/2) is
//   M = I - (h/2) A,  Ad = M^{-1} (I + (h/2) A),  Bd = h M^{-1} B,
//   Cd = C M^{-1},    Dd = D + (h/2) C M^{-1} B.
// Substituting shows Cd (zI - Ad)^{-1} Bd + Dd = C (sI - A)^{-1} B + D at s = k (z-1)/(z+1).
StateSpace DiscretizeTustin(const StateSpace& continuous, double sample_time_s,
                            double prewarp_rad_s) {
  RequireContinuousAndPeriod(continuous, sample_time_s, "DiscretizeTustin");
  if (!(std::isfinite(prewarp_rad_s) && prewarp_rad_s >= 0.0 &&
        prewarp_rad_s * sample_time_s < std::numbers::pi)) {
    throw ContractError("DiscretizeTustin: prewarp_rad_s = " + std::to_string(prewarp_rad_s) +
                        "; expected 0 (none) or a frequency in (0, pi / sample_time_s)");
  }
  double h = sample_time_s;
  if (prewarp_rad_s > 0.0) {
    h = 2.0 * std::tan(prewarp_rad_s * sample_time_s / 2.0) / prewarp_rad_s;
  }
  const Eigen::Index n = continuous.num_states();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd M = I - (h / 2.0) * continuous.A;
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
  StateSpace discrete = continuous;
  discrete.sample_time_s = sample_time_s;
  if (n == 0) return discrete;
  discrete.A = lu.solve(I + (h / 2.0) * continuous.A);
  const Eigen::MatrixXd MinvB = lu.solve(continuous.B);
  discrete.B = h * MinvB;
  // C M^{-1} = (M^{-T} C^T)^T.
  discrete.C = M.transpose().partialPivLu().solve(continuous.C.transpose()).transpose();
  discrete.D = continuous.D + (h / 2.0) * continuous.C * MinvB;
  if (!(discrete.A.allFinite() && discrete.B.allFinite() && discrete.C.allFinite())) {
    throw ContractError("DiscretizeTustin: I - (h/2) A is singular (A has an eigenvalue at 2/h = " +
                        std::to_string(2.0 / h) + " rad/s)");
  }
  return discrete;
}

}  // namespace frlq
