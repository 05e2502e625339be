#include "identify/frequency_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "core/input_error.h"
#include "identify/analytic_models.h"

namespace frlq {
namespace {

// Noise-free fits are limited by the solver tolerances (function_tolerance 1e-12 on the cost),
// not by the data: 1e-7 relative is far above that floor and far below any physical meaning.
constexpr double kNoiseFreeRelativeTolerance = 1e-7;
// Acceptance for noisy fits, as in the issue: within three reported standard deviations.
constexpr double kSigmaMultiple = 3.0;
// ceres::Covariance vs the closed-form covariance of the same Jacobian: both are dense
// factorisations of a 2x2 matrix, so only rounding separates them (relative).
constexpr double kCovarianceRelativeTolerance = 1e-6;

constexpr double kEq1Gain = 9.1095;  // eq. (1) numerator
constexpr double kEq1Pole = 25.133;  // eq. (1) pole, rad/s

std::vector<double> LogSpacedOmega(double lo_hz, double hi_hz, int n) {
  std::vector<double> omega(n);
  for (int k = 0; k < n; ++k) {
    const double f = lo_hz * std::pow(hi_hz / lo_hz, static_cast<double>(k) / (n - 1));
    omega[k] = 2.0 * std::numbers::pi * f;
  }
  return omega;
}

template <typename Functor>
FrequencyData MakeData(const Functor& functor, const std::vector<double>& parameters,
                       const std::vector<double>& omega, double noise, std::uint64_t seed) {
  const std::vector<Complex<double>> h = functor(parameters, omega);
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<std::complex<double>> response;
  for (const auto& value : h) {
    const std::complex<double> factor(1.0 + noise * normal(generator), noise * normal(generator));
    response.push_back(std::complex<double>(value.re, value.im) * factor);
  }
  return MakeFrequencyData(omega, response, {}, "synthetic");
}

const FittedParameter& Find(const FrequencyFitResult& result, const std::string& name) {
  for (const auto& p : result.parameters) {
    if (p.name == name) return p;
  }
  throw std::runtime_error("no parameter " + name);
}

std::vector<FitParameter> IntegratorSpecs(double k0 = 1.0, double a0 = 5.0) {
  return {{"K", k0, 1e-3, 1e3, ParameterScale::kLog}, {"a", a0, 1e-2, 1e4, ParameterScale::kLog}};
}

TEST(FrequencyFitTest, NoiseFreeEq1IsRecoveredExactly) {
  const TemplatedFrequencyResponseModel<IntegratorWithPoleModel> model{{}};
  const FrequencyData data =
      MakeData(IntegratorWithPoleModel{}, {kEq1Gain, kEq1Pole}, LogSpacedOmega(0.1, 6, 80), 0, 1);
  const FrequencyFitResult result = FitFrequencyResponse(model, data, IntegratorSpecs());
  ASSERT_TRUE(result.converged()) << result.summary.FullReport();
  EXPECT_NEAR(Find(result, "K").value / kEq1Gain, 1.0, kNoiseFreeRelativeTolerance);
  EXPECT_NEAR(Find(result, "a").value / kEq1Pole, 1.0, kNoiseFreeRelativeTolerance);
  EXPECT_LT(result.rms_magnitude_error_db, 1e-5);
  EXPECT_LT(result.max_abs_phase_error_deg, 1e-5);
  EXPECT_TRUE(Find(result, "K").identifiable);
  ASSERT_EQ(result.points.size(), data.size());
  EXPECT_NE(result.summary.ceres_full_report.find("Solver Summary"), std::string::npos);
}

TEST(FrequencyFitTest, NoisyFitIsWithinThreeSigmaAndCovarianceMatchesClosedForm) {
  const TemplatedFrequencyResponseModel<IntegratorWithPoleModel> model{{}};
  const std::vector<double> omega = LogSpacedOmega(0.1, 6, 80);
  const FrequencyData data =
      MakeData(IntegratorWithPoleModel{}, {kEq1Gain, kEq1Pole}, omega, 0.02, 7);
  const FrequencyFitResult result = FitFrequencyResponse(model, data, IntegratorSpecs());
  ASSERT_TRUE(result.converged());
  const FittedParameter& K = Find(result, "K");
  const FittedParameter& a = Find(result, "a");
  EXPECT_LT(std::abs(std::log(K.value / kEq1Gain)), kSigmaMultiple * K.theta_sd);
  EXPECT_LT(std::abs(std::log(a.value / kEq1Pole)), kSigmaMultiple * a.theta_sd);
  // Closed form: ln H = ln K - ln(jw) - ln(jw + a), so with theta = (ln K, ln a) the rows of J
  // are [1, -a^2/(a^2+w^2)] (log magnitude) and [0, a w/(a^2+w^2)] (phase).
  Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
  for (double w : omega) {
    const double d = a.value * a.value + w * w;
    Eigen::Matrix<double, 2, 2> rows;
    rows << 1.0, -a.value * a.value / d, 0.0, a.value * w / d;
    JtJ += rows.transpose() * rows;
  }
  const Eigen::Matrix2d covariance = result.residual_variance * JtJ.inverse();
  EXPECT_NEAR(K.local_theta_sd / std::sqrt(covariance(0, 0)), 1.0, kCovarianceRelativeTolerance);
  EXPECT_NEAR(a.local_theta_sd / std::sqrt(covariance(1, 1)), 1.0, kCovarianceRelativeTolerance);
  EXPECT_GE(K.theta_sd, K.local_theta_sd);
  const double correlation = covariance(0, 1) / std::sqrt(covariance(0, 0) * covariance(1, 1));
  EXPECT_NEAR(result.correlation[0][1], correlation, 1e-6);
  // Residual variance estimates the noise: 2 % per component.
  EXPECT_NEAR(std::sqrt(result.residual_variance), 0.02, 0.004);
  EXPECT_NEAR(K.sd, K.value * K.theta_sd, 1e-12 * K.value);
}

TEST(FrequencyFitTest, RelativeComplexResidualAlsoRecovers) {
  const TemplatedFrequencyResponseModel<IntegratorWithPoleModel> model{{}};
  const FrequencyData data = MakeData(IntegratorWithPoleModel{}, {kEq1Gain, kEq1Pole},
                                      LogSpacedOmega(0.1, 6, 60), 0.02, 11);
  FrequencyFitOptions options;
  options.residual_type = ResidualType::kRelativeComplex;
  const FrequencyFitResult result = FitFrequencyResponse(model, data, IntegratorSpecs(), options);
  ASSERT_TRUE(result.converged());
  for (const auto& [name, truth] :
       std::vector<std::pair<std::string, double>>{{"K", kEq1Gain}, {"a", kEq1Pole}}) {
    const FittedParameter& p = Find(result, name);
    EXPECT_LT(std::abs(std::log(p.value / truth)), kSigmaMultiple * p.theta_sd) << name;
  }
}

TEST(FrequencyFitTest, ProductOfGainsIsDeterminedButNotTheFactors) {
  const TemplatedFrequencyResponseModel<ProductGainModel> model{{}};
  const FrequencyData data = MakeData(ProductGainModel{}, {3.0, kEq1Gain / 3.0, kEq1Pole},
                                      LogSpacedOmega(0.1, 6, 60), 0.01, 3);
  const std::vector<FitParameter> specs = {{"k_a", 1.0, 1e-3, 1e3, ParameterScale::kLog},
                                           {"k_b", 1.0, 1e-3, 1e3, ParameterScale::kLog},
                                           {"a", 5.0, 1e-2, 1e4, ParameterScale::kLog}};
  const FrequencyFitResult result = FitFrequencyResponse(model, data, specs);
  ASSERT_TRUE(result.converged());
  EXPECT_FALSE(Find(result, "k_a").identifiable);
  EXPECT_FALSE(Find(result, "k_b").identifiable);
  EXPECT_TRUE(std::isinf(Find(result, "k_a").sd));
  EXPECT_TRUE(std::isinf(Find(result, "k_b").theta_sd));
  EXPECT_TRUE(Find(result, "a").identifiable);
  EXPECT_LT(std::abs(std::log(Find(result, "a").value / kEq1Pole)),
            kSigmaMultiple * Find(result, "a").theta_sd);
  // The product is recovered even though the factors are not.
  EXPECT_NEAR(Find(result, "k_a").value * Find(result, "k_b").value / kEq1Gain, 1.0, 0.02);
  int undetermined = 0;
  bool named_ratio = false, named_product = false;
  for (const auto& d : result.directions) {
    if (!d.determined) {
      ++undetermined;
      // The direction's overall sign is arbitrary: either orientation names the ratio.
      named_ratio = named_ratio || d.combination == "k_a^1 * k_b^-1" ||
                    d.combination == "k_a^-1 * k_b^1";
      EXPECT_NE(d.description.find("not determined"), std::string::npos);
    } else {
      // Determined directions move k_a and k_b together (they enter only as a product).
      named_product = named_product || d.combination.starts_with("k_a^1 * k_b^1");
      EXPECT_NEAR(d.direction[0], d.direction[1], 1e-6) << d.description;
    }
  }
  EXPECT_EQ(undetermined, 1);
  EXPECT_TRUE(named_ratio);
  EXPECT_TRUE(named_product);
  EXPECT_TRUE(result.summary.covariance_computed);
}

TEST(FrequencyFitTest, MassIsNotIdentifiableFarBelowResonance) {
  // Resonance at sqrt(k/m) = 100 rad/s; data at 0.1-1 rad/s see the mass only through
  // (w/wn)^2 <= 1e-4, so 1 % noise leaves ln m undetermined (sd >> 1), while k is tight.
  const TemplatedFrequencyResponseModel<MassSpringDamperModel> model{{}};
  const std::vector<double> truth = {2.0, 40.0, 2.0e4};
  std::vector<double> omega;
  for (int k = 0; k < 50; ++k) omega.push_back(0.1 * std::pow(10.0, k / 49.0));
  const FrequencyData data = MakeData(MassSpringDamperModel{}, truth, omega, 0.01, 5);
  const std::vector<FitParameter> specs = {{"m", 1.0, 1e-3, 1e3, ParameterScale::kLog},
                                           {"c", 10.0, 1e-3, 1e4, ParameterScale::kLog},
                                           {"k", 1e4, 1.0, 1e7, ParameterScale::kLog}};
  const FrequencyFitResult result = FitFrequencyResponse(model, data, specs);
  ASSERT_NE(result.summary.termination, FitTermination::kFailure);
  EXPECT_FALSE(Find(result, "m").identifiable);
  EXPECT_TRUE(std::isinf(Find(result, "m").sd));
  EXPECT_TRUE(Find(result, "k").identifiable);
  EXPECT_LT(Find(result, "k").theta_sd, 0.01);
  bool mass_named = false;
  for (const auto& d : result.directions) {
    if (!d.determined && d.combination == "m^1") mass_named = true;
  }
  EXPECT_TRUE(mass_named);
}

TEST(FrequencyFitTest, WideBandThroughPhaseWrapRecoversAllThree) {
  // Above resonance the phase approaches -180 deg, and with noise the data's principal phase
  // jumps between -180 and +180; the atan2-of-ratio residual must not see those jumps.
  const TemplatedFrequencyResponseModel<MassSpringDamperModel> model{{}};
  const std::vector<double> truth = {2.0, 4.0, 2.0e4};
  std::vector<double> omega;
  for (int k = 0; k < 120; ++k) omega.push_back(1.0 * std::pow(1e4, k / 119.0));
  const FrequencyData data = MakeData(MassSpringDamperModel{}, truth, omega, 0.02, 9);
  const std::vector<FitParameter> specs = {{"m", 1.0, 1e-3, 1e3, ParameterScale::kLog},
                                           {"c", 10.0, 1e-3, 1e4, ParameterScale::kLog},
                                           {"k", 1e4, 1.0, 1e7, ParameterScale::kLog}};
  FrequencyFitOptions options;
  options.num_starts = 4;
  options.seed = 42;
  const FrequencyFitResult result = FitFrequencyResponse(model, data, specs, options);
  ASSERT_TRUE(result.converged());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const FittedParameter& p = result.parameters[i];
    EXPECT_TRUE(p.identifiable) << p.name;
    EXPECT_LT(std::abs(std::log(p.value / truth[i])), kSigmaMultiple * p.theta_sd) << p.name;
  }
  EXPECT_LT(result.max_abs_phase_error_deg, 10.0);  // ~5 sigma of 2 % (1.15 deg)
}

TEST(FrequencyFitTest, RobustLossResistsOutliers) {
  const TemplatedFrequencyResponseModel<IntegratorWithPoleModel> model{{}};
  FrequencyData data = MakeData(IntegratorWithPoleModel{}, {kEq1Gain, kEq1Pole},
                                LogSpacedOmega(0.1, 6, 80), 0.02, 13);
  for (std::size_t k : {5u, 30u, 55u, 70u}) data.response[k] *= 2.0;  // +6 dB outliers
  FrequencyFitOptions least_squares;
  FrequencyFitOptions huber;
  huber.loss = RobustLoss::kHuber;
  huber.loss_scale = 0.05;
  FrequencyFitOptions cauchy = huber;
  cauchy.loss = RobustLoss::kCauchy;
  const FrequencyFitResult plain =
      FitFrequencyResponse(model, data, IntegratorSpecs(), least_squares);
  const FrequencyFitResult robust = FitFrequencyResponse(model, data, IntegratorSpecs(), huber);
  const FrequencyFitResult robust_cauchy =
      FitFrequencyResponse(model, data, IntegratorSpecs(), cauchy);
  ASSERT_TRUE(plain.converged());
  ASSERT_TRUE(robust.converged());
  ASSERT_TRUE(robust_cauchy.converged());
  const double plain_error = std::abs(std::log(Find(plain, "K").value / kEq1Gain));
  const double huber_error = std::abs(std::log(Find(robust, "K").value / kEq1Gain));
  const double cauchy_error = std::abs(std::log(Find(robust_cauchy, "K").value / kEq1Gain));
  EXPECT_LT(huber_error, 0.5 * plain_error);
  EXPECT_LT(cauchy_error, 0.5 * plain_error);
  EXPECT_LT(cauchy_error, kSigmaMultiple * Find(robust_cauchy, "K").theta_sd);
}

TEST(FrequencyFitTest, MultiStartIsDeterministicForAGivenSeed) {
  const TemplatedFrequencyResponseModel<IntegratorWithPoleModel> model{{}};
  const FrequencyData data = MakeData(IntegratorWithPoleModel{}, {kEq1Gain, kEq1Pole},
                                      LogSpacedOmega(0.1, 6, 40), 0.02, 17);
  FrequencyFitOptions options;
  options.num_starts = 5;
  options.seed = 123;
  const FrequencyFitResult first = FitFrequencyResponse(model, data, IntegratorSpecs(), options);
  const FrequencyFitResult second = FitFrequencyResponse(model, data, IntegratorSpecs(), options);
  ASSERT_TRUE(first.converged());
  EXPECT_EQ(first.summary.num_starts, 5);
  EXPECT_GE(first.summary.num_converged_starts, 1);
  EXPECT_EQ(first.summary.best_start, second.summary.best_start);
  EXPECT_EQ(Find(first, "K").value, Find(second, "K").value);
}

TEST(FrequencyFitTest, BoundActiveIsFlagged) {
  const TemplatedFrequencyResponseModel<IntegratorWithPoleModel> model{{}};
  const FrequencyData data =
      MakeData(IntegratorWithPoleModel{}, {kEq1Gain, kEq1Pole}, LogSpacedOmega(0.1, 6, 40), 0.0, 1);
  std::vector<FitParameter> specs = IntegratorSpecs();
  specs[1].upper = 20.0;  // truth 25.133 lies outside
  specs[1].initial = 10.0;
  const FrequencyFitResult result = FitFrequencyResponse(model, data, specs);
  EXPECT_TRUE(Find(result, "a").at_bound);
  EXPECT_NEAR(Find(result, "a").value, 20.0, 1e-6);
  EXPECT_FALSE(Find(result, "K").at_bound);
  // The bound parameter is reported as such and is never "determined"; the status says so
  // (here the pinned pole also leaves a misfit far above the noise-free data's floor).
  EXPECT_FALSE(Find(result, "a").identifiable);
  EXPECT_EQ(result.at_bound_parameters, std::vector<std::string>{"a"});
  EXPECT_NE(result.status, FitStatus::kOk);
}

TEST(FrequencyFitTest, VerdictsKeepConvergenceAndAdequacyApart) {
  // Correct model, 2 % noise: converged and adequate.
  const TemplatedFrequencyResponseModel<IntegratorWithPoleModel> model{{}};
  const FrequencyData noisy = MakeData(IntegratorWithPoleModel{}, {kEq1Gain, kEq1Pole},
                                       LogSpacedOmega(0.1, 20, 120), 0.02, 11);
  const FrequencyFitResult good = FitFrequencyResponse(model, noisy, IntegratorSpecs());
  EXPECT_EQ(good.status, FitStatus::kOk) << good.adequacy.description;
  EXPECT_TRUE(good.adequacy.adequate);
  EXPECT_TRUE(good.adequacy.noise_estimated);
  // The estimated noise is the 2 % of the data (0.17 dB), within 25 %.
  EXPECT_NEAR(good.adequacy.noise_level_magnitude / 0.02, 1.0, 0.25);
  // Wrong model (a mass-spring-damper's data fitted by the integrator-with-pole): the optimizer
  // converges, the model does not explain the data, and the band of disagreement is named.
  const FrequencyData resonant = MakeData(MassSpringDamperModel{}, {1.0, 0.4, 400.0},
                                          LogSpacedOmega(0.1, 20, 120), 0.02, 12);
  const FrequencyFitResult bad = FitFrequencyResponse(model, resonant, IntegratorSpecs());
  EXPECT_TRUE(bad.converged());
  EXPECT_EQ(bad.status, FitStatus::kFitInadequate) << bad.adequacy.description;
  EXPECT_FALSE(bad.adequacy.bands.empty());
  // A declared noise level far above the residual makes the same misfit acceptable.
  FrequencyFitOptions tolerant;
  tolerant.noise_level = 10.0;
  EXPECT_TRUE(FitFrequencyResponse(model, resonant, IntegratorSpecs(), tolerant).adequacy.adequate);
}

// Mass-spring with a FIXED damping c (parameters [m, k]): fitted with c far below the truth's it
// is the "missing damper" model of a lightly damped mode.
struct FixedDampingModel {
  double c = 0.0;
  std::vector<std::string> ParameterNames() const { return {"m", "k"}; }
  template <typename T>
  std::vector<Complex<T>> operator()(const std::vector<T>& p, const std::vector<double>& w) const {
    return MassSpringDamperModel{}(std::vector<T>{p[0], T(c), p[1]}, w);
  }
};

TEST(FrequencyFitTest, DampingScoreSeesAMissingDamperNarrowerThanThePointSpacing) {
  // Truth: m = 1, k = 400 (omega_n = 20 rad/s), damping ratio 3e-4 (c = 0.012): the half-power
  // width (0.06 %) is far below the 4.5 % point spacing of 120 points over 0.1-20 Hz. Fitted
  // without the damper, the model misfits the phase of the two points next to the mode only,
  // by ~zeta / d (d their relative distance), odd about it: a window mean cannot see it, the
  // damping score at the feature can (0.5 % noise).
  constexpr double kMissingDamperNoise = 0.005;
  const std::vector<double> omega = LogSpacedOmega(0.1, 20, 120);
  const FrequencyData data = MakeData(MassSpringDamperModel{}, {1.0, 0.012, 400.0}, omega,
                                      kMissingDamperNoise, 21);
  const TemplatedFrequencyResponseModel<FixedDampingModel> undamped{{1e-9}};
  const std::vector<FitParameter> specs = {{"m", 1.2, 1e-2, 1e2, ParameterScale::kLog},
                                           {"k", 380.0, 1.0, 1e5, ParameterScale::kLog}};
  const FrequencyFitResult wrong = FitFrequencyResponse(undamped, data, specs);
  EXPECT_EQ(wrong.status, FitStatus::kFitInadequate) << wrong.adequacy.description;
  EXPECT_EQ(wrong.adequacy.num_features, 1) << wrong.adequacy.description;
  EXPECT_GT(wrong.adequacy.worst_feature_score, wrong.adequacy.feature_score_limit);
  // The feature named is the mode (3.18 Hz), within a point spacing (4.5 %: 0.14 Hz). Measured:
  // score 38.6 (limit 15.1), worst window 2.94 (limit 6); the right model's score 0.0024.
  EXPECT_NEAR(wrong.adequacy.worst_feature_hz, 20.0 / (2.0 * std::numbers::pi), 0.15)
      << wrong.adequacy.description;
  EXPECT_NE(wrong.adequacy.description.find("damping score"), std::string::npos);
  ASSERT_FALSE(wrong.adequacy.bands.empty());
  // Without the damping score the same fit passes: the window and global tests miss it.
  FrequencyFitOptions without;
  without.resonance_test_level = 0.0;
  const FrequencyFitResult missed = FitFrequencyResponse(undamped, data, specs, without);
  EXPECT_TRUE(missed.adequacy.adequate) << missed.adequacy.description;
  EXPECT_EQ(missed.adequacy.num_features, 0);
  // The right model (c free) on the same data: adequate, its score far below the limit.
  const TemplatedFrequencyResponseModel<MassSpringDamperModel> full{{}};
  const FrequencyFitResult right = FitFrequencyResponse(
      full, data,
      {specs[0], {"c", 0.05, 1e-4, 10.0, ParameterScale::kLog}, specs[1]});
  EXPECT_EQ(right.status, FitStatus::kOk) << right.adequacy.description;
  EXPECT_LT(right.adequacy.worst_feature_score, right.adequacy.feature_score_limit);
  // The option's range.
  std::string error;
  without.resonance_test_level = 1.0;
  EXPECT_FALSE(without.IsValid(&error));
  EXPECT_NE(error.find("resonance_test_level"), std::string::npos);
  without.resonance_test_level = -1e-3;
  EXPECT_FALSE(without.IsValid(&error));
}

struct NotANumberModel {
  std::vector<std::string> ParameterNames() const { return {"K", "a"}; }
  template <typename T>
  std::vector<Complex<T>> operator()(const std::vector<T>&, const std::vector<double>& w) const {
    return std::vector<Complex<T>>(w.size(), Complex<T>{T(std::nan("")), T(0.0)});
  }
};

TEST(FrequencyFitTest, NonFiniteModelIsAFailureNotNumbers) {
  const TemplatedFrequencyResponseModel<NotANumberModel> model{{}};
  const FrequencyData data =
      MakeData(IntegratorWithPoleModel{}, {kEq1Gain, kEq1Pole}, LogSpacedOmega(0.1, 6, 20), 0.0, 1);
  const FrequencyFitResult result = FitFrequencyResponse(model, data, IntegratorSpecs());
  EXPECT_FALSE(result.converged());
  EXPECT_EQ(result.summary.termination, FitTermination::kFailure);
  EXPECT_FALSE(result.summary.message.empty());
}

TEST(FrequencyFitTest, InvalidSpecificationsAreInputErrors) {
  const TemplatedFrequencyResponseModel<IntegratorWithPoleModel> model{{}};
  const FrequencyData data =
      MakeData(IntegratorWithPoleModel{}, {kEq1Gain, kEq1Pole}, LogSpacedOmega(0.1, 6, 20), 0.0, 1);
  std::vector<FitParameter> specs = IntegratorSpecs();
  specs[0].name = "gain";
  EXPECT_THROW(FitFrequencyResponse(model, data, specs), InputError);  // unknown name
  EXPECT_THROW(FitFrequencyResponse(model, data, {IntegratorSpecs()[0]}), InputError);  // missing
  specs = IntegratorSpecs(2000.0);
  EXPECT_THROW(FitFrequencyResponse(model, data, specs), InputError);  // initial above upper
  specs = IntegratorSpecs();
  specs[0].lower = -1.0;
  EXPECT_THROW(FitFrequencyResponse(model, data, specs), InputError);  // log scale, negative
  FrequencyFitOptions options;
  options.num_starts = 0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("num_starts"), std::string::npos);
  EXPECT_THROW(FitFrequencyResponse(model, data, IntegratorSpecs(), options), InputError);
  const FrequencyData one_point = MakeFrequencyData({1.0}, {1.0});
  EXPECT_THROW(FitFrequencyResponse(model, one_point, IntegratorSpecs()), InputError);
}

}  // namespace
}  // namespace frlq
