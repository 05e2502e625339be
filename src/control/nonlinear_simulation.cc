#include "control/nonlinear_simulation.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/checked_conversion.h"
#include "core/count_limits.h"
#include "core/input_error.h"
#include "linear/discretization.h"

namespace frlq {

CoulombFriction MakeBearingFriction(const MechanicalNetwork& network, const Eigen::VectorXd& p,
                                    const std::string& moving, const std::string& support,
                                    double force_n, double smoothing_velocity_m_s) {
  const Eigen::VectorXd parameters = p.size() ? p : network.nominal_parameters();
  const SecondOrderModel<double> model = network.AssembleSecondOrder<double>(parameters);
  const StateSpace system = network.AssembleStateSpace(parameters);
  const std::vector<std::string> names = network.coordinate_names();
  auto coordinate = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw InputError(network.file(), "friction coordinate", name, "one of: " + list);
    }
    return static_cast<Eigen::Index>(it - names.begin());
  };
  const Eigen::Index i = coordinate(moving), j = coordinate(support);
  // Generalized force of a friction force F on `moving` opposing v_rel: -F e_i + F e_j.
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model.num_coordinates());
  f[i] = -1.0;
  f[j] = 1.0;
  const Eigen::VectorXd acceleration = model.M.ldlt().solve(f);
  CoulombFriction friction;
  friction.force_n = force_n;
  friction.smoothing_velocity_m_s = smoothing_velocity_m_s;
  friction.force_input = Eigen::VectorXd::Zero(system.num_states());
  friction.relative_velocity = Eigen::RowVectorXd::Zero(system.num_states());
  const auto& coordinates = network.coordinates();
  for (Eigen::Index k = 0; k < model.num_coordinates(); ++k) {
    const Eigen::Index velocity_state =
        system.StateIndex(model.velocity_state_names[static_cast<std::size_t>(k)]);
    friction.force_input[velocity_state] = acceleration[k];
    if (k == i) friction.relative_velocity[velocity_state] = 1.0;
    if (k == j) friction.relative_velocity[velocity_state] = -1.0;
  }
  (void)coordinates;
  return friction;
}

bool NonlinearSimulationOptions::IsValid(Eigen::Index num_states, double sample_time_s,
                                         std::string* error) const {
  auto fail = [&](const std::string& text) {
    if (error) *error = "NonlinearSimulationOptions." + text;
    return false;
  };
  if (!(command_limit > 0.0))
    return fail("command_limit = " + std::to_string(command_limit) + ": must be > 0");
  if (!(counts_per_metre >= 0.0 && std::isfinite(counts_per_metre))) {
    return fail("counts_per_metre = " + std::to_string(counts_per_metre) +
                ": must be finite and >= 0");
  }
  if (substeps < 1) return fail("substeps = " + std::to_string(substeps) + ": must be >= 1");
  if (!(horizon_s > 0.0 && std::isfinite(horizon_s))) {
    return fail("horizon_s = " + std::to_string(horizon_s) + ": must be finite and > 0");
  }
  if (friction.enabled()) {
    if (!(friction.smoothing_velocity_m_s > 0.0)) {
      return fail("friction.smoothing_velocity_m_s = " +
                  std::to_string(friction.smoothing_velocity_m_s) + ": must be > 0");
    }
    if (friction.force_input.size() != num_states ||
        friction.relative_velocity.size() != num_states) {
      return fail("friction: force_input/relative_velocity must have one entry per plant state (" +
                  std::to_string(num_states) + ")");
    }
    if (sample_time_s > 0.0) {
      const double kappa = std::abs(friction.relative_velocity.dot(friction.force_input));
      const double number =
          sample_time_s / substeps * kappa * friction.force_n / friction.smoothing_velocity_m_s;
      if (number >= 1.0) {
        std::ostringstream text;
        text << "substeps = " << substeps
             << ": the held friction force is unstable (h·κ·F_c/v_s = " << number
             << " >= 1); use at least " << static_cast<int>(std::ceil(substeps * number * 1.25))
             << " sub-steps";
        return fail(text.str());
      }
    }
  }
  return true;
}

