// FRLQ synthesis and the paper's eq. (6)-(9) coordinates.
//
// Derivation of eqs. (6) and (7) (what the printed text should say).
// Eq. (5): e = r (β s + 1)/(α s + 1) u. Its inverse, u = (1/r)(α s + 1)/(β s + 1) e, splits as
//   (1/r)(α s + 1)/(β s + 1) = α/(r β) + (1/r)(1/β - α/β²)/(s + 1/β),
// so with the filter state z driven by e:
//   z' = -z/β + e,    u = c z + d e,    c = (1/r)(1/β - α/β²),  d = α/(r β).
// Substituting u into x' = A x + B u gives eq. (7) exactly as printed:
//   A_e = [-1/β  0; B c  A] = [-1/β  0; (B/r)(1/β - α/β²)  A],   B_e = [1; B α/(r β)].
// The same z, written with u as the input (e = (u - c z)/d), obeys
//   z' = -z/β + (u - c z)/d = -z/α + (r β/α) u       (c/d = 1/α - 1/β),
//   e  = (1/β - 1/α) z + (r β/α) u.
// So eq. (6) is right in its state equation and in the feedthrough r β/α, but its output
// coefficient is printed as (1/α - 1/β) z_2: the subscript is a typo (there is one filter state)
// and the sign is wrong (W(0) would be r (2β - α)/α instead of r). Eq. (9) is printed as
// "u = -K_e [z; x] = -B_e P"; the optimal law of the eq. (7) problem is e = -K_e [z; x] with
// K_e = R^{-1} B_e' P = B_e' P (R = 1), and the command applied to the plant is u = c z + d e.
// Eq. (10) lacks "B_e' P" after "(P B_e)": P A_e + A_e' P - P B_e B_e' P + q C'C = 0.
//
// Relation to the general form (augmentation.cc, weight state z_w with z_w' = -z_w/α + u):
// z = (r β/α) z_w, and both problems minimise the same cost over the same trajectories, so
// u = -Kx x - Kzw z_w from the general form equals u = -[Uz Ux Uv][z; x] from eq. (7).
#include "control/frlq_synthesis.h"

#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "control/controller.h"
#include "control/small_riccati.h"
#include "core/input_error.h"

namespace frlq {
namespace {

std::string FormatMatrix(const Eigen::MatrixXd& M) {
  std::ostringstream out;
  out.precision(8);
  out << "[";
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    if (i > 0) out << "; ";
    for (Eigen::Index j = 0; j < M.cols(); ++j) out << (j > 0 ? " " : "") << M(i, j);
  }
  out << "]";
  return out.str();
}

std::string FormatPoles(const Eigen::VectorXcd& poles) {
  std::ostringstream out;
  out.precision(8);
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    out << (i > 0 ? ", " : "") << poles(i).real();
    if (poles(i).imag() != 0.0) out << (poles(i).imag() > 0 ? "+" : "") << poles(i).imag() << "j";
  }
  return out.str();
}

// The paper's structure: 2 design-model states, one first-order section, no integral action.
const FirstOrderWeightSection& RequirePaperStructure(Eigen::Index num_plant_states,
                                                     const FrlqWeights& weights,
                                                     const std::string& caller) {
  if (!(num_plant_states == 2)) {
    throw ContractError(caller + ": the design model must have 2 states [x; v], has " +
                        std::to_string(num_plant_states));
  }
  if (!(weights.input.sections.size() == 1 &&
        std::holds_alternative<FirstOrderWeightSection>(weights.input.sections[0]))) {
    throw ContractError(caller + ": the input weight must be a single first-order section (eq. 5)");
  }
  if (weights.output.has_integral_action()) {
    throw ContractError(caller + ": the paper's design has no integral action");
  }
  return std::get<FirstOrderWeightSection>(weights.input.sections[0]);
}

void FillInverseFilter(const FirstOrderWeightSection& section, double r, PaperGains* gains) {
  const double alpha = section.alpha_s;
  const double beta = section.beta_s;
  gains->c = (1.0 / r) * (1.0 / beta - alpha / (beta * beta));
  gains->d = alpha / (r * beta);
  gains->z_scale = r * beta / alpha;
}

// Whether the design model has a rest state with unit output (RestStateWithUnitOutput, an SVD
// null space: 2.5 % of a design evaluation). Every design of a tuning run uses the same design
// model, so the answer is memoized per thread on the exact values of A and C (a changed entry,
// or a NaN, recomputes it).
bool HasRestStateWithUnitOutput(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  thread_local Eigen::MatrixXd last_A, last_C;
  thread_local bool known = false, last_answer = false;
  const bool same = known && last_A.rows() == A.rows() && last_A.cols() == A.cols() &&
                    last_C.rows() == C.rows() && last_C.cols() == C.cols() && last_A == A &&
                    last_C == C;
  if (!same) {
    last_answer = RestStateWithUnitOutput(A, C).size() != 0;
    last_A = A;
    last_C = C;
    known = true;
  }
  return last_answer;
}

}  // namespace

