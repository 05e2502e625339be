#include "linear/block_diagonal_response.h"

#include <cmath>
#include <string>

#include "core/input_error.h"
#include "linear/complex_reciprocal.h"

namespace frlq {
namespace {

// Reconstruction tolerance of V T V^{-1} = A, relative to ||A|| times the condition bound of V
// (each similarity step rounds at the level eps · cond).
constexpr double kReconstructionTolerance = 1e-12;

// X with T11 X - X T22 = R (k1 × k2), by the Kronecker form
//   (I ⊗ T11 - T22' ⊗ I) vec(X) = vec(R);
// the clusters are small (a few states), so the dense solve is cheap and runs once per plant.
// Returns false when the system is singular (a shared eigenvalue).
bool SolveSylvester(const Eigen::MatrixXd& T11, const Eigen::MatrixXd& T22,
                    const Eigen::MatrixXd& R, Eigen::MatrixXd& X) {
  const Eigen::Index k1 = T11.rows(), k2 = T22.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(k1 * k2, k1 * k2);
  for (Eigen::Index j = 0; j < k2; ++j) {
    M.block(j * k1, j * k1, k1, k1) += T11;
    for (Eigen::Index l = 0; l < k2; ++l) {
      M.block(j * k1, l * k1, k1, k1).diagonal().array() -= T22(l, j);
    }
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
  if (!lu.isInvertible()) return false;
  const Eigen::VectorXd x = lu.solve(Eigen::Map<const Eigen::VectorXd>(R.data(), k1 * k2));
  if (!x.allFinite()) return false;
  X = Eigen::Map<const Eigen::MatrixXd>(x.data(), k1, k2);
  return true;
}

// a b without the C99 Annex G recovery of infinities that std::complex's operator* performs
// when the product is NaN (a NaN test and a branch per product, a tenth of the derivative
// evaluation's time). Same formula and rounding as the fast path of operator*; differs only
// where an operand is infinite, i.e. at an exact pole, where the response is non-finite anyway.
inline std::complex<double> Mul(std::complex<double> a, std::complex<double> b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

}  // namespace

BlockDiagonalFrequencyResponse::BlockDiagonalFrequencyResponse(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                               const Eigen::Ref<const Eigen::VectorXd>& b,
                                               const Eigen::Ref<const Eigen::MatrixXd>& C,
                                               double sample_time_s,
                                               const BlockDiagonalResponseOptions& options)
    : sample_time_s_(sample_time_s) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || b.size() != n || C.cols() != n || C.rows() < 1) {
    throw ContractError("BlockDiagonalFrequencyResponse: A " + std::to_string(A.rows()) + "x" +
                        std::to_string(A.cols()) + ", b " + std::to_string(b.size()) + ", C " +
                        std::to_string(C.rows()) + "x" + std::to_string(C.cols()) +
                        "; expected square A and matching b, C (p >= 1)");
  }
  if (!(A.allFinite() && b.allFinite() && C.allFinite() && std::isfinite(sample_time_s) &&
        sample_time_s >= 0.0 && options.max_coupling > 1.0)) {
    throw ContractError(
        "BlockDiagonalFrequencyResponse: non-finite entries, negative sample time or max_coupling <= 1");
  }
  if (n == 0) {
    C_ = C;
    return;
  }
  const Eigen::RealSchur<Eigen::MatrixXd> schur(A);
  Require(schur.info() == Eigen::Success, "BlockDiagonalFrequencyResponse: real Schur form failed");
  Eigen::MatrixXd T = schur.matrixT();
  const Eigen::MatrixXd U = schur.matrixU();
  // Diagonal blocks of the quasi-triangular Schur form.
  std::vector<int> schur_block;
  for (Eigen::Index i = 0; i < n;) {
    const int size = (i + 1 < n && T(i + 1, i) != 0.0) ? 2 : 1;
    schur_block.push_back(size);
    i += size;
  }
  // Greedy decoupling from the top.
  Eigen::MatrixXd V = U, Vinv = U.transpose();
  double bound = 1.0;
  std::vector<int> sizes;
  Eigen::Index start = 0;
  std::size_t next_block = 0;
  Eigen::MatrixXd X;
  while (start < n) {
    Eigen::Index end = start + schur_block[next_block++];
    while (end < n) {
      const Eigen::Index k1 = end - start, k2 = n - end;
      if (SolveSylvester(T.block(start, start, k1, k1), T.block(end, end, k2, k2),
                         -T.block(start, end, k1, k2), X) &&
          X.cwiseAbs().maxCoeff() <= options.max_coupling) {
        T.block(start, end, k1, k2).setZero();
        V.middleCols(end, k2).noalias() += V.middleCols(start, k1) * X;
        Vinv.middleRows(start, k1).noalias() -= X * Vinv.middleRows(end, k2);
        bound *= (1.0 + X.cwiseAbs().maxCoeff() * std::sqrt(double(k1 * k2)));
        bound *= (1.0 + X.cwiseAbs().maxCoeff() * std::sqrt(double(k1 * k2)));
        break;
      }
      end += schur_block[next_block++];
    }
    sizes.push_back(static_cast<int>(end - start));
    start = end;
  }
  const double scale = std::max(1.0, A.norm());
  const double residual = (V * T * Vinv - A).norm();
  if (residual <= kReconstructionTolerance * bound * scale * n) {
    T_ = T;
    b_ = Vinv * b;
    C_ = C * V;
    block_size_ = sizes;
    condition_bound_ = bound;
  } else {
    T_ = schur.matrixT();
    b_ = U.transpose() * b;
    C_ = C * U;
    block_size_ = {static_cast<int>(n)};
    condition_bound_ = 1.0;
  }
  Eigen::Index offset = 0;
  numerator_ = Eigen::MatrixXd::Zero(3 * C_.rows(), n);
  for (int size : block_size_) {
    block_offset_.push_back(static_cast<int>(offset));
    if (size == 2) {
      // c' adj b with adj = [q t12; t21 p]: c0 (q b0 + t12 b1) + c1 (t21 b0 + p b1).
      const Eigen::Index o = offset;
      const double b0 = b_[o], b1 = b_[o + 1], t12 = T_(o, o + 1), t21 = T_(o + 1, o);
      for (Eigen::Index i = 0; i < C_.rows(); ++i) {
        const double c0 = C_(i, o), c1 = C_(i, o + 1);
        numerator_(3 * i, o) = c0 * b0;
        numerator_(3 * i + 1, o) = c1 * b1;
        numerator_(3 * i + 2, o) = c0 * t12 * b1 + c1 * t21 * b0;
      }
    }
    offset += size;
  }
  // Eigenvalues from the Schur blocks of T_ (in order).
  eigenvalues_.resize(n);
  const Eigen::MatrixXd& S = schur.matrixT();
  for (Eigen::Index i = 0; i < n;) {
    if (i + 1 < n && S(i + 1, i) != 0.0) {
      const double a = S(i, i), bb = S(i, i + 1), c = S(i + 1, i), d = S(i + 1, i + 1);
      const double mean = 0.5 * (a + d);
      const std::complex<double> root = std::sqrt(std::complex<double>(0.25 * (a - d) * (a - d) + bb * c));
      eigenvalues_[i] = mean + root;
      eigenvalues_[i + 1] = mean - root;
      i += 2;
    } else {
      eigenvalues_[i] = S(i, i);
      i += 1;
    }
  }
}


std::complex<double> BlockDiagonalFrequencyResponse::Evaluate(double omega_rad_s,
                                                      Eigen::Index output) const {
  const std::complex<double> point =
      sample_time_s_ > 0.0 ? std::polar(1.0, omega_rad_s * sample_time_s_)
                           : std::complex<double>(0.0, omega_rad_s);
  return EvaluateAt(point, output);
}

std::complex<double> BlockDiagonalFrequencyResponse::EvaluateAt(std::complex<double> s,
                                                        Eigen::Index output) const {
  return EvaluatePairAt(s, output, output)[0];
}

std::array<std::complex<double>, 2> BlockDiagonalFrequencyResponse::EvaluatePair(
    double omega_rad_s, Eigen::Index first_output, Eigen::Index second_output) const {
  const std::complex<double> point =
      sample_time_s_ > 0.0 ? std::polar(1.0, omega_rad_s * sample_time_s_)
                           : std::complex<double>(0.0, omega_rad_s);
  return EvaluatePairAt(point, first_output, second_output);
}

std::array<std::complex<double>, 2> BlockDiagonalFrequencyResponse::EvaluatePairAt(
    std::complex<double> s, Eigen::Index first_output, Eigen::Index second_output) const {
  std::complex<double> sum0 = 0.0, sum1 = 0.0;
  const double* c0 = C_.data() + first_output;  // row, column stride C_.rows()
  const double* c1 = C_.data() + second_output;
  const Eigen::Index ld = C_.rows();
  for (std::size_t j = 0; j < block_size_.size(); ++j) {
    const Eigen::Index o = block_offset_[j];
    const int size = block_size_[j];
    if (size == 1) {
      const std::complex<double> x = b_[o] * ComplexReciprocal(s - T_(o, o));
      sum0 += c0[o * ld] * x;
      sum1 += c1[o * ld] * x;
    } else if (size == 2) {
      // c'(sI - T_j)^{-1} b_j = (α q + β p + γ) / det, det = p q - t12 t21: the numerator's
      // real coefficients per output are precomputed.
      const std::complex<double> p = s - T_(o, o), q = s - T_(o + 1, o + 1);
      const std::complex<double> inverse_det =
          ComplexReciprocal(Mul(p, q) - T_(o, o + 1) * T_(o + 1, o));
      const double* n0 = numerator_.data() + o * numerator_.rows() + 3 * first_output;
      const double* n1 = numerator_.data() + o * numerator_.rows() + 3 * second_output;
      sum0 += Mul(n0[0] * q + n0[1] * p + n0[2], inverse_det);
      sum1 += Mul(n1[0] * q + n1[1] * p + n1[2], inverse_det);
    } else {
      const Eigen::MatrixXcd M = s * Eigen::MatrixXcd::Identity(size, size) -
                                 T_.block(o, o, size, size).cast<std::complex<double>>();
      const Eigen::VectorXcd x =
          M.partialPivLu().solve(b_.segment(o, size).cast<std::complex<double>>());
      for (int i = 0; i < size; ++i) {
        sum0 += c0[(o + i) * ld] * x[i];
        sum1 += c1[(o + i) * ld] * x[i];
      }
    }
  }
  return {sum0, sum1};
}

// x = R b, x' = -R x, x'' = -2 R x' with R = (sI - T_j)^{-1} (d/ds R = -R², d²/ds² R = 2R³).
std::array<std::array<std::complex<double>, 3>, 2>
BlockDiagonalFrequencyResponse::EvaluatePairWithDerivativesAt(std::complex<double> s,
                                                              Eigen::Index first_output,
                                                              Eigen::Index second_output) const {
  std::array<std::array<std::complex<double>, 3>, 2> sum{};
  const double* c0 = C_.data() + first_output;  // row, column stride C_.rows()
  const double* c1 = C_.data() + second_output;
  const Eigen::Index ld = C_.rows();
  for (std::size_t j = 0; j < block_size_.size(); ++j) {
    const Eigen::Index o = block_offset_[j];
    const int size = block_size_[j];
    if (size == 1) {
      const std::complex<double> r = ComplexReciprocal(s - T_(o, o));
      const std::complex<double> x = b_[o] * r, x1 = -Mul(x, r), x2 = -2.0 * Mul(x1, r);
      const double a0 = c0[o * ld], a1 = c1[o * ld];
      sum[0][0] += a0 * x;
      sum[0][1] += a0 * x1;
      sum[0][2] += a0 * x2;
      sum[1][0] += a1 * x;
      sum[1][1] += a1 * x1;
      sum[1][2] += a1 * x2;
    } else if (size == 2) {
      // f = N/D with N = α q + β p + γ (N' = α + β, N'' = 0) and D = p q - t12 t21 (D' = p + q,
      // D'' = 2): from f D = N, f' = (N' - f D')/D and f'' = -2 (f' D' + f)/D. One reciprocal
      // and five complex products per output instead of the adjugate applied three times.
      const std::complex<double> p = s - T_(o, o), q = s - T_(o + 1, o + 1);
      const std::complex<double> r = ComplexReciprocal(Mul(p, q) - T_(o, o + 1) * T_(o + 1, o));
      const std::complex<double> d1 = p + q;
      const double* n0 = numerator_.data() + o * numerator_.rows() + 3 * first_output;
      const double* n1 = numerator_.data() + o * numerator_.rows() + 3 * second_output;
      for (int k = 0; k < 2; ++k) {
        const double* nk = k == 0 ? n0 : n1;
        const std::complex<double> f = Mul(nk[0] * q + nk[1] * p + nk[2], r);
        const std::complex<double> f1 = Mul((nk[0] + nk[1]) - Mul(f, d1), r);
        const std::complex<double> f2 = -2.0 * Mul(Mul(f1, d1) + f, r);
        sum[k][0] += f;
        sum[k][1] += f1;
        sum[k][2] += f2;
      }
    } else {
      const Eigen::MatrixXcd M = s * Eigen::MatrixXcd::Identity(size, size) -
                                 T_.block(o, o, size, size).cast<std::complex<double>>();
      const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
      const Eigen::VectorXcd x = lu.solve(b_.segment(o, size).cast<std::complex<double>>());
      const Eigen::VectorXcd x1 = -lu.solve(x);
      const Eigen::VectorXcd x2 = -2.0 * lu.solve(x1);
      for (int i = 0; i < size; ++i) {
        const double a0 = c0[(o + i) * ld], a1 = c1[(o + i) * ld];
        sum[0][0] += a0 * x[i];
        sum[0][1] += a0 * x1[i];
        sum[0][2] += a0 * x2[i];
        sum[1][0] += a1 * x[i];
        sum[1][1] += a1 * x1[i];
        sum[1][2] += a1 * x2[i];
      }
    }
  }
  return sum;
}

}  // namespace frlq
