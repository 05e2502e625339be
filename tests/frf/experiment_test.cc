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

}  // namespace
}  // namespace frlq::frf
