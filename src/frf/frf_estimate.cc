#include "frf/frf_estimate.h"

#include <cmath>
#include <sstream>
#include <string>

#include "core/input_error.h"
#include "frf/fft.h"

namespace frlq::frf {
namespace {

using Complex = std::complex<double>;

// Keeps the bins with f in (0, band] and, with `usable`, those usable; fills `out` from the
// per-bin vectors.
struct BinSelection {
  std::vector<int> bins;
  int dropped = 0;
};

void Resize(FrfEstimate& e, Eigen::Index n) {
  e.frequency_hz.resize(n);
  e.response.resize(n);
  e.coherence.resize(n);
  e.sd.resize(n);
  e.ci_radius.resize(n);
}

}  // namespace

const char* ToString(FrfEstimator estimator) {
  switch (estimator) {
    case FrfEstimator::kH1: return "h1";
    case FrfEstimator::kH2: return "h2";
    case FrfEstimator::kIndirect: return "indirect";
    case FrfEstimator::kPeriodic: return "periodic";
  }
  return "unknown";
}

const char* ToString(FrfStatus status) {
  switch (status) {
    case FrfStatus::kOk: return "ok";
    case FrfStatus::kNoExcitation: return "no_excitation_at_some_bins";
  }
  return "unknown";
}

double FisherTwoQuantile(double m, double alpha) {
  Require(m > 0.0 && alpha > 0.0 && alpha < 1.0, "FisherTwoQuantile: m > 0, 0 < alpha < 1");
  return 0.5 * m * (std::pow(alpha, -2.0 / m) - 1.0);
}

Eigen::VectorXd FrfEstimate::LogWeights() const {
  Eigen::VectorXd w(size());
  for (Eigen::Index k = 0; k < size(); ++k) w[k] = std::sqrt(2.0) * std::abs(response[k]) / sd[k];
  return w;
}

std::string FrfEstimate::BriefReport() const {
  std::ostringstream s;
  s << "FRF estimate (" << ToString(estimator) << "): " << size() << " points";
  if (size() > 0) s << " from " << frequency_hz[0] << " to " << frequency_hz[size() - 1] << " Hz";
  s << ", " << averages << " averages, " << confidence_level * 100 << " % discs, status "
    << ToString(status);
  if (dropped_bins > 0) s << " (" << dropped_bins << " bins without excitation dropped)";
  if (size() > 0) s << ", median coherence " << [&] {
    std::vector<double> c(coherence.data(), coherence.data() + coherence.size());
    std::nth_element(c.begin(), c.begin() + c.size() / 2, c.end());
    return c[c.size() / 2];
  }();
  if (std::isfinite(nonexcited_power_to_noise)) {
    s << ", non-excited output power / noise " << nonexcited_power_to_noise;
  }
  return s.str();
}

bool FrfOptions::IsValid(std::string* error) const {
  if (!welch.IsValid(error)) return false;
  if (!(confidence_level > 0.0 && confidence_level < 1.0)) {
    if (error) *error = "confidence_level = " + std::to_string(confidence_level) + ": expected in (0, 1)";
    return false;
  }
  if (!(band_min_hz >= 0.0) || !(band_max_hz > band_min_hz)) {
    if (error) *error = "band: expected 0 <= band_min_hz < band_max_hz";
    return false;
  }
  return true;
}

bool PeriodicOptions::IsValid(std::string* error) const {
  const auto fail = [error](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) return fail("sample_rate_hz: expected > 0");
  if (period_samples < 4) return fail("period_samples = " + std::to_string(period_samples) + ": expected >= 4");
  if (transient_periods < 0) return fail("transient_periods: expected >= 0");
  if (!(confidence_level > 0.0 && confidence_level < 1.0)) return fail("confidence_level: expected in (0, 1)");
  if (!(band_min_hz >= 0.0) || !(band_max_hz > band_min_hz)) return fail("band: expected 0 <= min < max");
  for (int b : excited_bins) {
    if (b < 1 || b > period_samples / 2) {
      return fail("excited bin " + std::to_string(b) + ": expected in [1, period_samples/2]");
    }
  }
  return true;
}

namespace {

// Shared tail of the Welch estimators: fill points from per-bin H, gamma^2, sd.
template <typename PointFn>
FrfEstimate FromSpectra(const CrossSpectra& spectra, FrfEstimator estimator,
                        const FrfOptions& options, double input_power_floor,
                        const Eigen::VectorXd& input_power, PointFn point) {
  FrfEstimate e;
  e.estimator = estimator;
  e.confidence_level = options.confidence_level;
  e.averages = spectra.effective_averages;
  const double n = e.averages;
  e.degrees_of_freedom = 2.0 * n - 2.0;
  std::vector<int> bins;
  for (Eigen::Index k = 1; k < spectra.frequency_hz.size(); ++k) {
    const double f = spectra.frequency_hz[k];
    if (f < options.band_min_hz || f > options.band_max_hz) continue;
    if (!(input_power[k] > input_power_floor)) {
      ++e.dropped_bins;
      continue;
    }
    bins.push_back(static_cast<int>(k));
  }
  // Bins without excitation (a periodic or band-limited signal analysed by Welch) carry no
  // estimate; they are counted, not an error.
  Resize(e, static_cast<Eigen::Index>(bins.size()));
  const double quantile = n > 1.0 ? FisherTwoQuantile(e.degrees_of_freedom, 1.0 - options.confidence_level)
                                  : std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < bins.size(); ++i) {
    const int k = bins[i];
    e.frequency_hz[i] = spectra.frequency_hz[k];
    Complex h;
    double gamma2 = 0.0, variance = 0.0;
    point(k, &h, &gamma2, &variance);
    e.response[i] = h;
    e.coherence[i] = gamma2;
    e.sd[i] = n > 1.0 ? std::sqrt(std::max(0.0, variance)) : std::numeric_limits<double>::infinity();
    e.ci_radius[i] = std::sqrt(quantile) * e.sd[i];
  }
  return e;
}

double Floor(const Eigen::VectorXd& power) {
  // Bins with less than 1e-14 of the largest input power carry no usable excitation (rounding).
  return 1e-14 * power.maxCoeff();
}

}  // namespace