const char* ToString(FrlqStatus status) {
  switch (status) {
    case FrlqStatus::kSuccess:
      return "success";
    case FrlqStatus::kInvalidWeights:
      return "invalid weights";
    case FrlqStatus::kInvalidDesignModel:
      return "invalid design model";
    case FrlqStatus::kRiccatiFailed:
      return "Riccati equation failed";
    case FrlqStatus::kUnstableClosedLoop:
      return "unstable closed loop";
  }
  return "unknown";
}

bool FrlqSynthesisOptions::IsValid(std::string* error) const {
  if (!riccati.IsValid(error)) return false;
  if (!std::isfinite(stability_margin_rad_s) || stability_margin_rad_s < 0.0) {
    if (error != nullptr) {
      *error = "stability_margin_rad_s = " + std::to_string(stability_margin_rad_s) +
               ": must be finite and >= 0";
    }
    return false;
  }
  return true;
}

std::string FrlqSynthesis::BriefReport() const {
  std::ostringstream out;
  out.precision(6);
  out << "FRLQ: " << ToString(status);
  if (!ok()) {
    out << ": " << message;
    return out.str();
  }
  double slowest = -INFINITY;
  for (Eigen::Index i = 0; i < closed_loop_poles.size(); ++i) {
    slowest = std::max(slowest, closed_loop_poles(i).real());
  }
  out << ", K = " << FormatMatrix(K) << ", slowest pole real part " << slowest
      << " rad/s, Riccati relative residual " << riccati.relative_residual;
  return out.str();
}

std::string FrlqSynthesis::FullReport() const {
  std::ostringstream out;
  out.precision(10);
  out << "FRLQ synthesis: " << ToString(status) << "\n";
  if (!message.empty()) out << "  message: " << message << "\n";
  out << "  input weight: r = " << weights.input.r << ", " << weights.input.sections.size()
      << " section(s), order " << weights.input.order()
      << ", W(inf)/W(0) = " << weights.input.HighFrequencyGain() / weights.input.r << "\n";
  out << "  output weight: q = " << weights.output.q
      << ", integral weight = " << weights.output.integral_weight << "\n";
  if (!ok()) return out.str();
  out << "  K  = " << FormatMatrix(K) << "\n";
  out << "  Kx = " << FormatMatrix(Kx) << ", Kz = " << FormatMatrix(Kz)
      << ", Ki = " << FormatMatrix(Ki) << "\n";
  out << "  closed-loop poles: " << FormatPoles(closed_loop_poles) << "\n";
  out << "  X = " << FormatMatrix(riccati.X) << "\n";
  out << "  Riccati residual " << riccati.residual_norm << " (relative "
      << riccati.relative_residual << ", " << riccati.refinement_steps << " refinement steps)\n";
  return out.str();
}

