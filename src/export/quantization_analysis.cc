// Quantization analysis. The loop step is simulated state by state (not with the blocked
// propagator of the evaluator) because the controller's states are recorded too: their peaks
// set the fixed-point binary points.
#include "export/quantization_analysis.h"

#include <cmath>
#include <limits>

#include "control/design_evaluation_json.h"
#include "core/input_error.h"
#include "linear/discretization.h"

namespace frlq {

PoleMovement ComparePoles(const Eigen::VectorXcd& exact, const Eigen::VectorXcd& quantized,
                          double sample_time_s) {
  Require(exact.size() == quantized.size(), "ComparePoles: different pole counts");
  PoleMovement m;
  m.exact = exact;
  m.quantized = Eigen::VectorXcd(exact.size());
  std::vector<bool> used(static_cast<std::size_t>(quantized.size()), false);
  for (Eigen::Index i = 0; i < exact.size(); ++i) {
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < quantized.size(); ++j) {
      if (used[j]) continue;
      if (best < 0 || std::abs(quantized[j] - exact[i]) < std::abs(quantized[best] - exact[i])) best = j;
    }
    used[best] = true;
    m.quantized[i] = quantized[best];
    m.max_abs_z = std::max(m.max_abs_z, std::abs(quantized[best] - exact[i]));
    if (std::abs(exact[i]) > 0.0 && std::abs(quantized[best]) > 0.0) {
      m.max_continuous_rad_s = std::max(
          m.max_continuous_rad_s, std::abs(std::log(quantized[best]) - std::log(exact[i])) / sample_time_s);
    } else if (exact[i] != quantized[best]) {
      m.max_continuous_rad_s = std::numeric_limits<double>::infinity();
    }
    if (!(std::abs(quantized[best]) < 1.0)) m.stable = false;
  }
  return m;
}

PoleMovement DirectFormPoleMovement(const ControllerRealization& r, int bits) {
  const Eigen::VectorXd& a = r.denominator;
  Eigen::VectorXd q = a;
  if (a.size() > 1) {
    const double largest = a.tail(a.size() - 1).cwiseAbs().maxCoeff();
    int f = static_cast<int>(std::floor((bits - 1) - std::log2(largest)));
    if (std::round(std::ldexp(largest, f)) > std::ldexp(1.0, bits - 1) - 1.0) --f;
    for (Eigen::Index k = 1; k < a.size(); ++k) q[k] = std::ldexp(std::round(std::ldexp(a[k], f)), -f);
  }
  return ComparePoles(PolynomialRoots(a), PolynomialRoots(q), r.system.sample_time_s);
}

LoopStep SimulateLoopStep(const StateSpace& plant, const StateSpace& controller,
                          const FeedbackSignals& signals, const Spec& spec, double horizon_s) {
  Require(controller.is_discrete(), "SimulateLoopStep: the controller must be discrete");
  const double T = controller.sample_time_s;
  const PlantPorts ports = ResolvePlantPorts(plant, signals);
  const ClosedLoop loop = CloseLoop(plant, controller, signals);
  LoopStep out;
  out.stability = loop.stability;
  const StateSpace p = DiscretizeZeroOrderHold(plant, T);
  const Eigen::Index n = p.num_states(), nc = controller.num_states();
  const Eigen::Index N = static_cast<Eigen::Index>(std::floor(horizon_s / T + 1e-9)) + 1;
  Require(N >= 2 && N <= 2000000, "SimulateLoopStep: horizon gives too few or too many samples");
  const Eigen::VectorXd b = p.B.col(ports.command_input);
  const Eigen::RowVectorXd cp = p.C.row(ports.position_output), cv = p.C.row(ports.velocity_output),
                           cz = p.C.row(ports.performance_output);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), xc = Eigen::VectorXd::Zero(nc);
  out.time_s.resize(N);
  out.position_m.resize(N);
  out.command.resize(N);
  out.controller_states.resize(nc, N);
  const double r = spec.travel_m;
  for (Eigen::Index k = 0; k < N; ++k) {
    const Eigen::Vector3d w(r, cp.dot(x), cv.dot(x));
    const double u = (controller.C * xc + controller.D * w)(0);
    out.time_s[k] = k * T;
    out.position_m[k] = cz.dot(x);
    out.command[k] = u;
    out.controller_states.col(k) = xc;
    xc = (controller.A * xc + controller.B * w).eval();
    x = (p.A * x + b * u).eval();
  }
  StepMetricsOptions mo;
  mo.absolute_band = spec.settling_band_m;
  if (out.position_m.allFinite() && out.command.allFinite()) {
    out.metrics = ComputeStepMetrics(out.time_s, out.position_m, r, out.command, mo);
    out.spec_met = IsInputOutputStable(out.stability) &&
                   out.metrics.settling_time_absolute_s.has_value() &&
                   *out.metrics.settling_time_absolute_s <= spec.settling_time_s &&
                   out.metrics.overshoot_fraction <= spec.overshoot_fraction_max &&
                   out.metrics.steady_state_error <= spec.steady_state_error_max_m &&
                   (!spec.command_limit_v || out.metrics.peak_input <= *spec.command_limit_v);
  }
  return out;
}

nlohmann::json ToJson(const PoleMovement& m) {
  auto poles = [](const Eigen::VectorXcd& p) {
    nlohmann::json a = nlohmann::json::array();
    for (Eigen::Index i = 0; i < p.size(); ++i) a.push_back({JsonNumber(p[i].real()), JsonNumber(p[i].imag())});
    return a;
  };
  return {{"exact_poles_z", poles(m.exact)},
          {"quantized_poles_z", poles(m.quantized)},
          {"max_pole_movement_z", JsonNumber(m.max_abs_z)},
          {"max_pole_movement_rad_s", JsonNumber(m.max_continuous_rad_s)},
          {"stable", m.stable}};
}

nlohmann::json ToJson(const LoopStep& s) {
  return {{"stability", ToString(s.stability)}, {"spec_met", s.spec_met}, {"step", ToJson(s.metrics)}};
}

}  // namespace frlq
