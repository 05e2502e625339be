#include "frf/spectral_density.h"

#include <cmath>
#include <string>

#include "core/input_error.h"
#include "frf/fft.h"

namespace frlq::frf {

bool WelchOptions::IsValid(std::string* error) const {
  const auto fail = [error](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    return fail("sample_rate_hz = " + std::to_string(sample_rate_hz) + ": expected > 0, finite");
  }
  if (segment_samples < 8) {
    return fail("segment_samples = " + std::to_string(segment_samples) + ": expected >= 8");
  }
  const int overlap = EffectiveOverlap();
  if (overlap < 0 || overlap >= segment_samples) {
    return fail("overlap_samples = " + std::to_string(overlap_samples) +
                ": expected -1 or in [0, segment_samples)");
  }
  return true;
}

double EffectiveAverages(const Eigen::VectorXd& window, int step, int num_segments) {
  const int L = static_cast<int>(window.size());
  const double energy = window.squaredNorm();
  double denominator = 1.0;
  for (int j = 1; j < num_segments; ++j) {
    const int shift = j * step;
    if (shift >= L) break;
    const double rho = window.head(L - shift).dot(window.tail(L - shift)) / energy;
    denominator += 2.0 * (1.0 - static_cast<double>(j) / num_segments) * rho * rho;
  }
  return num_segments / denominator;
}

CrossSpectra EstimateCrossSpectra(const Eigen::Ref<const Eigen::MatrixXd>& channels,
                                  const WelchOptions& options) {
  std::string error;
  Require(options.IsValid(&error), "EstimateCrossSpectra: " + error);
  const int L = options.segment_samples;
  const int step = L - options.EffectiveOverlap();
  const Eigen::Index N = channels.rows();
  Require(N >= L, "EstimateCrossSpectra: " + std::to_string(N) + " samples < one segment of " +
                      std::to_string(L));
  const int C = static_cast<int>(channels.cols());
  Require(C >= 1, "EstimateCrossSpectra: no channels");
  const int K = static_cast<int>((N - L) / step + 1);
  const Eigen::VectorXd w = MakeWindow(options.window, L);
  RealFft fft(L);
  const int B = fft.num_bins();

  CrossSpectra out;
  out.num_channels = C;
  out.num_segments = K;
  out.effective_averages = EffectiveAverages(w, step, K);
  out.frequency_hz.resize(B);
  for (int k = 0; k < B; ++k) out.frequency_hz[k] = k * options.sample_rate_hz / L;
  out.density.assign(static_cast<std::size_t>(C) * C, Eigen::VectorXcd::Zero(B));

  std::vector<Eigen::VectorXcd> X(C);
  Eigen::VectorXd segment(L);
  for (int s = 0; s < K; ++s) {
    const Eigen::Index start = static_cast<Eigen::Index>(s) * step;
    for (int c = 0; c < C; ++c) {
      segment = channels.col(c).segment(start, L);
      if (options.detrend == Detrend::kConstant) segment.array() -= segment.mean();
      segment.array() *= w.array();
      fft.Transform(segment, X[c]);
    }
    for (int a = 0; a < C; ++a) {
      for (int b = a; b < C; ++b) {
        out.density[a * C + b].array() += X[a].array().conjugate() * X[b].array();
      }
    }
  }
  // Scale: mean over segments, density (1 / (fs sum w^2)), one-sided doubling except DC and
  // Nyquist (even L), as scipy's _spectral_helper.
  const double scale = 1.0 / (options.sample_rate_hz * w.squaredNorm() * K);
  Eigen::VectorXd factor = Eigen::VectorXd::Constant(B, 2.0 * scale);
  factor[0] = scale;
  if (L % 2 == 0) factor[B - 1] = scale;
  for (int a = 0; a < C; ++a) {
    for (int b = a; b < C; ++b) {
      Eigen::VectorXcd& P = out.density[a * C + b];
      P.array() *= factor.array().cast<std::complex<double>>();
      if (a == b) P = P.real().cast<std::complex<double>>();
      if (b != a) out.density[b * C + a] = P.conjugate();
    }
  }
  return out;
}

}  // namespace frlq::frf