FrfEstimate EstimateFrf(const Eigen::Ref<const Eigen::VectorXd>& u,
                        const Eigen::Ref<const Eigen::VectorXd>& y, FrfEstimator estimator,
                        const FrfOptions& options) {
  std::string error;
  Require(options.IsValid(&error), "EstimateFrf: " + error);
  Require(estimator == FrfEstimator::kH1 || estimator == FrfEstimator::kH2,
          "EstimateFrf: estimator must be h1 or h2");
  Require(u.size() == y.size(), "EstimateFrf: u and y lengths differ");
  Eigen::MatrixXd channels(u.size(), 2);
  channels.col(0) = u;
  channels.col(1) = y;
  const CrossSpectra s = EstimateCrossSpectra(channels, options.welch);
  const Eigen::VectorXd Puu = s.P(0, 0).real();
  const double n = s.effective_averages;
  return FromSpectra(s, estimator, options, Floor(Puu), Puu,
                     [&](int k, Complex* h, double* gamma2, double* variance) {
                       const Complex Puy = s.P(0, 1)[k];
                       const double Pyy = s.P(1, 1)[k].real();
                       *gamma2 = Pyy > 0.0 ? std::norm(Puy) / (Puu[k] * Pyy) : 0.0;
                       *gamma2 = std::min(1.0, *gamma2);
                       *h = estimator == FrfEstimator::kH1 ? Puy / Puu[k] : Pyy / std::conj(Puy);
                       *variance = *gamma2 > 0.0 ? std::norm(*h) * (1.0 - *gamma2) / ((n - 1.0) * *gamma2)
                                                 : std::numeric_limits<double>::infinity();
                     });
}

FrfEstimate EstimateFrfIndirect(const Eigen::Ref<const Eigen::VectorXd>& r,
                                const Eigen::Ref<const Eigen::VectorXd>& u,
                                const Eigen::Ref<const Eigen::VectorXd>& y,
                                const FrfOptions& options) {
  std::string error;
  Require(options.IsValid(&error), "EstimateFrfIndirect: " + error);
  Require(r.size() == u.size() && u.size() == y.size(), "EstimateFrfIndirect: lengths differ");
  Eigen::MatrixXd channels(u.size(), 3);
  channels.col(0) = r;
  channels.col(1) = u;
  channels.col(2) = y;
  const CrossSpectra s = EstimateCrossSpectra(channels, options.welch);
  const Eigen::VectorXd Prr = s.P(0, 0).real();
  const double n = s.effective_averages;
  return FromSpectra(s, FrfEstimator::kIndirect, options, Floor(Prr), Prr,
                     [&](int k, Complex* h, double* gamma2, double* variance) {
                       const Complex Pru = s.P(0, 1)[k], Pry = s.P(0, 2)[k], Puy = s.P(1, 2)[k];
                       const double Puu = s.P(1, 1)[k].real(), Pyy = s.P(2, 2)[k].real();
                       *h = Pry / Pru;
                       *gamma2 = Pyy > 0.0 ? std::min(1.0, std::norm(Pry) / (Prr[k] * Pyy)) : 0.0;
                       // Density of the residual e = y - H u (what r does not explain).
                       const double Pee = std::max(
                           0.0, Pyy + std::norm(*h) * Puu - 2.0 * (std::conj(*h) * Puy).real());
                       *variance = Prr[k] * Pee / ((n - 1.0) * std::norm(Pru));
                     });
}

