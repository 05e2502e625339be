#include "control/closed_loop.h"

#include <cmath>
#include <complex>
#include <limits>
#include <sstream>

#include "core/input_error.h"
#include "linear/discretization.h"

namespace frlq {

const char* ToString(LoopStability stability) {
  switch (stability) {
    case LoopStability::kStable:
      return "stable";
    case LoopStability::kMarginallyStable:
      return "marginally_stable";
    case LoopStability::kUnstable:
      return "unstable";
  }
  return "unknown";
}

bool FeedbackSignals::IsValid(std::string* error) const {
  // Every combination is valid: empty names select the conventional outputs (see the header);
  // whether a name exists is a property of the plant (ResolvePlantPorts).
  (void)error;
  return true;
}

bool ClosedLoopOptions::IsValid(std::string* error) const {
  if (!(stability_tolerance >= 0.0 && stability_tolerance <= 1e-3)) {
    if (error) {
      *error = "ClosedLoopOptions.stability_tolerance = " + std::to_string(stability_tolerance) +
               ": must be in [0, 1e-3]";
    }
    return false;
  }
  return true;
}

PlantPorts ResolvePlantPorts(const StateSpace& plant, const FeedbackSignals& signals) {
  std::string error;
  Require(signals.IsValid(&error), error);
  PlantPorts ports;
  try {
    ports.command_input = signals.command_input.empty() || plant.input_names.empty()
                              ? 0
                              : plant.InputIndex(signals.command_input);
    // Empty names: the conventional layout [position, velocity, ...].
    if ((signals.position_output.empty() && plant.num_outputs() < 1) ||
        (signals.velocity_output.empty() && plant.num_outputs() < 2)) {
      throw std::out_of_range("a plant with outputs [position, velocity] (it has " +
                              std::to_string(plant.num_outputs()) +
                              "), or the signal names (FeedbackSignals, spec.yaml signals)");
    }
    ports.position_output =
        signals.position_output.empty() ? 0 : plant.OutputIndex(signals.position_output);
    ports.velocity_output =
        signals.velocity_output.empty() ? 1 : plant.OutputIndex(signals.velocity_output);
    ports.performance_output = signals.performance_output.empty()
                                   ? ports.position_output
                                   : plant.OutputIndex(signals.performance_output);
  } catch (const std::out_of_range& e) {
    throw ContractError(std::string("ResolvePlantPorts: ") + e.what());
  }
  return ports;
}

PoleClassification ClassifyPoles(const Eigen::Ref<const Eigen::VectorXcd>& poles,
                                 double sample_time_s, double tolerance) {
  PoleClassification result;
  const bool discrete = sample_time_s > 0.0;
  double worst = discrete ? 0.0 : -std::numeric_limits<double>::infinity();
  Eigen::Index worst_index = -1;
  bool marginal = false;
  bool unstable = false;
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    const std::complex<double> p = poles[i];
    // Distance into the unstable side, relative to the pole's size for continuous poles.
    const double measure = discrete ? std::abs(p) : p.real();
    const double violation = discrete ? std::abs(p) - 1.0 : p.real() / std::max(1.0, std::abs(p));
    if (measure > worst || worst_index < 0) {
      worst = measure;
      worst_index = i;
    }
    if (violation > tolerance) {
      unstable = true;
    } else if (violation >= -tolerance) {
      marginal = true;
    }
  }
  result.spectral_abscissa = poles.size() ? worst : (discrete ? 0.0 : -1.0);
  std::ostringstream text;
  text.precision(6);
  if (unstable) {
    result.stability = LoopStability::kUnstable;
  } else if (marginal) {
    result.stability = LoopStability::kMarginallyStable;
  } else {
    result.stability = LoopStability::kStable;
  }
  text << ToString(result.stability) << ": "
       << (discrete ? "largest pole modulus " : "largest pole real part ") << worst;
  if (worst_index >= 0) {
    text << " (pole " << poles[worst_index].real() << (poles[worst_index].imag() < 0 ? "" : "+")
         << poles[worst_index].imag() << "j";
    if (discrete) {
      text << ", s-plane equivalent real part "
           << std::log(std::max(std::abs(poles[worst_index]), 1e-300)) / sample_time_s << " 1/s";
    }
    text << ")";
  }
  result.message = text.str();
  return result;
}

