#include "linear/real_eigenvalues.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/input_error.h"

namespace frlq {
namespace {

constexpr double kUlp = std::numeric_limits<double>::epsilon();
constexpr double kSafeMin = std::numeric_limits<double>::min();

// Householder reflector I - tau [1; v][1; v]' that maps [alpha; x] to [beta; 0] (beta =
// -sign(alpha) ||[alpha; x]||); x is overwritten by v. tau = 0 (identity) when x = 0.
// Written for the n <= 3 vectors of the QR sweep and the columns of the reduction.
double MakeReflector(double& alpha, double* x, int count) {
  double largest = std::abs(alpha);
  for (int i = 0; i < count; ++i) largest = std::max(largest, std::abs(x[i]));
  if (largest == 0.0) return 0.0;
  // 2-norms by sums of squares, scaled only when squares could overflow or underflow (hypot
  // per entry was measurably slower in the QR sweep).
  const bool scaled = !(largest > 1e-140 && largest < 1e140);
  const double unit = scaled ? 1.0 / largest : 1.0;
  double x_squares = 0.0;
  for (int i = 0; i < count; ++i) x_squares += (x[i] * unit) * (x[i] * unit);
  if (x_squares == 0.0) return 0.0;
  const double a = alpha * unit;
  const double norm = std::sqrt(a * a + x_squares) * (scaled ? largest : 1.0);
  const double beta = -std::copysign(norm, alpha);
  const double tau = (beta - alpha) / beta;
  const double scale = 1.0 / (alpha - beta);
  for (int i = 0; i < count; ++i) x[i] *= scale;
  alpha = beta;
  return tau;
}

// MakeReflector for the 1- or 2-entry vectors of the QR sweep, inline: the plain formula when
// no square can overflow or underflow (entries of the working matrix within 1e+-140), else the
// scaled general one.
inline double SweepReflector(double& alpha, double* x, int count) {
  const double x0 = x[0], x1 = count > 1 ? x[1] : 0.0;
  const double largest = std::max({std::abs(alpha), std::abs(x0), std::abs(x1)});
  if (!(largest > 1e-140 && largest < 1e140)) return MakeReflector(alpha, x, count);
  const double x_squares = x0 * x0 + x1 * x1;
  if (x_squares == 0.0) return 0.0;
  const double beta = -std::copysign(std::sqrt(alpha * alpha + x_squares), alpha);
  const double tau = (beta - alpha) / beta;
  const double scale = 1.0 / (alpha - beta);
  x[0] = x0 * scale;
  if (count > 1) x[1] = x1 * scale;
  alpha = beta;
  return tau;
}

// Eigenvalues of [a b; c d] without cancellation in the real case: with p = (a - d)/2 the
// eigenvalues are d + p +- sqrt(p^2 + bc); the one of larger modulus offset is d + z,
// z = p + sign(p) sqrt(p^2 + bc), the other d - bc/z. p^2 + bc is formed scaled (as in
// LAPACK's DLANV2) so that it neither overflows nor underflows needlessly.
void TwoByTwoEigenvalues(double a, double b, double c, double d, std::complex<double>& first,
                         std::complex<double>& second) {
  if (c == 0.0 || b == 0.0) {
    first = a;
    second = d;
    return;
  }
  const double p = 0.5 * (a - d);
  const double bc_max = std::max(std::abs(b), std::abs(c));
  const double bc_min = std::min(std::abs(b), std::abs(c)) * std::copysign(1.0, b) *
                        std::copysign(1.0, c);
  const double scale = std::max(std::abs(p), bc_max);
  const double z = (p / scale) * p + (bc_max / scale) * bc_min;  // (p^2 + bc) / scale
  if (z >= 0.0) {
    const double root = std::sqrt(scale) * std::sqrt(z);
    const double offset = p + std::copysign(root, p);
    first = d + offset;
    second = offset == 0.0 ? std::complex<double>(d) : d - (bc_max / offset) * bc_min;
    return;
  }
  const double imaginary = std::sqrt(scale) * std::sqrt(-z);
  first = std::complex<double>(d + p, imaginary);
  second = std::complex<double>(d + p, -imaginary);
}

}  // namespace

Eigen::ComputationInfo RealEigenvalueSolver::compute(
    const Eigen::Ref<const Eigen::MatrixXd>& M,
    const Eigen::Ref<const Eigen::VectorXcd>& shift_hints) {
  hints_.clear();  // capacity kept: no allocation when the count repeats
  for (Eigen::Index k = 0; k < shift_hints.size(); ++k) {
    const std::complex<double> h = shift_hints[k];
    if (std::isfinite(h.real()) && std::isfinite(h.imag())) {
      hints_.emplace_back(h.real(), std::abs(h.imag()));
    }
  }
  return Solve(M);
}

Eigen::ComputationInfo RealEigenvalueSolver::compute(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  hints_.clear();
  return Solve(M);
}

Eigen::ComputationInfo RealEigenvalueSolver::Solve(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  if (M.rows() != M.cols()) {
    throw ContractError("RealEigenvalueSolver::compute: the matrix is " +
                        std::to_string(M.rows()) + "x" + std::to_string(M.cols()) +
                        ", expected square");
  }
  H_ = M;  // no allocation when the size repeats
  eigenvalues_.resize(M.rows());
  if (!H_.allFinite()) {
    info_ = Eigen::NumericalIssue;
    return info_;
  }
  ReduceToHessenberg();
  info_ = HessenbergQr() ? Eigen::Success : Eigen::NoConvergence;
  return info_;
}

// Column j: the reflector acts on rows j+1 .. last, last the column's last nonzero row, and is
// skipped when rows j+2 .. n-1 are already zero. Left: rows j+1..last, columns j..n-1; right:
// columns j+1..last, all rows.
void RealEigenvalueSolver::ReduceToHessenberg() {
  const Eigen::Index n = H_.rows();
  reflector_.resize(n);
  double* x = reflector_.data();
  for (Eigen::Index j = 0; j + 2 < n; ++j) {
    Eigen::Index last = n - 1;
    while (last > j + 1 && H_(last, j) == 0.0) --last;
    if (last == j + 1) continue;
    const Eigen::Index length = last - j;  // rows j+1 .. last
    double alpha = H_(j + 1, j);
    for (Eigen::Index i = 1; i < length; ++i) x[i - 1] = H_(j + 1 + i, j);
    const double tau = MakeReflector(alpha, x, static_cast<int>(length - 1));
    if (tau == 0.0) continue;
    H_(j + 1, j) = alpha;
    for (Eigen::Index i = j + 2; i <= last; ++i) H_(i, j) = 0.0;
    // Left: H(j+1..last, k) -= tau w (w' H(j+1..last, k)), w = [1; x], columns k > j.
    for (Eigen::Index k = j + 1; k < n; ++k) {
      double sum = H_(j + 1, k);
      for (Eigen::Index i = 1; i < length; ++i) sum += x[i - 1] * H_(j + 1 + i, k);
      sum *= tau;
      H_(j + 1, k) -= sum;
      for (Eigen::Index i = 1; i < length; ++i) H_(j + 1 + i, k) -= sum * x[i - 1];
    }
    // Right: H(r, j+1..last) -= tau (H(r, j+1..last) w) w', all rows.
    for (Eigen::Index r = 0; r < n; ++r) {
      double sum = H_(r, j + 1);
      for (Eigen::Index i = 1; i < length; ++i) sum += H_(r, j + 1 + i) * x[i - 1];
      sum *= tau;
      H_(r, j + 1) -= sum;
      for (Eigen::Index i = 1; i < length; ++i) H_(r, j + 1 + i) -= sum * x[i - 1];
    }
  }
  for (Eigen::Index j = 0; j + 2 < n; ++j) {
    for (Eigen::Index i = j + 2; i < n; ++i) H_(i, j) = 0.0;
  }
}

// Francis double-shift QR on the active window [l, i] of the Hessenberg matrix; i moves up as
// eigenvalues (1x1) or pairs (2x2) deflate at the bottom.
bool RealEigenvalueSolver::HessenbergQr() {
  Eigen::MatrixXd& H = H_;
  const Eigen::Index n = H.rows();
  iterations_ = 0;
  if (n == 0) return true;
  const double small = kSafeMin * (static_cast<double>(n) / kUlp);
  const int max_iterations = 30 * static_cast<int>(std::max<Eigen::Index>(10, n));
  constexpr double kExceptional1 = 0.75, kExceptional2 = -0.4375;
  constexpr int kExceptionalPeriod = 6;
  int since_deflation = 0;
  Eigen::Index i = n - 1;
  while (i >= 0) {
    Eigen::Index l = 0;
    bool split = false;
    for (int iteration = 0; iteration <= max_iterations; ++iteration) {
      // A negligible subdiagonal entry H(k, k-1), searched from the bottom.
      Eigen::Index z = i;  // candidate split row
      for (; z > l; --z) {
        const double sub = std::abs(H(z, z - 1));
        if (sub <= small) break;
        double test = std::abs(H(z - 1, z - 1)) + std::abs(H(z, z));
        if (test == 0.0) {
          if (z - 2 >= 0) test += std::abs(H(z - 1, z - 2));
          if (z + 1 < n) test += std::abs(H(z + 1, z));
        }
        if (sub <= kUlp * test) {  // Ahues & Tisseur's conservative criterion
          const double super = std::abs(H(z - 1, z));
          const double ab = std::max(sub, super), ba = std::min(sub, super);
          const double diff = std::abs(H(z - 1, z - 1) - H(z, z));
          const double aa = std::max(std::abs(H(z, z)), diff);
          const double bb = std::min(std::abs(H(z, z)), diff);
          const double s = aa + ab;
          if (ba * (ab / s) <= std::max(small, kUlp * (bb * (aa / s)))) break;
        }
      }
      l = z;
      if (l > 0) H(l, l - 1) = 0.0;
      if (l >= i - 1) {
        split = true;
        break;
      }
      ++since_deflation;
      ++iterations_;

      // Shifts: the eigenvalues of the trailing 2x2 block (Francis), or exceptional ones.
      double h11, h12, h21, h22;
      if (since_deflation % (2 * kExceptionalPeriod) == 0) {
        const double s = std::abs(H(i, i - 1)) + std::abs(H(i - 1, i - 2));
        h11 = kExceptional1 * s + H(i, i);
        h12 = kExceptional2 * s;
        h21 = s;
        h22 = h11;
      } else if (since_deflation % kExceptionalPeriod == 0) {
        const double s = std::abs(H(l + 1, l)) + std::abs(H(l + 2, l + 1));
        h11 = kExceptional1 * s + H(l, l);
        h12 = kExceptional2 * s;
        h21 = s;
        h22 = h11;
      } else {
        h11 = H(i - 1, i - 1);
        h21 = H(i, i - 1);
        h12 = H(i - 1, i);
        h22 = H(i, i);
      }
      double re1 = 0.0, im1 = 0.0, re2 = 0.0, im2 = 0.0;
      {
        const double s = std::abs(h11) + std::abs(h12) + std::abs(h21) + std::abs(h22);
        if (s != 0.0) {
          h11 /= s;
          h21 /= s;
          h12 /= s;
          h22 /= s;
          const double trace = 0.5 * (h11 + h22);
          const double det = (h11 - trace) * (h22 - trace) - h12 * h21;
          const double root = std::sqrt(std::abs(det));
          if (det >= 0.0) {  // complex conjugate shifts
            re1 = re2 = trace * s;
            im1 = root * s;
            im2 = -im1;
          } else {  // real shifts: use the one closer to h22 twice
            const double r1 = trace + root, r2 = trace - root;
            re1 = re2 = (std::abs(r1 - h22) <= std::abs(r2 - h22) ? r1 : r2) * s;
          }
        }
      }

      // First sweep on a new window: the unused hint nearest to the shift just computed.
      if (since_deflation == 1 && !hints_.empty()) {
        const std::complex<double> shift(re1, std::abs(im1));
        std::size_t pick = 0;
        for (std::size_t q = 1; q < hints_.size(); ++q) {
          if (std::abs(hints_[q] - shift) < std::abs(hints_[pick] - shift)) pick = q;
        }
        re1 = re2 = hints_[pick].real();
        im1 = hints_[pick].imag();
        im2 = -im1;
        hints_.erase(hints_.begin() + static_cast<std::ptrdiff_t>(pick));
      }

      // Start row m of the sweep: two consecutive small subdiagonal entries let it begin
      // below l (the first column of the shifted product is then negligible above m).
      double v[3];
      Eigen::Index m = i - 2;
      for (; m >= l; --m) {
        const double s0 = std::abs(H(m, m) - re2) + std::abs(im2) + std::abs(H(m + 1, m));
        const double h21s = H(m + 1, m) / s0;
        v[0] = h21s * H(m, m + 1) + (H(m, m) - re1) * ((H(m, m) - re2) / s0) - im1 * (im2 / s0);
        v[1] = h21s * (H(m, m) + H(m + 1, m + 1) - re1 - re2);
        v[2] = h21s * H(m + 2, m + 1);
        const double s = std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]);
        v[0] /= s;
        v[1] /= s;
        v[2] /= s;
        if (m == l) break;
        if (std::abs(H(m, m - 1)) * (std::abs(v[1]) + std::abs(v[2])) <=
            kUlp * std::abs(v[0]) *
                (std::abs(H(m - 1, m - 1)) + std::abs(H(m, m)) + std::abs(H(m + 1, m + 1)))) {
          break;
        }
      }

      // Bulge chase over the active window only (rows/columns l..i).
      for (Eigen::Index k = m; k <= i - 1; ++k) {
        const int order = static_cast<int>(std::min<Eigen::Index>(3, i - k + 1));
        if (k > m) {
          for (int r = 0; r < order; ++r) v[r] = H(k + r, k - 1);
        }
        double alpha = v[0];
        const double tau = SweepReflector(alpha, v + 1, order - 1);
        v[0] = alpha;
        if (k > m) {
          H(k, k - 1) = alpha;
          H(k + 1, k - 1) = 0.0;
          if (k < i - 1) H(k + 2, k - 1) = 0.0;
        } else if (m > l) {
          H(k, k - 1) *= (1.0 - tau);
        }
        if (tau == 0.0) continue;
        const double v2 = v[1], t2 = tau * v2;
        // Raw column pointers (column-major, leading dimension n): the left update walks rows
        // k..k+2 across the window's columns, the right one runs down three contiguous columns,
        // which the compiler vectorizes once it knows they do not alias.
        double* const h = H.data();
        double* __restrict c0 = h + k * n;
        double* __restrict c1 = c0 + n;
        if (order == 3) {
          const double v3 = v[2], t3 = tau * v3;
          for (Eigen::Index j = k; j <= i; ++j) {
            double* col = h + j * n + k;
            const double sum = col[0] + v2 * col[1] + v3 * col[2];
            col[0] -= sum * tau;
            col[1] -= sum * t2;
            col[2] -= sum * t3;
          }
          double* __restrict c2 = c1 + n;
          const Eigen::Index row_end = std::min(k + 3, i);
          for (Eigen::Index j = l; j <= row_end; ++j) {
            const double sum = c0[j] + v2 * c1[j] + v3 * c2[j];
            c0[j] -= sum * tau;
            c1[j] -= sum * t2;
            c2[j] -= sum * t3;
          }
        } else {
          for (Eigen::Index j = k; j <= i; ++j) {
            double* col = h + j * n + k;
            const double sum = col[0] + v2 * col[1];
            col[0] -= sum * tau;
            col[1] -= sum * t2;
          }
          for (Eigen::Index j = l; j <= i; ++j) {
            const double sum = c0[j] + v2 * c1[j];
            c0[j] -= sum * tau;
            c1[j] -= sum * t2;
          }
        }
      }
    }
    if (!split) return false;
    if (l == i) {
      eigenvalues_[i] = H(i, i);
    } else {
      TwoByTwoEigenvalues(H(i - 1, i - 1), H(i - 1, i), H(i, i - 1), H(i, i), eigenvalues_[i - 1],
                          eigenvalues_[i]);
      if (eigenvalues_[i - 1].imag() < 0.0) std::swap(eigenvalues_[i - 1], eigenvalues_[i]);
    }
    // The hint of what just deflated (a real eigenvalue, or the pair once) is spent.
    for (Eigen::Index e = i; e >= l && !hints_.empty(); --e) {
      const std::complex<double> mu(eigenvalues_[e].real(), std::abs(eigenvalues_[e].imag()));
      std::size_t best = hints_.size();
      double distance = 0.05 * std::abs(mu);
      for (std::size_t q = 0; q < hints_.size(); ++q) {
        const double d = std::abs(hints_[q] - mu);
        if (d <= distance) {
          distance = d;
          best = q;
        }
      }
      if (best < hints_.size()) hints_.erase(hints_.begin() + static_cast<std::ptrdiff_t>(best));
      if (eigenvalues_[e].imag() != 0.0) break;  // a complex pair: one hint
    }
    since_deflation = 0;
    i = l - 1;
  }
  return true;
}

}  // namespace frlq