NonlinearSimulationResult SimulateNonlinearLoop(
    const StateSpace& plant, const StateSpace& controller, const FeedbackSignals& signals,
    double reference_m, const NonlinearSimulationOptions& options,
    const Eigen::Ref<const Eigen::VectorXd>& forward_disturbance,
    const Eigen::Ref<const Eigen::VectorXd>& position_disturbance_m) {
  std::string error;
  Require(plant.IsValid(&error), "SimulateNonlinearLoop: plant: " + error);
  Require(!plant.is_discrete(), "SimulateNonlinearLoop: the plant must be continuous");
  Require(controller.IsValid(&error), "SimulateNonlinearLoop: controller: " + error);
  Require(controller.is_discrete() && controller.num_inputs() == 3 && controller.num_outputs() == 1,
          "SimulateNonlinearLoop: the controller must be discrete, [reference, position, "
          "velocity] -> u");
  const double T = controller.sample_time_s;
  Require(options.IsValid(plant.num_states(), T, &error), "SimulateNonlinearLoop: " + error);
  const PlantPorts ports = ResolvePlantPorts(plant, signals);
  const Eigen::Index n = plant.num_states();
  const Eigen::Index N = CheckedInteger(std::floor(options.horizon_s / T + 1e-9) + 1, 1,
                                        kMaxTimeSamples, "SimulateNonlinearLoop: samples");
  Require(forward_disturbance.size() == 0 || forward_disturbance.size() == N,
          "SimulateNonlinearLoop: forward_disturbance must be empty or have N samples");
  Require(position_disturbance_m.size() == 0 || position_disturbance_m.size() == N,
          "SimulateNonlinearLoop: position_disturbance_m must be empty or have N samples");

  // Sub-step propagator: [x+] = Φ x + Γ [u; F] with inputs held over h (exact ZOH).
  StateSpace linear = plant;
  linear.B.resize(n, 2);
  linear.B.col(0) = plant.B.col(ports.command_input);
  linear.B.col(1) =
      options.friction.enabled() ? options.friction.force_input : Eigen::VectorXd::Zero(n);
  linear.D = Eigen::MatrixXd::Zero(plant.num_outputs(), 2);
  linear.input_names.clear();
  const int m = options.substeps;
  const StateSpace step = DiscretizeZeroOrderHold(linear, T / m);
  const Eigen::MatrixXd& Phi = step.A;
  const Eigen::VectorXd gamma_u = step.B.col(0), gamma_f = step.B.col(1);
  const Eigen::RowVectorXd cp = plant.C.row(ports.position_output);
  const Eigen::RowVectorXd cv = plant.C.row(ports.velocity_output);
  const Eigen::RowVectorXd cz = plant.C.row(ports.performance_output);

  const Eigen::Index nc = controller.num_states();
  Require(options.anti_windup != AntiWindup::kBackCalculation ||
              options.back_calculation_gain.size() == nc,
          "SimulateNonlinearLoop: back_calculation_gain must have one entry per controller state");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), xc = Eigen::VectorXd::Zero(nc);
  NonlinearSimulationResult result;
  result.time_s.resize(N);
  result.position_m.resize(N);
  result.measured_position_m.resize(N);
  result.command.resize(N);
  result.friction_force_n.resize(N);
  auto friction_force = [&](const Eigen::VectorXd& state) {
    if (!options.friction.enabled()) return 0.0;
    return options.friction.force_n * std::tanh(options.friction.relative_velocity.dot(state) /
                                                options.friction.smoothing_velocity_m_s);
  };
  double previous_measured = 0.0;
  for (Eigen::Index k = 0; k < N; ++k) {
    double measured = cp.dot(x) + (position_disturbance_m.size() ? position_disturbance_m[k] : 0.0);
    if (options.counts_per_metre > 0.0) {
      measured = std::round(measured * options.counts_per_metre) / options.counts_per_metre;
    }
    double velocity = cv.dot(x);
    if (options.velocity == VelocityMeasurement::kEncoderDifference) {
      velocity = k == 0 ? 0.0 : (measured - previous_measured) / T;
    }
    previous_measured = measured;
    const Eigen::Vector3d w(reference_m, measured, velocity);
    const double u_controller = (controller.C * xc + controller.D * w)(0);
    const double u_raw =
        u_controller + (forward_disturbance.size() ? forward_disturbance[k] : 0.0);
    const double u = std::clamp(u_raw, -options.command_limit, options.command_limit);
    if (u != u_raw) ++result.saturated_samples;
    result.time_s[k] = k * T;
    result.position_m[k] = cz.dot(x);
    result.measured_position_m[k] = measured;
    result.command[k] = u;
    result.friction_force_n[k] = friction_force(x);
    if (nc && options.anti_windup == AntiWindup::kNone) {
      xc = (controller.A * xc + controller.B * w).eval();
    } else if (nc) {
      xc = NextControllerState(controller, options.anti_windup, options.back_calculation_gain, xc,
                               w, u_controller, options.command_limit);
    }
    for (int s = 0; s < m; ++s) {
      const double F = friction_force(x);
      x = (Phi * x + gamma_u * u + gamma_f * F).eval();
    }
  }
  return result;
}

}  // namespace frlq