// The interconnection. With plant (A, b, C, D), controller (Ac, [br bp bv], Cc, [dr dp dv]) and
// the exogenous inputs w = [r, d_u, d_p, d_v]:
//   y_p = cp x + d_p,  y_v = cv x + d_v           (D = 0 on the measured rows: required)
//   u   = Cc xc + dr r + dp (cp x + d_p) + dv (cv x + d_v) + d_u
//   x+  = A x + b u,   xc+ = Ac xc + br r + bp (cp x + d_p) + bv (cv x + d_v)
// The same algebra holds for x' (continuous) and x[k+1] (discrete), so one code path builds both.
ClosedLoop CloseLoopWithPlant(const StateSpace& plant, const StateSpace& controller,
                              const PlantPorts& ports, const ClosedLoopOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
  Require(plant.IsValid(&error), "CloseLoop: plant: " + error);
  Require(controller.IsValid(&error), "CloseLoop: controller: " + error);
  Require(controller.num_inputs() == 3 && controller.num_outputs() == 1,
          "CloseLoop: controller must have inputs [reference, position, velocity] and one "
          "output, has " +
              std::to_string(controller.num_inputs()) + " inputs and " +
              std::to_string(controller.num_outputs()) + " outputs");
  Require(std::abs(plant.sample_time_s - controller.sample_time_s) <=
              1e-12 * std::max(1.0, controller.sample_time_s),
          "CloseLoop: plant sample time " + std::to_string(plant.sample_time_s) +
              " s differs from controller sample time " + std::to_string(controller.sample_time_s) +
              " s");
  const Eigen::Index iu = ports.command_input;
  Require(iu >= 0 && iu < plant.num_inputs(), "CloseLoop: command input index out of range");
  for (Eigen::Index row :
       {ports.position_output, ports.velocity_output, ports.performance_output}) {
    Require(row >= 0 && row < plant.num_outputs(), "CloseLoop: output index out of range");
  }
  Require(plant.D(ports.position_output, iu) == 0.0 && plant.D(ports.velocity_output, iu) == 0.0,
          "CloseLoop: the measured plant outputs have feedthrough from the command "
          "(algebraic loop); D must be zero on those rows");

  const Eigen::Index n = plant.num_states();
  const Eigen::Index nc = controller.num_states();
  const Eigen::VectorXd b = plant.B.col(iu);
  const Eigen::RowVectorXd cp = plant.C.row(ports.position_output);
  const Eigen::RowVectorXd cv = plant.C.row(ports.velocity_output);
  const Eigen::RowVectorXd cz = plant.C.row(ports.performance_output);
  const double dz = plant.D(ports.performance_output, iu);
  const Eigen::VectorXd br = controller.B.col(0), bp = controller.B.col(1),
                        bv = controller.B.col(2);
  const double dr = controller.D(0, 0), dp = controller.D(0, 1), dv = controller.D(0, 2);
  const Eigen::RowVectorXd cc = controller.C.row(0);

  // u = Ku_x x + Ku_c xc + Ku_w w.
  const Eigen::RowVectorXd ku_x = dp * cp + dv * cv;
  Eigen::RowVector4d ku_w(dr, 1.0, dp, dv);

  StateSpace loop;
  loop.sample_time_s = controller.sample_time_s;
  loop.A.resize(n + nc, n + nc);
  loop.A.topLeftCorner(n, n) = plant.A + b * ku_x;
  loop.A.topRightCorner(n, nc) = b * cc;
  loop.A.bottomLeftCorner(nc, n) = bp * cp + bv * cv;
  loop.A.bottomRightCorner(nc, nc) = controller.A;
  loop.B.resize(n + nc, 4);
  loop.B.topRows(n) = b * ku_w;
  loop.B.bottomRows(nc).col(0) = br;
  loop.B.bottomRows(nc).col(1).setZero();
  loop.B.bottomRows(nc).col(2) = bp;
  loop.B.bottomRows(nc).col(3) = bv;

  loop.C.setZero(4, n + nc);
  loop.D.setZero(4, 4);
  // Command row.
  loop.C.row(ClosedLoopPorts::kCommand).head(n) = ku_x;
  loop.C.row(ClosedLoopPorts::kCommand).tail(nc) = cc;
  loop.D.row(ClosedLoopPorts::kCommand) = ku_w;
  // Performance output y_z = cz x + dz u.
  loop.C.row(ClosedLoopPorts::kPosition).head(n) = cz + dz * ku_x;
  loop.C.row(ClosedLoopPorts::kPosition).tail(nc) = dz * cc;
  loop.D.row(ClosedLoopPorts::kPosition) = dz * ku_w;
  // Measured position and velocity (velocity without its measurement disturbance: the plant's).
  loop.C.row(ClosedLoopPorts::kMeasuredPosition).head(n) = cp;
  loop.D(ClosedLoopPorts::kMeasuredPosition, ClosedLoopPorts::kPositionDisturbance) = 1.0;
  loop.C.row(ClosedLoopPorts::kVelocity).head(n) = cv;

  loop.input_names = {"reference", "forward_disturbance", "position_disturbance",
                      "velocity_disturbance"};
  loop.output_names = {"position", "command", "measured_position", "velocity"};
  if (static_cast<Eigen::Index>(plant.state_names.size()) == n &&
      static_cast<Eigen::Index>(controller.state_names.size()) == nc) {
    loop.state_names = plant.state_names;
    for (const auto& name : controller.state_names)
      loop.state_names.push_back("controller_" + name);
  }

  ClosedLoop result;
  result.system = std::move(loop);
  result.num_plant_states = n;
  result.num_controller_states = nc;
  result.poles = n + nc > 0 ? Poles(result.system) : Eigen::VectorXcd();
  const PoleClassification classification =
      ClassifyPoles(result.poles, result.system.sample_time_s, options.stability_tolerance);
  result.stability = classification.stability;
  result.spectral_abscissa = classification.spectral_abscissa;
  result.message = classification.message;
  return result;
}

ClosedLoop CloseLoop(const StateSpace& plant, const StateSpace& controller,
                     const FeedbackSignals& signals, const ClosedLoopOptions& options) {
  std::string error;
  Require(plant.IsValid(&error), "CloseLoop: plant: " + error);
  Require(!plant.is_discrete(),
          "CloseLoop: the plant must be continuous (it is discretized "
          "here when the controller is discrete)");
  const PlantPorts ports = ResolvePlantPorts(plant, signals);
  if (controller.is_discrete()) {
    return CloseLoopWithPlant(DiscretizeZeroOrderHold(plant, controller.sample_time_s), controller,
                              ports, options);
  }
  return CloseLoopWithPlant(plant, controller, ports, options);
}

}  // namespace frlq
