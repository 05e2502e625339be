// Acceptance of identification as a property (issue 9, item 6): a seeded generator draws
// kNumDraws random truths of a model, every fitted parameter moved by up to +-40 % from its
// nominal (Table 1) value, and makes wide-band clean, 2 %-noise and outlier data and 0.1-6 Hz
// data; from the nominal starting values with the DEFAULT fit options (global stage included),
//   - the fit ends with status ok, and every identifiable parameter is within kSigmaMultiple
//     reported sd of the truth, on every draw;
//   - band-limited fits flag the stiffness the band cannot see (the belt) as not determined;
//   - deliberately wrong models (grounded vs floating structure, a missing damper; for the
//     two-mass drive its missing bearing frictions) end fit_inadequate (on 0.5 %-noise data);
//     the two-mass drive without its belt damper is the physically limited case
//     (MissingBeltDamperTest).
// Two model families: the 13-state IIBM axis (grounded and free structure, motor-voltage input,
// motor-encoder output) and a torque-driven two-mass belt drive (force_input, velocity output,
// tests/data/identify/two_mass_belt_drive.yaml), where the low band determines only the sums
// J_m + r^2 M_L and b_m + r^2 b_L.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "identify/frequency_fit.h"
#include "identify/network_frequency_model.h"
#include "model/mechanical_network.h"
#include "testing/iibm.h"
#include "testing/synthetic_frequency_data.h"

