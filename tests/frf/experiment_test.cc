// The simulated experiment and the estimators together, on the 13-state IIBM model in closed loop
// (the acceptance case of issue 14): the periodic estimate from the simulated log must match the
// exact FRF of the zero-order-hold sampled plant, C (zI - Ad)^-1 Bd with z = exp(i 2 pi f / fs)
// (analytic oracle), within its confidence discs at about the stated rate over seeds; the
// direct estimate on a noisy closed-loop log is biased while the indirect is not.
#include "frf/experiment.h"

#include <gtest/gtest.h>

#include <iostream>

#include "frf/excitation.h"
#include "frf/frf_estimate.h"
#include "linear/discretization.h"
#include "model/problem.h"
#include "testing/iibm.h"

namespace frlq::frf {
namespace {

using Complex = std::complex<double>;

Complex SampledResponse(const StateSpace& d, Eigen::Index out, Eigen::Index in, double f, double fs) {
  const Complex z = std::polar(1.0, 2.0 * std::acos(-1.0) * f / fs);
  const Eigen::Index n = d.num_states();
  const Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(n, n) - d.A.cast<Complex>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(d.B.col(in).cast<Complex>());
  return (d.C.row(out).cast<Complex>() * x)(0) + d.D(out, in);
}

struct ExperimentSetup {
  StateSpace plant;
  ExperimentOptions options;
  Excitation excitation;
};

ExperimentSetup IibmClosedLoop(double noise_m, std::uint64_t seed) {
  const Problem problem = testing::LoadIibmProblem();
  ExperimentSetup s;
  s.plant = problem.truth.AssembleStateSpace();
  s.options.sample_rate_hz = 1000.0;
  s.options.input = s.plant.InputIndex(problem.spec.signals.command_input);
  s.options.logged_outputs = {s.plant.OutputIndex(problem.spec.signals.position_output),
                              s.plant.OutputIndex(problem.spec.signals.velocity_output),
                              s.plant.OutputIndex("motor_position_m")};
  s.options.noise_sd = {noise_m, noise_m > 0.0 ? 1e-4 : 0.0, noise_m};
  s.options.quantization_step = {0.0, 0.0, 0.0};
  s.options.closed_loop = true;
  s.options.kp_per_m = 18.76;  // results/tune_iibm_pd
  s.options.kd_per_m_s = 0.01;
  s.options.seed = seed;
  // The structure modes (damping ratio ~5e-4) ring for minutes from rest: start periodic.
  s.options.steady_state_period_samples = 4096;
  MultisineOptions m;
  m.sample_rate_hz = 1000.0;
  m.period_samples = 4096;
  m.band_min_hz = 0.5;
  m.band_max_hz = 100.0;
  m.points_per_decade = 15;
  m.crest_iterations = 20;
  s.excitation = MakeMultisine(m, 3.0, 6);
  return s;
}

TEST(ExperimentTest, IibmClosedLoopPeriodicEstimateMatchesTheSampledPlantWithinItsDiscs) {
  long inside = 0, total = 0;
  double worst_noise_free = 0.0;
  for (int seed = 0; seed < 20; ++seed) {
    ExperimentSetup s = IibmClosedLoop(seed == 0 ? 0.0 : 2e-6, seed);
    ASSERT_LT(ClosedLoopSpectralRadius(s.plant, s.options), 1.0);
    const ExperimentLog log = SimulateExperiment(s.plant, s.excitation.samples, s.options);
    EXPECT_EQ(log.saturated_samples, 0);
    PeriodicOptions o;
    o.sample_rate_hz = 1000.0;
    o.period_samples = 4096;
    o.transient_periods = 0;
    o.excited_bins = s.excitation.excited_bins;
    const FrfEstimate e = EstimateFrfPeriodic({{log.command, log.outputs.col(2), log.excitation}}, o);
    const StateSpace d = DiscretizeZeroOrderHold(s.plant, 1e-3);
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      const Complex h = SampledResponse(d, s.options.logged_outputs[2], s.options.input, e.frequency_hz[i], 1000.0);
      if (seed == 0) {
        worst_noise_free = std::max(worst_noise_free, std::abs(e.response[i] - h) / std::abs(h));
      } else {
        inside += std::abs(e.response[i] - h) <= e.ci_radius[i];
        ++total;
      }
    }
  }
  const double coverage = static_cast<double>(inside) / total;
  std::cout << "IIBM closed loop: noise-free relative error " << worst_noise_free
            << "; 95 % disc coverage over 19 seeds x points: " << coverage << " (" << total << " points)\n";
  // Noise-free, two transient periods: what remains is the decay of the slowest closed-loop
  // pole over the discarded periods (~1e-6 here).
  // Noise-free from the periodic steady state: rounding only.
  EXPECT_LT(worst_noise_free, 1e-8);
  EXPECT_NEAR(coverage, 0.95, 0.03);
}

// The two-mass belt drive (problems/two_mass_belt: motor + pulley, belt spring, carriage; a
// free rigid-body integrator, so it is measured with a PD loop closed): command to
// motor encoder and to carriage scale, periodic estimate against the exact sampled plant. The
// belt mode (~90 Hz, damping ratio ~0.02) lies inside the band.
ExperimentSetup TwoMassClosedLoop(double noise_m, std::uint64_t seed) {
  const Problem problem = LoadProblem(std::string(FRLQ_SOURCE_DIR) + "/problems/two_mass_belt");
  ExperimentSetup s;
  s.plant = problem.truth.AssembleStateSpace();
  s.options.sample_rate_hz = 1000.0;
  s.options.input = s.plant.InputIndex(problem.spec.signals.command_input);
  // Logged: motor encoder and its velocity (fed back), carriage scale.
  s.options.logged_outputs = {s.plant.OutputIndex("motor_position_m"),
                              s.plant.OutputIndex("motor_velocity_m_s"),
                              s.plant.OutputIndex(problem.spec.signals.position_output)};
  s.options.noise_sd = {noise_m, noise_m > 0.0 ? 1e-4 : 0.0, noise_m};
  s.options.quantization_step = {0.0, 0.0, 0.0};
  s.options.closed_loop = true;
  s.options.position_log_index = 0;
  s.options.velocity_log_index = 1;
  // A PD on the motor encoder (collocated: a PD on the carriage scale destabilises the belt
  // mode at these gains, spectral radius 1.0017). For the rigid design model
  // 5.714 / (s (s + 1.771)): closed-loop natural frequency ~24 rad/s, damping ratio ~0.6 (not
  // tuned; any stabilizing loop does).
  s.options.kp_per_m = 100.0;
  s.options.kd_per_m_s = 5.0;
  s.options.seed = seed;
  s.options.steady_state_period_samples = 2048;
  MultisineOptions m;
  m.sample_rate_hz = 1000.0;
  m.period_samples = 2048;
  m.band_min_hz = 1.0;
  m.band_max_hz = 200.0;
  m.points_per_decade = 15;
  m.crest_iterations = 20;
  s.excitation = MakeMultisine(m, 2.0, 6);
  return s;
}

TEST(ExperimentTest, TwoMassDriveClosedLoopPeriodicEstimateMatchesTheSampledPlantWithinItsDiscs) {
  // Coverage of the 95 % discs over seeds x points x the two logged positions; the binomial
  // standard error at ~2000 points is 0.005, the tolerance allows for correlation between the
  // two outputs of one experiment.
  constexpr int kSeeds = 40;
  constexpr double kCoverageTolerance = 0.03;
  constexpr double kNoiseFreeRelativeError = 1e-8;  // rounding only (periodic steady state)
  long inside = 0, total = 0;
  double worst_noise_free = 0.0;
  for (int seed = 0; seed <= kSeeds; ++seed) {
    ExperimentSetup s = TwoMassClosedLoop(seed == 0 ? 0.0 : 1e-6, seed);
    ASSERT_LT(ClosedLoopSpectralRadius(s.plant, s.options), 1.0);
    const ExperimentLog log = SimulateExperiment(s.plant, s.excitation.samples, s.options);
    EXPECT_EQ(log.saturated_samples, 0);
    PeriodicOptions o;
    o.sample_rate_hz = 1000.0;
    o.period_samples = 2048;
    o.transient_periods = 0;
    o.excited_bins = s.excitation.excited_bins;
    const StateSpace d = DiscretizeZeroOrderHold(s.plant, 1e-3);
    for (int column : {0, 2}) {
      const FrfEstimate e =
          EstimateFrfPeriodic({{log.command, log.outputs.col(column), log.excitation}}, o);
      ASSERT_EQ(e.status, FrfStatus::kOk);
      ASSERT_GT(e.size(), 30);
      for (Eigen::Index i = 0; i < e.size(); ++i) {
        const Complex h = SampledResponse(d, s.options.logged_outputs[column], s.options.input,
                                          e.frequency_hz[i], 1000.0);
        if (seed == 0) {
          worst_noise_free = std::max(worst_noise_free, std::abs(e.response[i] - h) / std::abs(h));
        } else {
          inside += std::abs(e.response[i] - h) <= e.ci_radius[i];
          ++total;
        }
      }
    }
  }
  const double coverage = static_cast<double>(inside) / total;
  std::cout << "two-mass drive closed loop (PD on the motor encoder): noise-free relative error "
            << worst_noise_free << "; 95 % disc coverage over " << kSeeds
            << " seeds x points x 2 outputs: " << coverage << " (" << total
            << " points; tolerance " << kCoverageTolerance << ")\n";
  EXPECT_LT(worst_noise_free, kNoiseFreeRelativeError);
  EXPECT_NEAR(coverage, 0.95, kCoverageTolerance);
}

}  // namespace
}  // namespace frlq::frf
