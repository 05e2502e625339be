#include "identify/modal_frequency_response.h"

#include <Eigen/Eigenvalues>
#include <string>

#include "core/input_error.h"

namespace frlq {

ModalFrequencyResponse::ModalFrequencyResponse(const LinearSensitivityModel& model,
                                               double maximum_condition) {
  const Eigen::Index n = model.A.rows();
  Require(model.A.cols() == n && model.B.size() == n && model.C.size() == n,
          "ModalFrequencyResponse: A, B, C shapes disagree");
  Require(model.dA.size() == model.dB.size() && model.dA.size() == model.dC.size(),
          "ModalFrequencyResponse: derivative lists of different lengths");
  Eigen::EigenSolver<Eigen::MatrixXd> solver(model.A, /*computeEigenvectors=*/true);
  if (solver.info() != Eigen::Success) return;
  const Eigen::MatrixXcd V = solver.eigenvectors();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(V);
  const Eigen::MatrixXcd W = lu.inverse();
  condition_ = V.norm() * W.norm() / static_cast<double>(n);
  if (!std::isfinite(condition_) || condition_ > maximum_condition) return;
  lambda_ = solver.eigenvalues();
  c_modal_ = model.C.cast<std::complex<double>>() * V;
  b_modal_ = W * model.B.cast<std::complex<double>>();
  for (std::size_t k = 0; k < model.dA.size(); ++k) {
    Require(model.dA[k].rows() == n && model.dA[k].cols() == n && model.dB[k].size() == n &&
                model.dC[k].size() == n,
            "ModalFrequencyResponse: derivative " + std::to_string(k) + " has the wrong shape");
    modal_dA_.push_back(W * model.dA[k].cast<std::complex<double>>() * V);
    modal_dB_.push_back(W * model.dB[k].cast<std::complex<double>>());
    modal_dC_.push_back(model.dC[k].cast<std::complex<double>>() * V);
  }
  valid_ = true;
}

std::vector<std::complex<double>> ModalFrequencyResponse::Response(
    const std::vector<double>& omega_rad_s) const {
  Require(valid_, "ModalFrequencyResponse::Response on an invalid decomposition");
  const Eigen::Index n = lambda_.size();
  const Eigen::VectorXcd residue = c_modal_.transpose().cwiseProduct(b_modal_);
  std::vector<std::complex<double>> out;
  out.reserve(omega_rad_s.size());
  for (const double w : omega_rad_s) {
    const std::complex<double> s(0.0, w);
    std::complex<double> h(0.0, 0.0);
    for (Eigen::Index i = 0; i < n; ++i) h += residue[i] / (s - lambda_[i]);
    out.push_back(h);
  }
  return out;
}

std::vector<bool> ModalFrequencyResponse::Accurate(const std::vector<double>& omega_rad_s) const {
  Require(valid_, "ModalFrequencyResponse::Accurate on an invalid decomposition");
  constexpr double kMaximumRelativeError = 1e-10;
  constexpr double kEpsilon = 1.1e-16;
  const Eigen::Index n = lambda_.size();
  const Eigen::VectorXcd residue = c_modal_.transpose().cwiseProduct(b_modal_);
  std::vector<bool> out;
  out.reserve(omega_rad_s.size());
  for (const double w : omega_rad_s) {
    const std::complex<double> s(0.0, w);
    std::complex<double> h(0.0, 0.0);
    double magnitude_sum = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::complex<double> term = residue[i] / (s - lambda_[i]);
      h += term;
      magnitude_sum += std::abs(term);
    }
    out.push_back(condition_ * magnitude_sum * kEpsilon <= kMaximumRelativeError * std::abs(h));
  }
  return out;
}

ModalFrequencyResponse::ResponseWithDerivatives ModalFrequencyResponse::ResponseAndDerivatives(
    const std::vector<double>& omega_rad_s) const {
  Require(valid_, "ModalFrequencyResponse::ResponseAndDerivatives on an invalid decomposition");
  const Eigen::Index n = lambda_.size();
  const int directions = num_directions();
  ResponseWithDerivatives out;
  out.value.reserve(omega_rad_s.size());
  out.derivative.reserve(omega_rad_s.size());
  Eigen::VectorXcd g(n), left(n), right(n);
  for (const double w : omega_rad_s) {
    const std::complex<double> s(0.0, w);
    for (Eigen::Index i = 0; i < n; ++i) g[i] = 1.0 / (s - lambda_[i]);
    left = c_modal_.transpose().cwiseProduct(g);  // (C V) diag(g)
    right = g.cwiseProduct(b_modal_);             // diag(g) V^-1 B
    out.value.push_back(left.cwiseProduct(b_modal_).sum());
    std::vector<std::complex<double>> d(directions);
    for (int k = 0; k < directions; ++k) {
      d[k] = modal_dC_[k].transpose().cwiseProduct(right).sum() +
             (left.transpose() * (modal_dA_[k] * right)).value() +
             left.cwiseProduct(modal_dB_[k]).sum();
    }
    out.derivative.push_back(std::move(d));
  }
  return out;
}

}  // namespace frlq