FrlqSynthesis SynthesizeFrlq(const StateSpace& design_model, const FrlqWeights& weights,
                             const FrlqSynthesisOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) {
    throw ContractError("SynthesizeFrlq: invalid options: " + error);
  }
  FrlqSynthesis result;
  result.weights = weights;
  if (!weights.IsValid(&error)) {
    result.status = FrlqStatus::kInvalidWeights;
    result.message = error;
    return result;
  }
  if (!design_model.IsValid(&error)) {
    result.status = FrlqStatus::kInvalidDesignModel;
    result.message = error;
    return result;
  }
  if (design_model.is_discrete() || design_model.num_inputs() != 1 ||
      design_model.num_outputs() != 1 || design_model.D.cwiseAbs().maxCoeff() != 0.0) {
    result.status = FrlqStatus::kInvalidDesignModel;
    result.message = "the design model must be continuous, with one input, one output and D = 0";
    return result;
  }
  if (!weights.output.has_integral_action() &&
      !HasRestStateWithUnitOutput(design_model.A, design_model.C)) {
    result.status = FrlqStatus::kInvalidDesignModel;
    result.message =
        "the design model has no free integrator (no rest state with A d = 0, C d = 1), so a "
        "position reference can be tracked only with integral action "
        "(output.integral_weight > 0)";
    return result;
  }

  result.augmented = AugmentPlant(design_model, weights);
  const AugmentedPlant& aug = result.augmented;
  // Small, well-conditioned equations (the usual FRLQ case) take the fast path, which returns
  // only solutions that pass the full solver's acceptance tests; everything else, refusals
  // and their diagnoses included, goes to the full solver (small_riccati.h).
  std::optional<RiccatiSolution> fast = TrySolveSmallContinuousRiccati(
      aug.system.A, aug.system.B, aug.Q, aug.R, aug.N, options.riccati);
  ContinuousRiccatiSolver solver(options.riccati);
  if (!fast) {
    solver.compute(aug.system.A, aug.system.B, aug.Q, aug.R, aug.N);
    if (solver.info() != RiccatiStatus::kSuccess) {
      result.status = FrlqStatus::kRiccatiFailed;
      result.message = std::string(ToString(solver.info())) + ": " + solver.message();
      return result;
    }
  }
  const RiccatiSolution& solution = fast ? *fast : solver.solution();
  // The fast path's poles are the eigenvalues of exactly this matrix (computed in its
  // acceptance test); for the full solver's result they are computed here, as before.
  const Eigen::VectorXcd poles =
      fast ? fast->closed_loop_poles
           : Eigen::VectorXcd((aug.system.A - aug.system.B * solution.K).eigenvalues());
  double slowest = -INFINITY;
  for (Eigen::Index i = 0; i < poles.size(); ++i) slowest = std::max(slowest, poles(i).real());
  if (!(slowest < -options.stability_margin_rad_s)) {
    result.status = FrlqStatus::kUnstableClosedLoop;
    result.message = "slowest closed-loop pole has real part " + std::to_string(slowest) +
                     " rad/s, not below -stability_margin_rad_s = " +
                     std::to_string(-options.stability_margin_rad_s);
    return result;
  }

  result.status = FrlqStatus::kSuccess;
  result.riccati = solution;
  result.K = solution.K;
  result.Kx = solution.K.block(0, aug.plant_state_offset, 1, aug.num_plant_states);
  result.Kz = solution.K.block(0, aug.weight_state_offset, 1, aug.num_weight_states);
  result.Ki = solution.K.block(0, aug.integrator_state_offset, 1, aug.num_integrator_states);
  result.closed_loop_poles = poles;
  result.controller = MakeFrlqController(aug, solution.K);
  return result;
}

PaperGains PaperTable2Gains(const FrlqSynthesis& synthesis) {
  if (!synthesis.ok()) {
    throw ContractError("PaperTable2Gains: the synthesis did not succeed (" +
                        std::string(ToString(synthesis.status)) + ": " + synthesis.message + ")");
  }
  const FirstOrderWeightSection& section = RequirePaperStructure(
      synthesis.augmented.num_plant_states, synthesis.weights, "PaperTable2Gains");
  PaperGains gains;
  FillInverseFilter(section, synthesis.weights.input.r, &gains);
  // u = -Kx x - Kzw z_w with z = z_scale z_w  =>  Uz = Kzw / z_scale.
  gains.Uz = synthesis.Kz(0) / gains.z_scale;
  gains.Ux = synthesis.Kx(0);
  gains.Uv = synthesis.Kx(1);
  // [Uz Ux Uv] = d [Kz Kx Kv] - [c 0 0].
  gains.Kz = (gains.Uz + gains.c) / gains.d;
  gains.Kx = gains.Ux / gains.d;
  gains.Kv = gains.Uv / gains.d;
  return gains;
}

PaperGains SolvePaperEquation7(const StateSpace& design_model, const FrlqWeights& weights) {
  std::string error;
  if (!weights.IsValid(&error)) {
    throw ContractError("SolvePaperEquation7: invalid weights: " + error);
  }
  if (!(design_model.num_inputs() == 1 && design_model.num_outputs() == 1)) {
    throw ContractError("SolvePaperEquation7: the design model must be SISO");
  }
  const FirstOrderWeightSection& section =
      RequirePaperStructure(design_model.num_states(), weights, "SolvePaperEquation7");
  PaperGains gains;
  FillInverseFilter(section, weights.input.r, &gains);
  const double beta = section.beta_s;
  const Eigen::Index n = design_model.num_states();
  Eigen::MatrixXd Ae = Eigen::MatrixXd::Zero(n + 1, n + 1);
  Ae(0, 0) = -1.0 / beta;
  Ae.block(1, 0, n, 1) = design_model.B * gains.c;
  Ae.bottomRightCorner(n, n) = design_model.A;
  Eigen::MatrixXd Be(n + 1, 1);
  Be(0, 0) = 1.0;
  Be.bottomRows(n) = design_model.B * gains.d;
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n + 1, n + 1);
  Q.bottomRightCorner(n, n) = weights.output.q * design_model.C.transpose() * design_model.C;
  const RiccatiSolution solution =
      SolveContinuousRiccati(Ae, Be, Q, Eigen::MatrixXd::Identity(1, 1));
  gains.Kz = solution.K(0, 0);
  gains.Kx = solution.K(0, 1);
  gains.Kv = solution.K(0, 2);
  gains.Uz = gains.d * gains.Kz - gains.c;
  gains.Ux = gains.d * gains.Kx;
  gains.Uv = gains.d * gains.Kv;
  return gains;
}

}  // namespace frlq
