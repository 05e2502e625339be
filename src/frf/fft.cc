#include "frf/fft.h"

#include <fftw3.h>

#include <cstring>
#include <mutex>
#include <string>

#include "core/input_error.h"

namespace frlq::frf {
namespace {
std::mutex& PlannerMutex() {
  static std::mutex mutex;
  return mutex;
}
}  // namespace

RealFft::RealFft(int n) : n_(n) {
  Require(n >= 2, "RealFft: length " + std::to_string(n) + " < 2");
  std::lock_guard<std::mutex> lock(PlannerMutex());
  in_ = fftw_alloc_real(static_cast<std::size_t>(n));
  auto* out = fftw_alloc_complex(static_cast<std::size_t>(n / 2 + 1));
  out_ = out;
  Require(in_ != nullptr && out != nullptr, "RealFft: out of memory for length " + std::to_string(n));
  plan_ = fftw_plan_dft_r2c_1d(n, in_, out, FFTW_ESTIMATE);
  Require(plan_ != nullptr, "RealFft: FFTW could not plan length " + std::to_string(n));
}

RealFft::~RealFft() {
  std::lock_guard<std::mutex> lock(PlannerMutex());
  if (plan_) fftw_destroy_plan(static_cast<fftw_plan>(plan_));
  fftw_free(in_);
  fftw_free(out_);
}

void RealFft::Transform(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXcd& out) {
  Require(x.size() == n_, "RealFft::Transform: input length " + std::to_string(x.size()) +
                              " != plan length " + std::to_string(n_));
  for (int i = 0; i < n_; ++i) in_[i] = x[i];
  fftw_execute(static_cast<fftw_plan>(plan_));
  out.resize(num_bins());
  // fftw_complex is double[2], layout-compatible with std::complex<double>.
  std::memcpy(static_cast<void*>(out.data()), out_, sizeof(std::complex<double>) * num_bins());
}

InverseRealFft::InverseRealFft(int n) : n_(n) {
  Require(n >= 2, "InverseRealFft: length " + std::to_string(n) + " < 2");
  std::lock_guard<std::mutex> lock(PlannerMutex());
  out_ = fftw_alloc_real(static_cast<std::size_t>(n));
  auto* in = fftw_alloc_complex(static_cast<std::size_t>(n / 2 + 1));
  in_ = in;
  Require(out_ != nullptr && in != nullptr, "InverseRealFft: out of memory");
  plan_ = fftw_plan_dft_c2r_1d(n, in, out_, FFTW_ESTIMATE);
  Require(plan_ != nullptr, "InverseRealFft: FFTW could not plan length " + std::to_string(n));
}

InverseRealFft::~InverseRealFft() {
  std::lock_guard<std::mutex> lock(PlannerMutex());
  if (plan_) fftw_destroy_plan(static_cast<fftw_plan>(plan_));
  fftw_free(in_);
  fftw_free(out_);
}

void InverseRealFft::Transform(const Eigen::Ref<const Eigen::VectorXcd>& bins, Eigen::VectorXd& out) {
  Require(bins.size() == n_ / 2 + 1, "InverseRealFft::Transform: wrong number of bins");
  // c2r overwrites its input, so the bins are copied in for every call.
  std::memcpy(in_, static_cast<const void*>(bins.data()), sizeof(std::complex<double>) * bins.size());
  fftw_execute(static_cast<fftw_plan>(plan_));
  out.resize(n_);
  for (int i = 0; i < n_; ++i) out[i] = out_[i] / n_;
}

}  // namespace frlq::frf
