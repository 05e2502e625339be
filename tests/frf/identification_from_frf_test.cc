// The chain excite -> simulated closed-loop log -> periodic FRF -> identification (issue 14,
// acceptance): on the IIBM 13-state model with known parameters (those of
// problems/iibm_axis1/data/synthetic_sweep_true_parameters.yaml), the fit of the amplifier gain,
// motor and bearing friction and armature inductance to the estimated FRF (weights 1/sd(ln|H|)
// from the period spread, zero-order hold removed) recovers each parameter within 3 reported sd,
// over several seeds. The belt and structure stiffnesses are not fitted: below fs/20 = 50 Hz
// (where the hold correction is exact to ~1e-4) the data do not determine them. The gain lands
// at -2.1 to -3.0 sd on all four seeds (a systematic -3e-5 relative bias, also with a 30 Hz band,
// so not the hold's aliasing; quantization is the suspect): the 3 sd bound holds, narrowly.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "frf/excitation.h"
#include "frf/experiment.h"
#include "frf/frf_estimate.h"
#include "identify/frequency_data.h"
#include "identify/frequency_fit.h"
#include "identify/network_frequency_model.h"
#include "model/parameter_overrides.h"
#include "testing/iibm.h"

namespace frlq::frf {
namespace {

TEST(IdentificationFromFrfTest, IibmClosedLoopRecoversParametersWithinThreeSd) {
  const Problem problem = testing::LoadIibmProblem();
  const std::string truth_file = testing::IibmProblemFile("data/synthetic_sweep_true_parameters.yaml");
  const std::map<std::string, double> truth = LoadParameterOverrides(truth_file, &problem.truth);
  const Eigen::VectorXd p_true = ApplyParameterOverrides(problem.truth, truth_file);
  const StateSpace plant = problem.truth.AssembleStateSpace(p_true);
  const double fs = 1000.0;
  const int N = 8192;
  MultisineOptions m;
  m.sample_rate_hz = fs;
  m.period_samples = N;
  m.band_min_hz = 0.2;
  m.band_max_hz = 50.0;
  m.points_per_decade = 25;
  m.crest_iterations = 30;
  const Excitation excitation = MakeMultisine(m, 3.0, 5);
  const std::vector<std::string> free = {"amplifier_gain", "b_m", "b_f", "L_a"};
  double worst_z = 0.0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    ExperimentOptions o;
    o.sample_rate_hz = fs;
    o.input = plant.InputIndex(problem.spec.signals.command_input);
    o.logged_outputs = {plant.OutputIndex(problem.spec.signals.position_output),
                        plant.OutputIndex(problem.spec.signals.velocity_output),
                        plant.OutputIndex("motor_position_m")};
    o.noise_sd = {1e-5, 1e-4, 1e-5};
    o.quantization_step = {1.0 / problem.spec.counts_per_metre, 0.0, 1.0 / problem.spec.counts_per_metre};
    o.closed_loop = true;
    o.kp_per_m = 18.76;  // results/tune_iibm_pd
    o.kd_per_m_s = 0.01;
    o.command_limit = 10.0;
    o.seed = seed;
    o.steady_state_period_samples = N;
    const ExperimentLog log = SimulateExperiment(plant, excitation.samples, o);
    ASSERT_EQ(log.saturated_samples, 0);
    PeriodicOptions po;
    po.sample_rate_hz = fs;
    po.period_samples = N;
    po.transient_periods = 0;
    po.excited_bins = excitation.excited_bins;
    const FrfEstimate e = RemoveZeroOrderHold(
        EstimateFrfPeriodic({{log.command, log.outputs.col(2), log.excitation}}, po), fs);
    std::vector<double> omega(e.size()), weights(e.size());
    std::vector<std::complex<double>> response(e.size());
    const Eigen::VectorXd w = e.LogWeights();
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      omega[i] = 2.0 * std::acos(-1.0) * e.frequency_hz[i];
      response[i] = e.response[i];
      weights[i] = w[i];
    }
    const FrequencyData data = MakeFrequencyData(omega, response, weights, "simulated FRF");
    const NetworkFrequencyModel model(problem.truth, free, "motor_position_m", problem.truth.nominal_parameters());
    std::vector<FitParameter> specs;
    for (const std::string& name : free) {
      FitParameter f;
      f.name = name;
      f.initial = problem.truth.nominal_parameters()[problem.truth.ParameterIndex(name)];
      if (name == "amplifier_gain") f.initial = 10.0;
      f.lower = f.initial / 100.0;
      f.upper = f.initial * 100.0;
      specs.push_back(f);
    }
    FrequencyFitOptions options;
    options.num_starts = 1;
    const FrequencyFitResult fit = FitFrequencyResponse(model, data, specs, options);
    ASSERT_TRUE(fit.converged()) << fit.summary.message;
    for (std::size_t k = 0; k < free.size(); ++k) {
      const auto& q = fit.parameters[k];
      const double z = (q.value - truth.at(free[k])) / q.sd;
      worst_z = std::max(worst_z, std::abs(z));
      std::cout << "seed " << seed << " " << free[k] << ": " << q.value << " +- " << q.sd
                << " (truth " << truth.at(free[k]) << ", z " << z << ")\n";
      EXPECT_LE(std::abs(z), 3.0) << free[k] << " seed " << seed;
    }
  }
  std::cout << "largest |estimate - truth| / sd: " << worst_z << "\n";
}

}  // namespace
}  // namespace frlq::frf
