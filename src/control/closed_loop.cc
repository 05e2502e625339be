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
    case LoopStability::kStableWithHiddenModes:
      return "stable_with_hidden_marginal_modes";
    case LoopStability::kMarginallyStable:
      return "marginally_stable";
    case LoopStability::kUnstable:
      return "unstable";
  }
  return "unknown";
}

bool IsInputOutputStable(LoopStability stability) {
  return stability == LoopStability::kStable || stability == LoopStability::kStableWithHiddenModes;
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
  if (!(hidden_mode_tolerance > 0.0 && hidden_mode_tolerance <= 1e-3)) {
    if (error) {
      *error =
          "ClosedLoopOptions.hidden_mode_tolerance = " + std::to_string(hidden_mode_tolerance) +
          ": must be in (0, 1e-3]";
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

namespace {

// Orthonormal basis of the smallest A-invariant subspace containing range(B) (the reachable
// subspace), by the orthogonal staircase: each step projects the image of the newest directions
// out of the basis found so far and keeps the singular directions above `tolerance` times the
// norm of that image. Relative to the image (not to ||A||) so that slow, small-scale parts of a
// stiff loop (a current state beside a 1e6 (rad/s)^2 belt mode) are judged on their own scale;
// a structurally unreachable direction leaves only rounding (~1e-16 of the image).
Eigen::MatrixXd ReachableBasis(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               double tolerance) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd basis(n, 0);
  Eigen::MatrixXd block = B;
  for (Eigen::Index j = 0; j < block.cols(); ++j) {
    const double norm = block.col(j).norm();
    if (norm > 0.0) block.col(j) /= norm;  // port units must not decide the rank
  }
  while (basis.cols() < n && block.cols() > 0) {
    const double scale = block.norm();
    if (!(scale > 0.0)) break;
    for (int pass = 0; pass < 2; ++pass) block -= basis * (basis.transpose() * block);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(block, Eigen::ComputeThinU);
    Eigen::Index count = 0;
    while (count < svd.singularValues().size() && svd.singularValues()[count] > tolerance * scale &&
           basis.cols() + count < n) {
      ++count;
    }
    if (count == 0) break;
    const Eigen::MatrixXd fresh = svd.matrixU().leftCols(count);
    basis.conservativeResize(n, basis.cols() + count);
    basis.rightCols(count) = fresh;
    block = A * fresh;
  }
  return basis;
}

// Orthogonal matrix whose first basis.cols() columns span range(basis).
Eigen::MatrixXd CompleteBasis(const Eigen::MatrixXd& basis, Eigen::Index n) {
  if (basis.cols() == 0) return Eigen::MatrixXd::Identity(n, n);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(basis);
  return qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
}

Eigen::VectorXcd Eigenvalues(const Eigen::MatrixXd& A) {
  if (A.rows() == 0) return Eigen::VectorXcd();
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
}

// Smallest singular value of M relative to its largest (0 for a zero matrix).
double RelativeSmallestSingularValue(const Eigen::MatrixXcd& M) {
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
  const auto& s = svd.singularValues();
  if (s.size() == 0 || !(s[0] > 0.0)) return 0.0;
  return s[s.size() - 1] / s[0];
}

// Unit right null vector of (A - λI): the mode shape.
Eigen::VectorXcd ModeShape(const Eigen::MatrixXd& A, std::complex<double> pole) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXcd shifted =
      A.cast<std::complex<double>>() - pole * Eigen::MatrixXcd::Identity(n, n);
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(shifted, Eigen::ComputeFullV);
  Eigen::VectorXcd v = svd.matrixV().col(n - 1);
  // Fix the phase so the largest component is real and positive (reproducible reports).
  Eigen::Index largest = 0;
  v.cwiseAbs().maxCoeff(&largest);
  if (std::abs(v[largest]) > 0.0) v *= std::abs(v[largest]) / v[largest];
  return v;
}

std::string PoleText(std::complex<double> p) {
  std::ostringstream text;
  text.precision(6);
  text << p.real() << (p.imag() < 0 ? "" : "+") << p.imag() << "j";
  return text.str();
}

std::string DescribeHiddenMode(const HiddenMode& mode, const std::vector<std::string>& names) {
  std::ostringstream text;
  text.precision(3);
  text << "pole " << PoleText(mode.pole) << " (";
  if (mode.uncontrollable) text << "uncontrollable";
  if (mode.uncontrollable && mode.unobservable) text << ", ";
  if (mode.unobservable) text << "unobservable";
  text << "), shape:";
  const double largest = mode.shape.size() ? mode.shape.cwiseAbs().maxCoeff() : 0.0;
  int listed = 0;
  for (Eigen::Index i = 0; i < mode.shape.size() && listed < 8; ++i) {
    const std::complex<double> c = mode.shape[i];
    if (std::abs(c) < 0.1 * largest) continue;  // the components that carry the mode
    ++listed;
    text << " ";
    if (std::abs(c.imag()) <= 1e-9 * std::abs(c)) {
      text << std::showpos << c.real() << std::noshowpos;
    } else {
      text << "(" << PoleText(c) << ")";
    }
    text << " "
         << (static_cast<std::size_t>(i) < names.size() ? names[static_cast<std::size_t>(i)]
                                                        : "x" + std::to_string(i + 1));
  }
  return text.str();
}

}  // namespace

PoleClassification ClassifyLoop(const StateSpace& loop, const ClosedLoopOptions& options) {
  return ClassifyLoop(loop, loop.num_states() ? Poles(loop) : Eigen::VectorXcd(), options);
}

PoleClassification ClassifyLoop(const StateSpace& loop,
                                const Eigen::Ref<const Eigen::VectorXcd>& poles,
                                const ClosedLoopOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
  Require(loop.IsValid(&error), "ClassifyLoop: " + error);
  const double T = loop.sample_time_s;
  const Eigen::Index n = loop.num_states();
  Require(poles.size() == n, "ClassifyLoop: " + std::to_string(poles.size()) +
                                 " poles given for a loop of " + std::to_string(n) + " states");
  PoleClassification all = ClassifyPoles(poles, T, options.stability_tolerance);
  if (all.stability == LoopStability::kStable || n == 0) return all;

  // Kalman decomposition. Controllable part: Q1' A Q1 = [Ac *; 0 Au] with the first kc columns
  // of Q1 spanning the reachable subspace; then the same on (Ac', (C Q1c)') for observability.
  const double tol = options.hidden_mode_tolerance;
  const Eigen::MatrixXd reachable = ReachableBasis(loop.A, loop.B, tol);
  const Eigen::Index kc = reachable.cols();
  const Eigen::MatrixXd Q1 = CompleteBasis(reachable, n);
  const Eigen::MatrixXd A1 = Q1.transpose() * loop.A * Q1;
  const Eigen::MatrixXd Ac = A1.topLeftCorner(kc, kc);
  const Eigen::MatrixXd Cc = loop.C * Q1.leftCols(kc);
  const Eigen::MatrixXd seen = ReachableBasis(Ac.transpose(), Cc.transpose(), tol);
  const Eigen::Index ko = seen.cols();
  const Eigen::MatrixXd Q2 = CompleteBasis(seen, kc);
  const Eigen::MatrixXd A2 = Q2.transpose() * Ac * Q2;

  const Eigen::VectorXcd visible = Eigenvalues(A2.topLeftCorner(ko, ko));
  const Eigen::VectorXcd hidden_unobservable = Eigenvalues(A2.bottomRightCorner(kc - ko, kc - ko));
  const Eigen::VectorXcd hidden_uncontrollable = Eigenvalues(A1.bottomRightCorner(n - kc, n - kc));

  PoleClassification result =
      visible.size() ? ClassifyPoles(visible, T, options.stability_tolerance)
                     : ClassifyPoles(Eigen::VectorXcd(), T, options.stability_tolerance);
  // Output rows at unit norm (like the input columns in ReachableBasis) for the PBH check that
  // labels an uncontrollable mode unobservable too.
  Eigen::MatrixXd C = loop.C;
  for (Eigen::Index i = 0; i < C.rows(); ++i) {
    if (C.row(i).norm() > 0.0) C.row(i) /= C.row(i).norm();
  }
  bool hidden_unstable = false;
  auto consider = [&](std::complex<double> pole, bool uncontrollable) {
    const double violation =
        T > 0.0 ? std::abs(pole) - 1.0 : pole.real() / std::max(1.0, std::abs(pole));
    if (violation < -options.stability_tolerance) return;  // hidden and decaying: irrelevant
    HiddenMode mode;
    mode.pole = pole;
    mode.uncontrollable = uncontrollable;
    if (uncontrollable) {
      Eigen::MatrixXcd stacked(n + C.rows(), n);
      stacked.topRows(n) =
          loop.A.cast<std::complex<double>>() - pole * Eigen::MatrixXcd::Identity(n, n);
      stacked.bottomRows(C.rows()) = C.cast<std::complex<double>>();
      mode.unobservable = RelativeSmallestSingularValue(stacked) <= tol;
    } else {
      mode.unobservable = true;
    }
    mode.shape = ModeShape(loop.A, pole);
    mode.description = DescribeHiddenMode(mode, loop.state_names);
    hidden_unstable = hidden_unstable || violation > options.stability_tolerance;
    result.hidden_modes.push_back(std::move(mode));
  };
  for (Eigen::Index i = 0; i < hidden_uncontrollable.size(); ++i) {
    consider(hidden_uncontrollable[i], true);
  }
  for (Eigen::Index i = 0; i < hidden_unobservable.size(); ++i) {
    consider(hidden_unobservable[i], false);
  }

  std::string hidden_text;
  for (const auto& mode : result.hidden_modes) {
    hidden_text += (hidden_text.empty() ? "" : "; ") + mode.description;
  }
  if (result.stability != LoopStability::kStable) {
    if (!hidden_text.empty()) result.message += "; hidden modes: " + hidden_text;
  } else if (hidden_unstable) {
    result.stability = LoopStability::kUnstable;
    result.spectral_abscissa = all.spectral_abscissa;
    result.message = "unstable: a hidden mode grows (" + hidden_text + ")";
  } else if (!result.hidden_modes.empty()) {
    result.stability = LoopStability::kStableWithHiddenModes;
    result.message = std::string(ToString(result.stability)) + ": " +
                     result.message.substr(result.message.find(':') + 2) +
                     " of the poles the loop moves and sees; " +
                     std::to_string(result.hidden_modes.size()) + " hidden marginal mode" +
                     (result.hidden_modes.size() == 1 ? "" : "s") + ": " + hidden_text;
  }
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
  PoleClassification classification = ClassifyLoop(result.system, result.poles, options);
  result.stability = classification.stability;
  result.spectral_abscissa = classification.spectral_abscissa;
  result.message = std::move(classification.message);
  result.hidden_modes = std::move(classification.hidden_modes);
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
