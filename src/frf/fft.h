// Real-to-complex FFTs through FFTW3 (internal to frlq::frf; not installed).
//
// RealFft(n) plans one forward transform of length n (FFTW_ESTIMATE: planning costs microseconds
// and gives the same numbers on every run, unlike FFTW_MEASURE). Transform() returns the n/2 + 1
// non-negative-frequency bins X_k = sum_t x_t exp(-2 pi i k t / n), unnormalised, the convention
// of numpy.fft.rfft. Planning is serialised by a process-wide mutex (FFTW's planner is not
// thread-safe); executing a plan is. Throws ContractError for n < 2 or a wrong input length.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <memory>

namespace frlq::frf {

class RealFft {
 public:
  explicit RealFft(int n);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;

  int size() const { return n_; }
  int num_bins() const { return n_ / 2 + 1; }
  /// Forward transform of x (length size()) into `out` (resized to num_bins()).
  void Transform(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXcd& out);

 private:
  int n_;
  double* in_ = nullptr;
  void* out_ = nullptr;  // fftw_complex*
  void* plan_ = nullptr;  // fftw_plan
};

/// The inverse of RealFft: from n/2 + 1 bins to n real samples, x_t = (1/n) sum_k X_k
/// exp(2 pi i k t / n) over the full Hermitian spectrum (numpy.fft.irfft's convention).
class InverseRealFft {
 public:
  explicit InverseRealFft(int n);
  ~InverseRealFft();
  InverseRealFft(const InverseRealFft&) = delete;
  InverseRealFft& operator=(const InverseRealFft&) = delete;

  int size() const { return n_; }
  /// `bins` has n/2 + 1 entries; `out` is resized to n.
  void Transform(const Eigen::Ref<const Eigen::VectorXcd>& bins, Eigen::VectorXd& out);

 private:
  int n_;
  double* out_ = nullptr;
  void* in_ = nullptr;    // fftw_complex*
  void* plan_ = nullptr;  // fftw_plan
};

}  // namespace frlq::frf
