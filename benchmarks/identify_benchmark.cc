// Speed of identification: one local fit of the 13th-order IIBM model to a 300-point sweep, the
// DEFAULT global fit (issue 9: under 1 s median on one core) from Table 1 values, and the
// evaluation of the model (doubles, and Jets with 8 directions; 300 points, and 1 point as a
// robust loss calls it) by the three EvaluationMethods: the default direct solve (elimination
// in 8-frequency lanes, adjoint derivatives), the modal form, and the elimination in Jets. The
// scipy comparison is scripts/benchmark_identification_vs_scipy.sh.
#include <benchmark/benchmark.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>

#include "identify/frequency_fit.h"
#include "identify/network_frequency_model.h"
#include "model/mechanical_network.h"

namespace frlq {
namespace {

const std::vector<std::string> kFree = {"amplifier_gain", "b_m", "b_f", "L_a", "K_belt"};

// Run from the repository root, or set FRLQ_SOURCE_DIR to it.
NetworkFrequencyModel MakeModel(const std::vector<std::string>& free = kFree,
                                EvaluationMethod method = EvaluationMethod::kDirectSolve) {
  const char* root = std::getenv("FRLQ_SOURCE_DIR");
  const std::string prefix = root ? std::string(root) + "/" : std::string();
  return NetworkFrequencyModel(
      MechanicalNetwork::LoadFile(prefix + "problems/iibm_axis1/model.yaml"), free,
      "motor_position_m", Eigen::VectorXd(), method);
}

// 300 log-spaced points over 0.1-500 Hz of the model at perturbed parameters, 2 % noise.
FrequencyData MakeSweep(const NetworkFrequencyModel& model) {
  std::vector<double> omega;
  for (int k = 0; k < 300; ++k) {
    omega.push_back(2.0 * std::numbers::pi * 0.1 * std::pow(5000.0, k / 299.0));
  }
  const std::vector<double> truth = {16.0, 0.05, 60.0, 0.0125, 1.3e7};
  const auto h = model.Evaluate(truth, omega);
  std::mt19937_64 generator(1);
  std::normal_distribution<double> normal(0.0, 0.02);
  std::vector<std::complex<double>> response;
  for (const auto& value : h) {
    response.push_back(std::complex<double>(value.re, value.im) *
                       std::complex<double>(1.0 + normal(generator), normal(generator)));
  }
  return MakeFrequencyData(omega, response);
}

std::vector<FitParameter> Specs() {
  // Starts near the truth (as after a multi-start or from a calibrated prior): the benchmark
  // measures one Levenberg-Marquardt fit, not the search.
  return {{"amplifier_gain", 14.0, 0.1, 1000.0, ParameterScale::kLog},
          {"b_m", 0.04, 7.12e-4, 0.3, ParameterScale::kLog},
          {"b_f", 76.099, 0.1, 1000.0, ParameterScale::kLog},
          {"L_a", 0.0146, 1e-4, 0.1, ParameterScale::kLog},
          {"K_belt", 1.4e7, 1e6, 1e9, ParameterScale::kLog}};
}

EvaluationMethod MethodOf(int64_t index);
const char* LabelOf(int64_t index);

// range(0): 0 least squares, 1 Huber; range(1): EvaluationMethod as in MethodOf.
void BM_FitIibm300Points(benchmark::State& state) {
  const NetworkFrequencyModel model = MakeModel(kFree, MethodOf(state.range(1)));
  const FrequencyData data = MakeSweep(model);
  FrequencyFitOptions options;
  options.loss = state.range(0) ? RobustLoss::kHuber : RobustLoss::kNone;
  for (auto _ : state) {
    const FrequencyFitResult result = FitFrequencyResponse(model, data, Specs(), options);
    if (!result.converged()) state.SkipWithError("fit did not converge");
    benchmark::DoNotOptimize(result.parameters.data());
  }
  state.SetLabel(std::string(state.range(0) ? "huber (one block per point)"
                                             : "least squares (one block)") +
                 ", " + LabelOf(state.range(1)));
}
BENCHMARK(BM_FitIibm300Points)->ArgsProduct({{0, 1}, {0, 2}})->Unit(benchmark::kMillisecond);

// The default fit: six parameters (structure stiffness K_b included) from Table 1 values, the
// truth moved by -40..+40 % (a fixed draw), global stage on.
void BM_GlobalFitIibm300Points(benchmark::State& state) {
  const std::vector<std::string> free = {"amplifier_gain", "b_m", "b_f", "L_a", "K_belt", "K_b"};
  const NetworkFrequencyModel model = MakeModel(free);
  std::vector<double> omega;
  for (int k = 0; k < 300; ++k) {
    omega.push_back(2.0 * std::numbers::pi * 0.1 * std::pow(5000.0, k / 299.0));
  }
  const std::vector<double> truth = {1.3, 7.12e-3 * 0.7, 76.099 * 1.35, 14.6e-3 * 0.65,
                                     1.544e7 * 1.25, 2.05e4 * 0.62};
  const auto h = model.Evaluate(truth, omega);
  std::mt19937_64 generator(3);
  std::normal_distribution<double> normal(0.0, 0.02);
  std::vector<std::complex<double>> response;
  for (const auto& value : h) {
    response.push_back(std::complex<double>(value.re, value.im) *
                       std::complex<double>(1.0 + normal(generator), normal(generator)));
  }
  const FrequencyData data = MakeFrequencyData(omega, response);
  const std::vector<FitParameter> specs = {
      {"amplifier_gain", 1.0, 0.1, 1000.0, ParameterScale::kLog},
      {"b_m", 7.12e-3, 7.12e-4, 0.3, ParameterScale::kLog},
      {"b_f", 76.099, 0.1, 1000.0, ParameterScale::kLog},
      {"L_a", 14.6e-3, 1e-4, 0.1, ParameterScale::kLog},
      {"K_belt", 1.544e7, 1e6, 1e9, ParameterScale::kLog},
      {"K_b", 2.05e4, 1e3, 1e6, ParameterScale::kLog}};
  double worst = 0.0;
  for (auto _ : state) {
    const FrequencyFitResult result = FitFrequencyResponse(model, data, specs);
    if (!result.ok()) state.SkipWithError("the default fit did not end ok");
    for (std::size_t i = 0; i < truth.size(); ++i) {
      worst = std::max(worst, std::abs(std::log(result.parameters[i].value / truth[i])) /
                                  result.parameters[i].theta_sd);
    }
    benchmark::DoNotOptimize(result.parameters.data());
  }
  state.counters["worst_error_sd"] = worst;
}
BENCHMARK(BM_GlobalFitIibm300Points)->Unit(benchmark::kMillisecond);

EvaluationMethod MethodOf(int64_t index) {
  return index == 0   ? EvaluationMethod::kDirectSolve
         : index == 1 ? EvaluationMethod::kModal
                      : EvaluationMethod::kJetElimination;
}
const char* LabelOf(int64_t index) {
  return index == 0 ? "direct solve, adjoint derivatives (default)"
         : index == 1 ? "modal" : "elimination in Jets";
}

void BM_EvaluateIibmJets300Points(benchmark::State& state) {
  const NetworkFrequencyModel model = MakeModel(kFree, MethodOf(state.range(0)));
  state.SetLabel(LabelOf(state.range(0)));
  std::vector<double> omega;
  for (int k = 0; k < 300; ++k) omega.push_back(0.6 * std::pow(5000.0, k / 299.0));
  std::vector<FitJet> p;
  const auto base = model.BaseFreeValues();
  for (std::size_t i = 0; i < base.size(); ++i) p.push_back(FitJet(base[i], static_cast<int>(i)));
  for (auto _ : state) {
    p[0].a += 1e-12;  // defeat the assembly cache: measure assembly + solve
    benchmark::DoNotOptimize(model.Evaluate(p, omega));
  }
}
BENCHMARK(BM_EvaluateIibmJets300Points)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// The evaluation the global stage's scans and profiles make thousands of times: doubles only.
void BM_EvaluateIibmDoubles300Points(benchmark::State& state) {
  const NetworkFrequencyModel model = MakeModel(kFree, MethodOf(state.range(0)));
  state.SetLabel(LabelOf(state.range(0)));
  std::vector<double> omega;
  const int num_points = static_cast<int>(state.range(1));
  for (int k = 0; k < num_points; ++k) {
    omega.push_back(0.6 * std::pow(5000.0, k / std::max(1.0, num_points - 1.0)));
  }
  std::vector<double> p = model.BaseFreeValues();
  for (auto _ : state) {
    p[0] += 1e-12;  // defeat the assembly cache: measure assembly + solve
    benchmark::DoNotOptimize(model.Evaluate(p, omega));
  }
}
BENCHMARK(BM_EvaluateIibmDoubles300Points)
    ->ArgsProduct({{0, 1, 2}, {300, 1}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace frlq
BENCHMARK_MAIN();
