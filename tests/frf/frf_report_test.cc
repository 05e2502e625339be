// The report of `frlq frf`: Bode curves against an analytic case (a third-order lag, whose
// unwrapped phase -3 atan(f / fc) passes -180 deg without a jump), the confidence band as a
// property over random discs (every response inside the disc lies inside the band), the page's
// plots, and RunFrf writing report.html beside frf.csv in its result folder (a failing run leaves
// the previous result as it was).
#include "frf/frf_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>
#include <unistd.h>

#include "core/input_error.h"
#include "core/result_directory.h"
#include "frf/excitation.h"
#include "frf/experiment.h"
#include "frf/frf_config.h"

namespace frlq::frf {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

FrfEstimate ThirdOrderLag(int points, double ci_radius_fraction) {
  FrfEstimate e;
  e.estimator = FrfEstimator::kH1;
  e.frequency_hz.resize(points);
  e.response.resize(points);
  e.coherence = Eigen::VectorXd::Constant(points, 0.99);
  e.sd.resize(points);
  e.ci_radius.resize(points);
  for (int i = 0; i < points; ++i) {
    const double f = std::pow(10.0, -2.0 + 4.0 * i / (points - 1));  // 0.01 .. 100 Hz, fc = 1 Hz
    e.frequency_hz[i] = f;
    e.response[i] = std::pow(Complex(1.0, f), -3);
    e.ci_radius[i] = ci_radius_fraction * std::abs(e.response[i]);
    e.sd[i] = e.ci_radius[i] / 2.0;
  }
  return e;
}

TEST(FrfReportTest, BodeCurvesOfAThirdOrderLagMatchTheAnalyticMagnitudeAndUnwrappedPhase) {
  constexpr double kTolerance = 1e-10;  // dB and deg; rounding only
  const FrfEstimate e = ThirdOrderLag(200, 0.1);
  const FrfBodeCurves c = ComputeFrfBodeCurves(e);
  ASSERT_EQ(c.phase_deg.size(), 200u);
  for (int i = 0; i < 200; ++i) {
    const double f = e.frequency_hz[i];
    EXPECT_NEAR(c.magnitude_db[i], -30.0 * std::log10(1.0 + f * f), kTolerance) << f;
    EXPECT_NEAR(c.phase_deg[i], -3.0 * std::atan(f) * 180.0 / kPi, kTolerance) << f;
    EXPECT_NEAR(c.magnitude_upper_db[i] - c.magnitude_db[i], 20.0 * std::log10(1.1), kTolerance);
    EXPECT_NEAR(c.magnitude_lower_db[i] - c.magnitude_db[i], 20.0 * std::log10(0.9), kTolerance);
    EXPECT_NEAR(c.phase_upper_deg[i] - c.phase_deg[i], std::asin(0.1) * 180.0 / kPi, kTolerance);
  }
  EXPECT_LT(c.phase_deg.back(), -260.0);  // unwrapped past -180
}

TEST(FrfReportTest, EveryResponseInsideTheDiscLiesInsideTheBandOverRandomDraws) {
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int gaps = 0;
  for (int draw = 0; draw < 20; ++draw) {
    FrfEstimate e;
    const int n = 50;
    e.frequency_hz = Eigen::VectorXd::LinSpaced(n, 1.0, 50.0);
    e.response.resize(n);
    e.ci_radius.resize(n);
    e.coherence = Eigen::VectorXd::Ones(n);
    for (int i = 0; i < n; ++i) {
      // Slowly turning phase so unwrapping is unambiguous; random modulus and radius, some
      // radii larger than the modulus (the disc contains 0: a gap).
      e.response[i] = std::polar(std::pow(10.0, 4.0 * unit(rng) - 2.0), -0.1 * i + 0.5 * (unit(rng) - 0.5));
      e.ci_radius[i] = 1.2 * unit(rng) * std::abs(e.response[i]);
    }
    const FrfBodeCurves c = ComputeFrfBodeCurves(e);
    for (int i = 0; i < n; ++i) {
      const double r = e.ci_radius[i];
      if (r >= std::abs(e.response[i])) {
        EXPECT_TRUE(std::isnan(c.magnitude_lower_db[i]) && std::isnan(c.phase_lower_deg[i]));
        ++gaps;
        continue;
      }
      for (int k = 0; k < 20; ++k) {
        const Complex h = e.response[i] + std::polar(r * std::sqrt(unit(rng)), 2.0 * kPi * unit(rng));
        const double db = 20.0 * std::log10(std::abs(h));
        // The phase of h on the estimate's branch: arg(h / H) is within asin(r/|H|) < 90 deg.
        const double deg = c.phase_deg[i] + std::arg(h / e.response[i]) * 180.0 / kPi;
        EXPECT_LE(db, c.magnitude_upper_db[i] + 1e-12);
        EXPECT_GE(db, c.magnitude_lower_db[i] - 1e-12);
        EXPECT_LE(deg, c.phase_upper_deg[i] + 1e-12);
        EXPECT_GE(deg, c.phase_lower_deg[i] - 1e-12);
      }
      if (i > 0) EXPECT_LT(std::abs(c.phase_deg[i] - c.phase_deg[i - 1]), 180.0);
    }
  }
  EXPECT_GT(gaps, 0);  // the case was exercised
}

TEST(FrfReportTest, PageHasTheBodeCoherenceAndLevelPlotsWithUnits) {
  FrfEstimate e = ThirdOrderLag(40, 0.05);
  FrfReportInputs in;
  in.input_label = "command";
  in.output_label = "motor_position_m";
  const std::string welch = RenderFrfReport(e, in);
  for (const char* expected :
       {"Magnitude", "Phase (unwrapped)", "Coherence", "frequency [Hz]",
        "magnitude [dB re 1 motor_position_m per command]", "phase [deg]", "coherence gamma^2 [-]",
        "estimate |H|", "estimate arg H", "95 % confidence", "frlq-chart"}) {
    EXPECT_NE(welch.find(expected), std::string::npos) << expected;
  }
  EXPECT_EQ(welch.find("Noise and nonlinear distortion"), std::string::npos);
  e.estimator = FrfEstimator::kPeriodic;
  e.noise_sd = e.sd;
  e.nonlinear_sd = Eigen::VectorXd::Zero(e.size());
  const std::string periodic = RenderFrfReport(e, in);
  EXPECT_NE(periodic.find("Noise and nonlinear distortion"), std::string::npos);
  EXPECT_NE(periodic.find("nonlinear distortion sd"), std::string::npos);
  EXPECT_THROW(RenderFrfReport(FrfEstimate{}, in), ContractError);
}

std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(FrfReportTest, RunFrfWritesTheReportBesideTheCsvAndAFailedRunKeepsThePreviousResult) {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("frlq_frf_report_test_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  // A first-order lag logged open loop under a periodic multisine, 4 periods, output noise.
  const StateSpace plant = MakeStateSpace(Eigen::MatrixXd::Constant(1, 1, -20.0), Eigen::MatrixXd::Constant(1, 1, 20.0),
                                          Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1));
  MultisineOptions m;
  m.sample_rate_hz = 1000.0;
  m.period_samples = 1024;
  m.band_min_hz = 1.0;
  m.band_max_hz = 100.0;
  m.points_per_decade = 10;
  const Excitation x = MakeMultisine(m, 1.0, 4);
  ExperimentOptions o;
  o.logged_outputs = {0};
  o.noise_sd = {1e-3};
  o.quantization_step = {0.0};
  o.seed = 3;
  const ExperimentLog log = SimulateExperiment(plant, x.samples, o);
  {
    std::ofstream f(root / "log.csv");
    f << std::setprecision(17) << "time_s,excitation,command,y\n";
    for (Eigen::Index k = 0; k < log.command.size(); ++k) {
      f << log.time_s[k] << "," << log.excitation[k] << "," << log.command[k] << "," << log.outputs(k, 0) << "\n";
    }
  }
  const auto write_config = [&](const std::string& band) {
    std::ofstream f(root / "frf.yaml");
    f << "output_directory: " << (root / "out").string() << "\nlogs: [" << (root / "log.csv").string()
      << "]\ncolumns: {time: time_s, reference: excitation, input: command, output: y}\n"
      << "method: periodic\nperiodic: {period_samples: 1024, transient_periods: 1}\nband_hz: " << band << "\n";
  };
  write_config("[0.5, 200]");
  const FrfOutcome first = RunFrf(LoadFrfConfig((root / "frf.yaml").string()), "frlq frf test");
  ASSERT_EQ(first.estimate.status, FrfStatus::kOk);
  ASSERT_TRUE(fs::exists(root / "out" / "frf.csv"));
  ASSERT_TRUE(fs::exists(root / "out" / "report.html"));
  const std::string html = ReadAll(root / "out" / "report.html");
  for (const char* expected : {"Magnitude", "Phase (unwrapped)", "Coherence", "frequency [Hz]",
                               "magnitude [dB re 1 y per command]", "Noise and nonlinear distortion",
                               "data-charts-expected"}) {
    EXPECT_NE(html.find(expected), std::string::npos) << expected;
  }
  // A band with no estimated frequency: InputError after the logs are read; nothing changes.
  write_config("[300, 400]");
  EXPECT_THROW(RunFrf(LoadFrfConfig((root / "frf.yaml").string()), "frlq frf test"), InputError);
  EXPECT_EQ(ReadAll(root / "out" / "report.html"), html);
  for (const auto& entry : fs::directory_iterator(root)) {  // no staging folder left behind
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  }
  fs::remove_all(root);
}

}  // namespace
}  // namespace frlq::frf