namespace frlq {
namespace {

constexpr int kNumDraws = 20;
constexpr double kSigmaMultiple = 3.0;  // the recovery criterion
constexpr double kMaximumPerturbation = 0.4;  // truths within +-40 % of the nominal values
constexpr double kNoiseFraction = 0.02;       // 2 % multiplicative complex noise
constexpr int kNumOutliers = 4;
constexpr double kWrongModelNoiseFraction = 0.005;
constexpr int kWidePoints = 300;  // 0.1-500 Hz
constexpr int kBandPoints = 80;   // 0.1-6 Hz

// Margin of the verdict checks below over the fit's own level (its residual variance is the
// loss-weighted one, recomputed here from the responses).
constexpr double kAlternativeTolerance = 1.5;
// Step in ln p along an undetermined direction for the check of that verdict (the fit's
// confirmation_step).
constexpr double kUndeterminedStep = 0.5;

// Half the sum of squared log-magnitude and phase residuals (the fit's default cost, no loss),
// from CompareFrequencyResponse: independent of the fit's Ceres problem.
// With `huber_scale` > 0 each point's squared norm s is replaced by the Huber rho(s) = s for
// s <= a^2, 2 a sqrt(s) - a^2 above (Ceres' HuberLoss, the fit's cost with RobustLoss::kHuber).
double PlainCost(const FrequencyResponseModel& model, const FrequencyData& data,
                 const std::vector<std::pair<std::string, double>>& named,
                 double huber_scale = 0.0) {
  std::vector<double> values;
  for (const auto& [name, value] : named) values.push_back(value);
  double cost = 0.0;
  for (const PointResidual& r : CompareFrequencyResponse(model, data, values)) {
    const double magnitude = r.magnitude_error_db * std::log(10.0) / 20.0;
    const double phase = r.phase_error_deg * std::numbers::pi / 180.0;
    const double s = r.weight * r.weight * (magnitude * magnitude + phase * phase);
    const double a = huber_scale;
    cost += 0.5 * (a > 0.0 && s > a * a ? 2.0 * a * std::sqrt(s) - a * a : s);
  }
  return cost;
}
double PlainCost(const FrequencyResponseModel& model, const FrequencyData& data,
                 const std::vector<double>& values, double huber_scale = 0.0) {
  std::vector<std::pair<std::string, double>> named;
  for (double v : values) named.emplace_back("", v);
  return PlainCost(model, data, named, huber_scale);
}

enum class DataKind { kClean, kNoise, kOutliers, kBand };
std::string Name(DataKind kind) {
  switch (kind) {
    case DataKind::kClean:
      return "clean";
    case DataKind::kNoise:
      return "noise";
    case DataKind::kOutliers:
      return "outliers";
    case DataKind::kBand:
      return "band";
  }
  return "?";
}

struct Family {
  std::string name;
  std::string model_file;
  std::string output;
  std::vector<FitParameter> specs;  // initial: nominal value
  std::vector<std::string> band_undetermined;  // parameters the 0.1-6 Hz band must flag
};

std::string Source(const std::string& relative) {
  return std::string(FRLQ_SOURCE_DIR) + "/" + relative;
}

Family Iibm(const std::string& file) {
  Family f;
  f.name = file;
  f.model_file = testing::IibmProblemFile(file);
  f.output = "motor_position_m";
  f.specs = {{"amplifier_gain", 1.0, 0.1, 1000.0, ParameterScale::kLog},
             {"b_m", 7.12e-3, 7.12e-4, 0.3, ParameterScale::kLog},
             {"b_f", 76.099, 0.1, 1000.0, ParameterScale::kLog},
             {"L_a", 14.6e-3, 1e-4, 0.1, ParameterScale::kLog},
             {"K_belt", 1.544e7, 1e6, 1e9, ParameterScale::kLog},
             {"K_b", 2.05e4, 1e3, 1e6, ParameterScale::kLog}};
  f.band_undetermined = {"K_belt"};
  return f;
}

Family TwoMass() {
  Family f;
  f.name = "two_mass_belt_drive";
  f.model_file = Source("tests/data/identify/two_mass_belt_drive.yaml");
  f.output = "motor_velocity_rad_s";
  f.specs = {{"J_m", 2.0e-3, 1e-5, 1.0, ParameterScale::kLog},
             {"M_L", 5.0, 0.01, 1000.0, ParameterScale::kLog},
             {"k_belt", 2.0e7, 1e4, 1e10, ParameterScale::kLog},
             {"c_belt", 5.0, 1e-3, 1e3, ParameterScale::kLog},
             {"b_m", 1.0e-3, 1e-6, 1.0, ParameterScale::kLog},
             {"b_L", 2.0, 1e-3, 1e3, ParameterScale::kLog}};
  f.band_undetermined = {"k_belt", "c_belt"};
  return f;
}

NetworkFrequencyModel MakeModel(const Family& family, const std::string& yaml_text = "") {
  std::vector<std::string> names;
  for (const auto& s : family.specs) names.push_back(s.name);
  MechanicalNetwork network = yaml_text.empty()
                                  ? MechanicalNetwork::LoadFile(family.model_file)
                                  : MechanicalNetwork::LoadString(yaml_text, family.model_file);
  return NetworkFrequencyModel(std::move(network), names, family.output);
}

std::vector<double> DrawTruth(const Family& family, std::uint64_t seed) {
  std::mt19937_64 generator(seed);
  std::uniform_real_distribution<double> factor(1.0 - kMaximumPerturbation,
                                                1.0 + kMaximumPerturbation);
  std::vector<double> truth;
  for (const auto& s : family.specs) truth.push_back(s.initial * factor(generator));
  return truth;
}

FrequencyData MakeData(const NetworkFrequencyModel& model, const std::vector<double>& truth,
                       DataKind kind, std::uint64_t seed) {
  switch (kind) {
    case DataKind::kClean:
      return testing::MakeSyntheticData(model, truth, testing::LogSpacedOmega(0.1, 500, kWidePoints),
                                        0.0, 0, seed);
    case DataKind::kNoise:
      return testing::MakeSyntheticData(model, truth, testing::LogSpacedOmega(0.1, 500, kWidePoints),
                                        kNoiseFraction, 0, seed);
    case DataKind::kOutliers:
      return testing::MakeSyntheticData(model, truth, testing::LogSpacedOmega(0.1, 500, kWidePoints),
                                        kNoiseFraction, kNumOutliers, seed);
    case DataKind::kBand:
      return testing::MakeSyntheticData(model, truth, testing::LogSpacedOmega(0.1, 6, kBandPoints),
                                        kNoiseFraction, 0, seed);
  }
  return {};
}

FrequencyFitOptions OptionsFor(DataKind kind) {
  FrequencyFitOptions options;  // defaults: global stage, null-space prior, adequacy verdict
  if (kind == DataKind::kOutliers) options.loss = RobustLoss::kHuber;
  return options;
}

std::string Describe(const FrequencyFitResult& fit, const std::vector<double>& truth) {
  std::ostringstream out;
  out << ToString(fit.status) << "; " << fit.summary.BriefReport() << "; " << fit.num_scan_rounds
      << " rounds, " << fit.num_cost_evaluations << " cost evaluations, "
      << fit.num_profile_refits << " profile re-fits\n  "
      << fit.adequacy.description << "\n";
  for (std::size_t i = 0; i < fit.parameters.size(); ++i) {
    const auto& p = fit.parameters[i];
    out << "  " << p.name << " fit " << p.value << " truth " << truth[i] << " rel sd "
        << p.theta_sd << " (local " << p.local_theta_sd << ", profile " << p.profile_theta_sd
        << ") error/sd "
        << std::abs(std::log(p.value / truth[i])) / p.theta_sd
        << (p.identifiable ? "" : " (not identifiable)") << (p.at_bound ? " AT BOUND" : "")
        << "\n";
  }
  for (const auto& d : fit.directions) out << "  " << d.description << "\n";
  for (const auto& c : fit.combinations) out << "  combination " << c.expression << "\n";
  return out.str();
}

// Cost (as PlainCost) of the best fit with parameter `pinned` held at its fitted value times
// e^offset and the others re-fitted from the fit (local polish, no prior): a point of the
// profile likelihood along that parameter, computed independently of the fit's own walk.
double PinnedRefitCost(const Family& family, const NetworkFrequencyModel& model,
                       const FrequencyData& data, const FrequencyFitResult& fit,
                       std::size_t pinned, double offset, FrequencyFitOptions options,
                       double huber_scale) {
  std::vector<double> values;
  for (const auto& p : fit.parameters) values.push_back(p.value);
  values[pinned] *= std::exp(offset);
  std::vector<std::string> names;
  std::vector<FitParameter> specs;
  for (std::size_t j = 0; j < family.specs.size(); ++j) {
    if (j == pinned) continue;
    FitParameter spec = family.specs[j];
    spec.initial = std::clamp(values[j], spec.lower, spec.upper);
    specs.push_back(spec);
    names.push_back(spec.name);
  }
  const NetworkFrequencyModel reduced(model.network(), names, model.output_name(),
                                      model.FullParameters(values));
  options.global_search = GlobalSearch::kNone;
  options.prior_weight = 0.0;
  const FrequencyFitResult refit = FitFrequencyResponse(reduced, data, specs, options);
  return PlainCost(reduced, data, refit.Values(), huber_scale);
}

struct RecoveryCase {
  std::string family;  // "model.yaml", "model_free_structure.yaml", "two_mass"
  DataKind kind;
};

class RecoveryTest : public ::testing::TestWithParam<RecoveryCase> {};

Family FamilyOf(const std::string& name) { return name == "two_mass" ? TwoMass() : Iibm(name); }

TEST_P(RecoveryTest, IdentifiableParametersWithinThreeSdOnEveryDraw) {
  const Family family = FamilyOf(GetParam().family);
  const DataKind kind = GetParam().kind;
  const NetworkFrequencyModel model = MakeModel(family);
  double worst = 0.0;
  int failures = 0;
  int alternatives = 0;  // parameters reported not identifiable for another equally good valley
  int undetermined = 0;  // wide-band parameters reported not determined locally
  int at_bound = 0;      // fits ending at_bound
  double total_time = 0.0;
  double worst_sum = 0.0;  // two-mass band: worst reported sum, error in its sd
  int num_sums = 0;
  for (int draw = 0; draw < kNumDraws; ++draw) {
    const std::uint64_t seed = 1000 + draw;
    const std::vector<double> truth = DrawTruth(family, seed);
    const FrequencyData all_data = MakeData(model, truth, kind, seed + 7);
    const FrequencyFitResult fit =
        FitFrequencyResponse(model, all_data, family.specs, OptionsFor(kind));
    // With outliers the fit rejects them (the robust fit first) and reports the plain fit of the
    // other points: exactly the generated outliers, at their frequencies. The verdict checks
    // recompute the reported fit's own cost: on the points it kept, without a loss.
    FrequencyData data = all_data;
    if (kind == DataKind::kOutliers) {
      EXPECT_EQ(fit.outliers.size(), static_cast<std::size_t>(kNumOutliers))
          << family.name << " draw " << draw << ": " << fit.summary.message;
      for (int o = 0; o < kNumOutliers && o < static_cast<int>(fit.outliers.size()); ++o) {
        EXPECT_EQ(fit.outliers[o].omega_rad_s,
                  all_data.omega_rad_s[(2 * o + 1) * all_data.size() / (2 * kNumOutliers)])
            << family.name << " draw " << draw;
      }
      std::vector<double> omega;
      std::vector<std::complex<double>> response;
      for (std::size_t k = 0; k < all_data.size(); ++k) {
        bool rejected = false;
        for (const auto& r : fit.outliers) rejected = rejected || r.omega_rad_s == all_data.omega_rad_s[k];
        if (rejected) continue;
        omega.push_back(all_data.omega_rad_s[k]);
        response.push_back(all_data.response[k]);
      }
      data = MakeFrequencyData(omega, response);
    }
    const double huber = kind == DataKind::kOutliers && fit.outliers.empty()
                             ? OptionsFor(kind).loss_scale
                             : 0.0;
    total_time += fit.summary.total_time_s;
    // Where the truth lies in the fit's likelihood-ratio set (for the messages): cost at the
    // truth minus the fit's, in profile levels (1: the edge of the 3-sd set).
    const double truth_levels =
        (PlainCost(model, data, truth, huber) - PlainCost(model, data, fit.Values(), huber)) /
        (0.5 * kSigmaMultiple * kSigmaMultiple * fit.residual_variance);
    const std::string context = family.name + " " + Name(kind) + " draw " +
                                std::to_string(draw) + " (truth at " +
                                std::to_string(truth_levels) + " profile levels): " +
                                Describe(fit, truth);
    bool ok = fit.status == FitStatus::kOk;
    if (fit.status == FitStatus::kAtBound) {
      // A verdict, checked: the data prefer the bound, or cannot exclude it (the fit at the
      // bound is not worse than the truth by more than the profile level), so the search did
      // not stop short of a better interior minimum.
      const double level = 0.5 * kSigmaMultiple * kSigmaMultiple * fit.residual_variance;
      const double truth_cost = PlainCost(model, data, truth, huber);
      const double fit_cost = PlainCost(model, data, fit.Values(), huber);
      EXPECT_LE(fit_cost, truth_cost + kAlternativeTolerance * level) << context;
      ok = fit_cost <= truth_cost + kAlternativeTolerance * level;
      ++at_bound;
    } else {
      EXPECT_EQ(fit.status, FitStatus::kOk) << context;
    }
    for (std::size_t i = 0; i < fit.parameters.size(); ++i) {
      const FittedParameter& p = fit.parameters[i];
      if (!p.identifiable) continue;
      const double error_in_sd = std::abs(std::log(p.value / truth[i])) / p.theta_sd;
      worst = std::max(worst, error_in_sd);
      if (error_in_sd > kSigmaMultiple) ok = false;
      EXPECT_LE(error_in_sd, kSigmaMultiple) << p.name << " in " << context;
    }
    if (kind == DataKind::kBand && family.name == "two_mass_belt_drive") {
      // The band fixes the reflected inertia and the total friction: each sum it reports is
      // within kSigmaMultiple sd of the truth's, and no combination is a product (J_m * M_L^0.5
      // was formed before from a direction mixed with k_belt) or involves the belt.
      std::map<std::string, double> truth_of;
      for (std::size_t i = 0; i < family.specs.size(); ++i) truth_of[family.specs[i].name] = truth[i];
      for (const auto& c : fit.combinations) {
        EXPECT_EQ(c.form, DeterminedCombination::Form::kSum) << c.expression << " in " << context;
        double value = 0.0;
        for (std::size_t m = 0; m < c.parameters.size(); ++m) {
          EXPECT_NE(c.parameters[m], "k_belt") << c.expression << " in " << context;
          EXPECT_NE(c.parameters[m], "c_belt") << c.expression << " in " << context;
          value += c.coefficients[m] * truth_of[c.parameters[m]];
        }
        if (c.form != DeterminedCombination::Form::kSum) continue;
        const double error_in_sd = std::abs(c.value - value) / c.sd;
        worst_sum = std::max(worst_sum, error_in_sd);
        ++num_sums;
        EXPECT_LE(error_in_sd, kSigmaMultiple) << c.expression << " truth " << value << " in "
                                               << context;
        if (error_in_sd > kSigmaMultiple) ok = false;
      }
    }
    if (kind == DataKind::kBand) {
      for (const std::string& name : family.band_undetermined) {
        for (const auto& p : fit.parameters) {
          if (p.name == name) {
            EXPECT_FALSE(p.identifiable) << name << " in " << context;
            if (p.identifiable) ok = false;
          }
        }
      }
    } else {
      // The wide band determines every parameter of both families, except where the verdict
      // says the data cannot tell two valleys apart; that verdict is checked independently:
      // the response at the alternative value (others at the fit) fits the data within the
      // profile level, and the two values are more than two point spacings apart.
      const double fit_cost = PlainCost(model, data, fit.Values(), huber);
      for (std::size_t i = 0; i < fit.parameters.size(); ++i) {
        const FittedParameter& p = fit.parameters[i];
        if (p.identifiable || p.at_bound) continue;
        if (!std::isfinite(p.alternative_value)) {
          // Not determined locally (e.g. the damping of a mode narrower than the point
          // spacing): a step of kUndeterminedStep along its undetermined direction leaves the
          // fit within the profile level.
          bool verdict = false;
          for (const auto& d : fit.directions) {
            if (d.determined || std::abs(d.direction[i]) < 0.1) continue;
            std::vector<double> values;
            for (std::size_t j = 0; j < fit.parameters.size(); ++j) {
              values.push_back(fit.parameters[j].value *
                               std::exp(kUndeterminedStep * d.direction[j]));
            }
            const double change = PlainCost(model, data, values, huber) - fit_cost;
            const double level = 0.5 * kSigmaMultiple * kSigmaMultiple * fit.residual_variance;
            // ... or (noise-free data) moves the response by less than the fit's
            // minimum_rms_sensitivity per e-fold.
            const double rms_change =
                std::sqrt(2.0 * std::max(0.0, change) / fit.num_residuals) / kUndeterminedStep;
            verdict = change <= kAlternativeTolerance * level ||
                      rms_change <= kAlternativeTolerance * FrequencyFitOptions().minimum_rms_sensitivity;
            if (!verdict) {
              // ... or a profile along it: its largest member pinned kUndeterminedStep along the
              // direction, the others re-fitted (the fit's confirmation re-fits the other
              // directions; the straight step leaves the curved null set of a sum such as
              // b_m + r^2 b_L), within the profile level on one side at least.
              std::size_t largest = 0;
              for (std::size_t j = 0; j < d.direction.size(); ++j) {
                if (std::abs(d.direction[j]) > std::abs(d.direction[largest])) largest = j;
              }
              for (const double sign : {-1.0, 1.0}) {
                const double refit_change =
                    PinnedRefitCost(family, model, data, fit, largest,
                                    sign * kUndeterminedStep * d.direction[largest],
                                    OptionsFor(kind), huber) -
                    fit_cost;
                verdict = verdict || refit_change <= kAlternativeTolerance * level;
              }
            }
            EXPECT_TRUE(verdict) << p.name << " along " << d.description << ": cost change "
                                 << change << ", RMS " << rms_change << " in " << context;
          }
          if (!verdict && std::isfinite(p.profile_theta_sd) &&
              p.profile_theta_sd > FrequencyFitOptions().maximum_determined_sd) {
            // Not determined by its profile (the others re-fitted) being wider than
            // maximum_determined_sd: checked by an independent re-fit with the parameter pinned
            // at profile_level * maximum_determined_sd from the fit, on either side.
            const double offset = FrequencyFitOptions().profile_level *
                                  FrequencyFitOptions().maximum_determined_sd;
            for (const double sign : {-1.0, 1.0}) {
              const double change =
                  PinnedRefitCost(family, model, data, fit, i, sign * offset, OptionsFor(kind),
                                  huber) -
                  fit_cost;
              const double level = 0.5 * kSigmaMultiple * kSigmaMultiple * fit.residual_variance;
              verdict = verdict || change <= kAlternativeTolerance * level;
            }
          }
          EXPECT_TRUE(verdict) << p.name << " not identifiable without a reason in " << context;
          if (!verdict) ok = false;
          ++undetermined;
          continue;
        }
        ++alternatives;
        std::vector<double> values;
        for (const auto& q : fit.parameters) values.push_back(q.value);
        values[i] = p.alternative_value;
        const double change = PlainCost(model, data, values, huber) - fit_cost;
        const double level = 0.5 * kSigmaMultiple * kSigmaMultiple * fit.residual_variance;
        EXPECT_LE(change, kAlternativeTolerance * level) << p.name << " in " << context;
        EXPECT_GT(std::abs(std::log(p.alternative_value / p.value)),
                  2.0 * std::log(500.0 / 0.1) / (kWidePoints - 1))
            << p.name << " in " << context;
        if (change > kAlternativeTolerance * level) ok = false;
      }
    }
    if (!ok) ++failures;
  }
  // Statistics for the report (the assertions above are what fails the test).
  std::cout << "[stats] " << family.name << " " << Name(kind) << ": " << kNumDraws
            << " draws, worst error " << worst << " sd, failures " << failures
            << ", not identifiable: other valley " << alternatives << ", locally "
            << undetermined << ", at_bound " << at_bound << ", mean fit time "
            << 1e3 * total_time / kNumDraws << " ms";
  if (num_sums > 0) std::cout << ", " << num_sums << " sums, worst " << worst_sum << " sd";
  std::cout << "\n";
}

std::string CaseName(const ::testing::TestParamInfo<RecoveryCase>& param_info) {
  const RecoveryCase& c = param_info.param;
  return c.family.substr(0, c.family.find('.')) + "_" + Name(c.kind);
}

// Cases that pass on every draw (CI). Measured (release build, shared 2-core machine under load,
// with the re-fitted profile check): worst error 2.67e-5 sd (grounded, clean), 2.68 sd
// (grounded, 2 % noise), 1.83 sd (grounded, outliers), 2.62 sd (grounded, 0.1-6 Hz), 2.71 sd
// (free structure, 2 % noise), 2.51 sd (free structure, 0.1-6 Hz); K_b reported not
// identifiable for another equally good valley on 2/20 (grounded, noise), 5/20 (grounded,
// outliers) and 4/20 (free, noise) draws, each verdict checked above; 0.9-2 s per wide-band
// fit, 0.3 s per band fit. Two-mass drive with 2 % noise: worst 1.99 sd, with outliers 1.83 sd,
// no draw at_bound (9/20 and 8/20 before the undetermined directions were confirmed with the
// others re-fitted: a friction of b_m + r^2 b_L then sat at its bound); the friction split is
// reported undetermined (54 and 57 parameter verdicts), each checked above by a straight step
// or a pinned re-fit. Two-mass drive 0.1-6 Hz: no parameter is determined on its own (the band
// fixes only the sums), k_belt and c_belt flagged on every draw, 4/20 at_bound; 26 reported
// sums (J_m + r^2 M_L, b_m + r^2 b_L), worst 2.03 sd from the truth's, no product and no belt
// parameter in any combination; it failed on 9/20 draws before (k_belt "determined" through a
// one-sided wall, sds of e^30 leaking from undetermined directions into "determined"
// parameters, and 5 final polishes stopped at 200 iterations creeping along the curved null
// set of the inertia sum).
INSTANTIATE_TEST_SUITE_P(Acceptance, RecoveryTest,
                         ::testing::Values(RecoveryCase{"model.yaml", DataKind::kClean},
                                           RecoveryCase{"model.yaml", DataKind::kNoise},
                                           RecoveryCase{"model.yaml", DataKind::kOutliers},
                                           RecoveryCase{"model.yaml", DataKind::kBand},
                                           RecoveryCase{"model_free_structure.yaml", DataKind::kClean},
                                           RecoveryCase{"model_free_structure.yaml", DataKind::kNoise},
                                           RecoveryCase{"model_free_structure.yaml", DataKind::kOutliers},
                                           RecoveryCase{"model_free_structure.yaml", DataKind::kBand},
                                           RecoveryCase{"two_mass", DataKind::kClean},
                                           RecoveryCase{"two_mass", DataKind::kNoise},
                                           RecoveryCase{"two_mass", DataKind::kOutliers},
                                           RecoveryCase{"two_mass", DataKind::kBand}),
                         CaseName);

// Free structure with outliers (enabled with outlier rejection; FrequencyFitOptions::
// outlier_threshold): with the Huber fit alone it failed on 1/20 draws (draw 13, K_b 7.7 sd:
// the truth outside the Huber likelihood-ratio set, whose fixed scale down-weights good points
// and keeps a linear pull of the outliers). Now the 4 outliers are found on every draw of the
// three families (robust z 50-65, no good point rejected) and the plain fit of the other points
// is reported: worst 2.69 sd (free), 2.60 sd (grounded), 2.09 sd (two-mass); draw 13 1.1 sd.

// Removes the line containing `needle` (a whole YAML line) from `text`.
std::string WithoutLine(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) throw std::runtime_error("no line with " + needle);
  const std::size_t begin = text.rfind('\n', at) + 1;
  const std::size_t end = text.find('\n', at);
  return text.substr(0, begin) + text.substr(end + 1);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

struct WrongModelCase {
  std::string truth_family;  // generates the data
  std::string fitted;        // "model.yaml", "model_free_structure.yaml", "missing_damper", ...
};
class WrongModelTest : public ::testing::TestWithParam<WrongModelCase> {};

TEST_P(WrongModelTest, EndsFitInadequateOnEveryDraw) {
  const Family truth_family = FamilyOf(GetParam().truth_family);
  const NetworkFrequencyModel truth_model = MakeModel(truth_family);
  Family fitted = truth_family;
  std::string yaml;
  if (GetParam().fitted == "missing_damper" && truth_family.name == "two_mass_belt_drive") {
    // The belt's internal damping left out: the lightly damped belt mode becomes undamped.
    yaml = WithoutLine(WithoutLine(ReadText(truth_family.model_file), "c_belt: {value"),
                       "name: belt_damping");
    std::erase_if(fitted.specs, [](const FitParameter& p) { return p.name == "c_belt"; });
  } else if (GetParam().fitted == "missing_frictions") {
    // Two-mass drive without its bearing frictions (motor b_m and load guide b_L): the damper the
    // wide band determines is their sum b_m + r^2 b_L (it sets the rigid-body pole, ~0.45 rad/s,
    // below the lowest point). Either one alone is no wrong model the data can show: the other
    // takes over the sum and the split is undetermined (measured: without b_L 0 / 20
    // fit_inadequate, without b_m 1 / 20, both fits within the noise).
    yaml = ReadText(truth_family.model_file);
    for (const auto& [name, element] : {std::pair<std::string, std::string>{"b_L", "load_guide"},
                                        std::pair<std::string, std::string>{"b_m", "motor_bearing"}}) {
      yaml = WithoutLine(WithoutLine(yaml, name + ": {value"), "name: " + element);
      // A copy to capture: clang before 16 cannot capture a structured binding.
      const std::string removed = name;
      std::erase_if(fitted.specs, [&](const FitParameter& p) { return p.name == removed; });
    }
  } else if (GetParam().fitted == "missing_damper") {
    // The linear bearing's friction b_f left out: the carriage no longer drags the structure.
    yaml = WithoutLine(WithoutLine(ReadText(truth_family.model_file), "b_f: {value"),
                       "name: linear_bearing");
    std::erase_if(fitted.specs, [](const FitParameter& p) { return p.name == "b_f"; });
  } else {
    fitted = Iibm(GetParam().fitted);
  }
  const NetworkFrequencyModel model = MakeModel(fitted, yaml);
  int inadequate = 0;
  for (int draw = 0; draw < kNumDraws; ++draw) {
    const std::uint64_t seed = 2000 + draw;
    const std::vector<double> truth = DrawTruth(truth_family, seed);
    // 0.5 % noise (a good analyzer's averaged sweep): at 2 % some draws of the grounded /
    // floating pair differ from the truth by less than the noise can show.
    const FrequencyData data = testing::MakeSyntheticData(
        truth_model, truth, testing::LogSpacedOmega(0.1, 500, kWidePoints),
        kWrongModelNoiseFraction, 0, seed + 7);
    const FrequencyFitResult fit = FitFrequencyResponse(model, data, fitted.specs);
    EXPECT_EQ(fit.status, FitStatus::kFitInadequate)
        << fitted.name << " fitted to " << truth_family.name << " data, draw " << draw << ": "
        << Describe(fit, truth);
    if (fit.status == FitStatus::kFitInadequate) ++inadequate;
    if (GetParam().fitted == "missing_frictions") {
      // Where: the missing friction moves the rigid-body pole, so the first disagreement band
      // starts at the lowest point and is mainly phase (draw 0: 0.1-7.6 Hz, 10.3 deg RMS).
      ASSERT_FALSE(fit.adequacy.bands.empty()) << fit.adequacy.description;
      EXPECT_LE(fit.adequacy.bands.front().low_hz, 1.0) << fit.adequacy.bands.front().description;
      EXPECT_GT(fit.adequacy.bands.front().mean_square_phase,
                fit.adequacy.bands.front().mean_square_magnitude)
          << fit.adequacy.bands.front().description;
    }
    if (draw == 0) {
      std::cout << "[verdict] " << GetParam().fitted << " on " << truth_family.name
                << " data: " << fit.adequacy.description << "\n";
      for (const auto& band : fit.adequacy.bands) std::cout << "    " << band.description << "\n";
    }
  }
  std::cout << "[stats] wrong model " << GetParam().fitted << " on " << truth_family.name
            << " data: " << inadequate << " / " << kNumDraws << " fit_inadequate\n";
}

std::string WrongCaseName(const ::testing::TestParamInfo<WrongModelCase>& param_info) {
  const WrongModelCase& c = param_info.param;
  return c.truth_family.substr(0, c.truth_family.find('.')) + "_data_" +
         c.fitted.substr(0, c.fitted.find('.'));
}

INSTANTIATE_TEST_SUITE_P(
    Models, WrongModelTest,
    ::testing::Values(WrongModelCase{"model.yaml", "model_free_structure.yaml"},
                      WrongModelCase{"model_free_structure.yaml", "model.yaml"},
                      WrongModelCase{"model.yaml", "missing_damper"},
                      WrongModelCase{"two_mass", "missing_frictions"}),
    WrongCaseName);

// The two-mass drive without its belt damper. The belt mode's damping ratio (~3.5e-4) makes the
// mode narrower than the point spacing of a 300-point sweep, so the undamped model misfits only
// the one or two points either side of the belt antiresonance and resonance, by a phase of
// ~zeta / d (d their relative distance): a window mean does not see it (9 / 20 fit_inadequate
// with the window and global tests alone), the per-feature damping score does (18 / 20 with
// FrequencyFitOptions::resonance_test_level; the other two draws score 10.9 and 6.5 against a
// limit of 16.4, and on the second the full model's likelihood ratio cannot exclude the
// undamped one). Demanding fit_inadequate on every draw would still demand a false verdict on
// draws like that one. What the verdicts must get right, on every draw:
//   (a) when leaving the damper out changes the response by more than the noise can hide
//       (the noise-free response of the best undamped model against the truth's, in noise
//       units: a window of adequacy_window points with mean square above twice
//       local_adequacy_threshold, or an overall mean square above twice the global limit's
//       excess), or when the likelihood ratio of the full model against the undamped one
//       (2 x cost difference / residual variance, chi-square(1) for a nested model) exceeds
//       twice the damping score's limit, the undamped fit ends fit_inadequate;
//   (b) when the data cannot exclude the undamped model (its cost within the profile level of
//       the full model's: c_belt -> 0 is inside the full model's likelihood-ratio set), the
//       full model reports c_belt not identifiable (or at its lower bound), never "determined".
// Between (a) and (b) (a damper the likelihood ratio sees, but not by twice the limit) neither
// verdict is forced; such draws are counted.
constexpr double kDamperMattersFactor = 2.0;  // margin of (a) over the adequacy thresholds

TEST(MissingBeltDamperTest, InadequateWhenTheDamperMattersOtherwiseDampingNotDetermined) {
  const Family truth_family = TwoMass();
  const NetworkFrequencyModel truth_model = MakeModel(truth_family);
  Family fitted = truth_family;
  const std::string yaml = WithoutLine(
      WithoutLine(ReadText(truth_family.model_file), "c_belt: {value"), "name: belt_damping");
  std::erase_if(fitted.specs, [](const FitParameter& p) { return p.name == "c_belt"; });
  const NetworkFrequencyModel model = MakeModel(fitted, yaml);
  const FrequencyFitOptions options;
  const int c_belt = 3;  // index of c_belt in TwoMass().specs
  ASSERT_EQ(truth_family.specs[c_belt].name, "c_belt");
  int inadequate = 0, matters = 0, not_excluded = 0, neither = 0;
  double largest_window = 0.0;
  for (int draw = 0; draw < kNumDraws; ++draw) {
    const std::uint64_t seed = 2000 + draw;
    const std::vector<double> truth = DrawTruth(truth_family, seed);
    const std::vector<double> omega = testing::LogSpacedOmega(0.1, 500, kWidePoints);
    const FrequencyData data =
        testing::MakeSyntheticData(truth_model, truth, omega, kWrongModelNoiseFraction, 0, seed + 7);
    const FrequencyFitResult fit = FitFrequencyResponse(model, data, fitted.specs, options);
    const FrequencyFitResult full = FitFrequencyResponse(truth_model, data, truth_family.specs, options);
    std::vector<double> fitted_values;
    for (const auto& p : fit.parameters) fitted_values.push_back(p.value);
    // The damper's effect: best undamped response against the noise-free truth, in noise units
    // (per point the mean of the squared log-magnitude and phase differences, as the adequacy
    // test averages them).
    const auto h_fit = model.Evaluate(fitted_values, omega);
    const auto h_truth = truth_model.Evaluate(truth, omega);
    std::vector<double> z2;
    for (std::size_t k = 0; k < omega.size(); ++k) {
      const std::complex<double> q = std::complex<double>(h_fit[k].re, h_fit[k].im) /
                                     std::complex<double>(h_truth[k].re, h_truth[k].im);
      const double m = std::log(std::abs(q)) / kWrongModelNoiseFraction;
      const double a = std::arg(q) / kWrongModelNoiseFraction;
      z2.push_back(0.5 * (m * m + a * a));
    }
    double total = 0.0, window = 0.0;
    const int w = options.adequacy_window;
    for (double z : z2) total += z;
    for (std::size_t k = 0; k + w <= z2.size(); ++k) {
      double sum = 0.0;
      for (int j = 0; j < w; ++j) sum += z2[k + j];
      window = std::max(window, sum / w);
    }
    largest_window = std::max(largest_window, window);
    const double n = static_cast<double>(omega.size());
    const double global_limit = 1.0 + 8.0 / std::sqrt(n);  // the default adequacy_threshold
    bool damper_matters = window > kDamperMattersFactor * options.local_adequacy_threshold ||
                          total / n > kDamperMattersFactor * (global_limit - 1.0);
    // Likelihood ratio of the two fits (plain cost, no loss), against the full fit's profile level.
    const double level =
        0.5 * options.profile_level * options.profile_level * full.residual_variance;
    const double ratio = PlainCost(model, data, fitted_values) -
                         PlainCost(truth_model, data, full.Values());
    const bool excluded = ratio > level;
    const double likelihood_ratio = 2.0 * ratio / full.residual_variance;
    ASSERT_GT(fit.adequacy.feature_score_limit, 0.0) << "no narrow feature tested, draw " << draw;
    damper_matters = damper_matters ||
                     likelihood_ratio > kDamperMattersFactor * fit.adequacy.feature_score_limit;
    const FittedParameter& damping = full.parameters[c_belt];
    const std::string context = "draw " + std::to_string(draw) + ": damper effect worst window " +
                                std::to_string(window) + ", mean " + std::to_string(total / n) +
                                "; cost ratio " + std::to_string(ratio) + " (level " +
                                std::to_string(level) + ")\n undamped: " + Describe(fit, truth) +
                                " full: " + Describe(full, truth);
    if (fit.status == FitStatus::kFitInadequate) ++inadequate;
    // The full (right) model on the same data: no false verdict from the damping score.
    EXPECT_NE(full.status, FitStatus::kFitInadequate) << context;
    if (damper_matters) {
      ++matters;
      EXPECT_EQ(fit.status, FitStatus::kFitInadequate) << context;
    }
    if (!excluded) {
      ++not_excluded;
      EXPECT_TRUE(!damping.identifiable || damping.at_bound) << context;
    }
    if (!damper_matters && excluded) ++neither;
    std::cout << "[draw] " << draw << " " << ToString(fit.status) << " damping score "
              << fit.adequacy.worst_feature_score << " at " << fit.adequacy.worst_feature_hz
              << " Hz (limit " << fit.adequacy.feature_score_limit << "), likelihood ratio "
              << likelihood_ratio << ", window " << window
              << " mean " << total / n << " ratio " << ratio << " level " << level << " c_belt "
              << (damping.identifiable ? "determined" : "not identifiable")
              << (damping.at_bound ? " at bound" : "") << " rel sd " << damping.theta_sd
              << "; full model's damping score " << full.adequacy.worst_feature_score << "\n";
  }
  // The seeded draws exercise both verdicts (a test that cannot fail on its main claim is none).
  EXPECT_GT(matters, 0);
  EXPECT_GT(not_excluded, 0);
  std::cout << "[stats] missing belt damper on two_mass_belt_drive data: " << inadequate << " / "
            << kNumDraws << " fit_inadequate; damper matters beyond the noise on " << matters
            << " (largest window " << largest_window << "), undamped model not excluded on "
            << not_excluded << ", neither on " << neither << "\n";
}

}  // namespace
}  // namespace frlq