FrfEstimate EstimateFrfPeriodic(const std::vector<PeriodicRecord>& records,
                                const PeriodicOptions& options) {
  std::string error;
  Require(options.IsValid(&error), "EstimateFrfPeriodic: " + error);
  Require(!records.empty(), "EstimateFrfPeriodic: no records");
  const int N = options.period_samples;
  RealFft fft(N);
  const int B = fft.num_bins();
  const int M = static_cast<int>(records.size());

  // Per record: period means and (co)variances on every bin.
  struct Moments {
    Eigen::VectorXcd U, Y, R;        // period means
    Eigen::VectorXd var_u, var_y;   // sample variances over periods (of one period's DFT)
    Eigen::VectorXcd cov_yu;        // sum (Y_p - Y)(U_p - U)^* / (P - 1)
    int periods = 0;
  };
  std::vector<Moments> moments(M);
  Eigen::VectorXcd Xu, Xy, Xr;
  for (int m = 0; m < M; ++m) {
    const PeriodicRecord& rec = records[m];
    Require(rec.u.size() == rec.y.size(), "EstimateFrfPeriodic: u and y lengths differ in record " +
                                              std::to_string(m));
    const bool has_r = rec.r.size() > 0;
    Require(!has_r || rec.r.size() == rec.u.size(), "EstimateFrfPeriodic: r length differs");
    const Eigen::Index skip = static_cast<Eigen::Index>(options.transient_periods) * N;
    const int P = rec.u.size() > skip ? static_cast<int>((rec.u.size() - skip) / N) : 0;
    Require(P >= 2, "EstimateFrfPeriodic: record " + std::to_string(m) + " has " + std::to_string(P) +
                        " whole periods after the transient; at least 2 are needed");
    Moments& mo = moments[m];
    mo.periods = P;
    std::vector<Eigen::VectorXcd> Us(P), Ys(P);
    mo.U = mo.Y = mo.R = Eigen::VectorXcd::Zero(B);
    for (int p = 0; p < P; ++p) {
      const Eigen::Index start = skip + static_cast<Eigen::Index>(p) * N;
      fft.Transform(rec.u.segment(start, N), Us[p]);
      fft.Transform(rec.y.segment(start, N), Ys[p]);
      mo.U += Us[p];
      mo.Y += Ys[p];
      if (has_r) {
        fft.Transform(rec.r.segment(start, N), Xr);
        mo.R += Xr;
      }
    }
    mo.U /= P;
    mo.Y /= P;
    mo.R /= P;
    mo.var_u = mo.var_y = Eigen::VectorXd::Zero(B);
    mo.cov_yu = Eigen::VectorXcd::Zero(B);
    for (int p = 0; p < P; ++p) {
      const Eigen::VectorXcd du = Us[p] - mo.U, dy = Ys[p] - mo.Y;
      mo.var_u += du.cwiseAbs2();
      mo.var_y += dy.cwiseAbs2();
      mo.cov_yu.array() += dy.array() * du.array().conjugate();
    }
    mo.var_u /= (P - 1);
    mo.var_y /= (P - 1);
    mo.cov_yu /= (P - 1);
  }

  // Excited bins: given, or detected from the first record's reference (input without one).
  std::vector<int> excited = options.excited_bins;
  if (excited.empty()) {
    const Eigen::VectorXcd& X = records[0].r.size() > 0 ? moments[0].R : moments[0].U;
    const double largest = X.segment(1, B - 1).cwiseAbs2().maxCoeff();
    for (int k = 1; k < B; ++k) {
      if (std::norm(X[k]) > 1e-8 * largest) excited.push_back(k);
    }
  }
  std::sort(excited.begin(), excited.end());

  FrfEstimate e;
  e.estimator = FrfEstimator::kPeriodic;
  e.confidence_level = options.confidence_level;
  std::vector<int> bins;
  for (int k : excited) {
    const double f = k * options.sample_rate_hz / N;
    if (f < options.band_min_hz || f > options.band_max_hz) continue;
    bool ok = true;
    for (const Moments& mo : moments) ok = ok && std::abs(mo.U[k]) > 0.0;
    if (!ok) {
      ++e.dropped_bins;
      continue;
    }
    bins.push_back(k);
  }
  if (e.dropped_bins > 0) e.status = FrfStatus::kNoExcitation;
  const Eigen::Index n_out = static_cast<Eigen::Index>(bins.size());
  Resize(e, n_out);
  e.noise_sd.resize(n_out);
  e.nonlinear_sd.resize(n_out);
  int total_periods = 0, min_periods = moments[0].periods;
  for (const Moments& mo : moments) {
    total_periods += mo.periods;
    min_periods = std::min(min_periods, mo.periods);
  }
  const bool robust = M >= 2;
  e.averages = robust ? M : min_periods;
  e.degrees_of_freedom = 2.0 * e.averages - 2.0;
  const double quantile = FisherTwoQuantile(e.degrees_of_freedom, 1.0 - options.confidence_level);
  for (Eigen::Index i = 0; i < n_out; ++i) {
    const int k = bins[i];
    Complex mean = 0.0;
    double noise_variance = 0.0;  // of the mean over records
    std::vector<Complex> g(M);
    for (int m = 0; m < M; ++m) {
      const Moments& mo = moments[m];
      g[m] = mo.Y[k] / mo.U[k];
      const double v = std::norm(g[m]) / mo.periods *
                       (mo.var_y[k] / std::norm(mo.Y[k]) + mo.var_u[k] / std::norm(mo.U[k]) -
                        2.0 * (mo.cov_yu[k] / (mo.Y[k] * std::conj(mo.U[k]))).real());
      noise_variance += std::max(0.0, v);
      mean += g[m];
    }
    mean /= M;
    noise_variance /= (static_cast<double>(M) * M);
    double total_variance = noise_variance;
    if (robust) {
      double spread = 0.0;
      for (int m = 0; m < M; ++m) spread += std::norm(g[m] - mean);
      total_variance = spread / (static_cast<double>(M) * (M - 1));
    }
    e.frequency_hz[i] = k * options.sample_rate_hz / N;
    e.response[i] = mean;
    e.noise_sd[i] = std::sqrt(noise_variance);
    e.nonlinear_sd[i] = std::sqrt(std::max(0.0, total_variance - noise_variance));
    e.sd[i] = std::sqrt(total_variance);
    e.ci_radius[i] = std::sqrt(quantile) * e.sd[i];
    const double n_all = total_periods;
    e.coherence[i] = 1.0 / (1.0 + (n_all - 1.0) * total_variance / std::max(std::norm(mean), 1e-300));
  }

  // Nonlinear-distortion detection at non-excited bins between the first and last excited one.
  if (!excited.empty()) {
    double ratio_sum = 0.0;
    int count = 0;
    std::vector<bool> is_excited(B, false);
    for (int k : excited) is_excited[k] = true;
    for (const Moments& mo : moments) {
      for (int k = excited.front(); k <= excited.back(); ++k) {
        if (is_excited[k] || !(mo.var_y[k] > 0.0)) continue;
        ratio_sum += std::norm(mo.Y[k]) / (mo.var_y[k] / mo.periods);
        ++count;
      }
    }
    if (count > 0) e.nonexcited_power_to_noise = ratio_sum / count;
  }
  return e;
}

FrfEstimate RemoveZeroOrderHold(FrfEstimate e, double fs) {
  Require(fs > 0.0, "RemoveZeroOrderHold: sample rate > 0");
  const double pi = std::acos(-1.0);
  for (Eigen::Index i = 0; i < e.size(); ++i) {
    const double x = pi * e.frequency_hz[i] / fs;  // w T / 2
    const Complex hold = std::polar(std::sin(x) / x, -x);
    e.response[i] /= hold;
    const double scale = 1.0 / std::abs(hold);
    e.sd[i] *= scale;
    e.ci_radius[i] *= scale;
    if (e.noise_sd.size() == e.size()) {
      e.noise_sd[i] *= scale;
      e.nonlinear_sd[i] *= scale;
    }
  }
  return e;
}

}  // namespace frlq::frf
