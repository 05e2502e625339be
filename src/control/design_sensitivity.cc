// Forward sensitivities of the design evaluation. The loop is built exactly as in
// DesignEvaluator::Fill (design_evaluator.cc, w = [x; xc; r]); each block of the transition
// matrix F and of the output map O is linear in the sampled controller's matrices, so their
// derivatives are the same blocks filled with the controller's tangent. The step is propagated
// sample by sample with all P sensitivities at once: W_k = [w_k, dw_k^1 .. dw_k^P],
// W_{k+1} = F W_k + [0, dF^1 w_k, .., dF^P w_k] (one m×m by m×(P+1) product and one (P m)×m
// mat-vec per sample).
#include "control/design_sensitivity.h"

#include <cmath>
#include <complex>
#include <numbers>

#include "core/input_error.h"
#include "linear/discretization.h"

namespace frlq {

namespace internal {

struct DesignSensitivityAccess {
  static DesignSensitivity Compute(const DesignEvaluator& e, DesignEvaluation value,
                                   const StateSpace& continuous_controller,
                                   const std::vector<StateSpaceTangent>& continuous_tangents);
};

}  // namespace internal

namespace {

using Eigen::MatrixXd;
using cd = std::complex<double>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Derivative of expm(G) along dG: the top-right block of expm([G dG; 0 G]) (Van Loan 1978).
MatrixXd ExponentialTangent(const MatrixXd& G, const MatrixXd& dG) {
  const Eigen::Index s = G.rows();
  MatrixXd block = MatrixXd::Zero(2 * s, 2 * s);
  block.topLeftCorner(s, s) = G;
  block.topRightCorner(s, s) = dG;
  block.bottomRightCorner(s, s) = G;
  return MatrixExponential(block).topRightCorner(s, s);
}

// C(s) = D + C (sI - A)^{-1} B (1×3) and its derivatives along the tangents (P×3).
struct ControllerResponse {
  Eigen::RowVector3cd value;
  Eigen::MatrixXcd tangent;  // P×3
};
ControllerResponse ControllerResponseAt(const StateSpace& c,
                                        const std::vector<StateSpaceTangent>& tangents, cd s) {
  const Eigen::Index nc = c.num_states();
  const Eigen::Index P = static_cast<Eigen::Index>(tangents.size());
  ControllerResponse out;
  out.value = c.D.row(0).cast<cd>();
  out.tangent.resize(P, 3);
  for (Eigen::Index j = 0; j < P; ++j) out.tangent.row(j) = tangents[j].dD.row(0).cast<cd>();
  if (nc == 0) return out;
  const Eigen::MatrixXcd M = s * Eigen::MatrixXcd::Identity(nc, nc) - c.A.cast<cd>();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
  const Eigen::MatrixXcd X = lu.solve(c.B.cast<cd>());                    // nc×3
  const Eigen::RowVectorXcd Y = c.C.row(0).cast<cd>() * lu.inverse();  // C M^-1 (nc <= 4)
  out.value += c.C.row(0).cast<cd>() * X;
  for (Eigen::Index j = 0; j < P; ++j) {
    const StateSpaceTangent& t = tangents[j];
    out.tangent.row(j) += t.dC.row(0).cast<cd>() * X +
                          Y * (t.dA.cast<cd>() * X + t.dB.cast<cd>());
  }
  return out;
}

// d|h| = Re(conj(h) dh)/|h|.
double AbsTangent(cd h, cd dh) {
  const double a = std::abs(h);
  return a > 0.0 ? (std::conj(h) * dh).real() / a : 0.0;
}

}  // namespace

StateSpaceTangent DiscretizeControllerTangent(const StateSpace& controller,
                                              const StateSpaceTangent& tangent, double rate_hz,
                                              ControllerDiscretization method) {
  Require(std::isfinite(rate_hz) && rate_hz > 0.0,
          "DiscretizeControllerTangent: rate_hz must be finite and > 0");
  const double T = 1.0 / rate_hz;
  const Eigen::Index n = controller.num_states(), m = controller.num_inputs();
  if (n == 0) return tangent;  // a static gain is the same law at any rate
  StateSpaceTangent out;
  out.dC = tangent.dC;
  out.dD = tangent.dD;
  if (method == ControllerDiscretization::kZeroOrderHold) {
    // expm([A B; 0 0] T) = [Ad Bd; 0 I] (DiscretizeZeroOrderHold).
    MatrixXd G = MatrixXd::Zero(n + m, n + m), dG = MatrixXd::Zero(n + m, n + m);
    G.topLeftCorner(n, n) = controller.A * T;
    G.topRightCorner(n, m) = controller.B * T;
    dG.topLeftCorner(n, n) = tangent.dA * T;
    dG.topRightCorner(n, m) = tangent.dB * T;
    const MatrixXd dE = ExponentialTangent(G, dG);
    out.dA = dE.topLeftCorner(n, n);
    out.dB = dE.topRightCorner(n, m);
    return out;
  }
  // Tustin (DiscretizeTustin, h = T): M = I - (h/2) A, Ad = M^-1 (I + (h/2) A), Bd = h M^-1 B,
  // Cd = C M^-1, Dd = D + (h/2) C M^-1 B; d(M^-1) = M^-1 (h/2) dA M^-1.
  const double h = T;
  const MatrixXd I = MatrixXd::Identity(n, n);
  const Eigen::PartialPivLU<MatrixXd> lu(I - (h / 2.0) * controller.A);
  const MatrixXd Ad = lu.solve(I + (h / 2.0) * controller.A);
  const MatrixXd MinvB = lu.solve(controller.B);
  const MatrixXd Minv = lu.inverse();
  const MatrixXd Cd = controller.C * Minv;
  out.dA = lu.solve((h / 2.0) * tangent.dA * (Ad + I));
  const MatrixXd dMinvB = lu.solve(tangent.dB + (h / 2.0) * tangent.dA * MinvB);
  out.dB = h * dMinvB;
  out.dC = tangent.dC * Minv + (h / 2.0) * Cd * tangent.dA * Minv;
  out.dD = tangent.dD + (h / 2.0) * (tangent.dC * MinvB + controller.C * dMinvB);
  return out;
}

namespace internal {

DesignSensitivity DesignSensitivityAccess::Compute(
    const DesignEvaluator& ev, DesignEvaluation value, const StateSpace& continuous_controller,
    const std::vector<StateSpaceTangent>& continuous_tangents) {
  DesignSensitivity out;
  out.value = std::move(value);
  const EvaluationOptions& options = ev.options_;
  const bool sampled = options.implementation == ControllerImplementation::kSampledData;
  const StateSpace controller =
      sampled ? DiscretizeController(continuous_controller, options.servo_rate_hz,
                                     options.discretization)
              : continuous_controller;
  std::vector<StateSpaceTangent> tangents;
  tangents.reserve(continuous_tangents.size());
  for (const StateSpaceTangent& t : continuous_tangents) {
    tangents.push_back(sampled ? DiscretizeControllerTangent(continuous_controller, t,
                                                             options.servo_rate_hz,
                                                             options.discretization)
                               : t);
  }
  const Eigen::Index n = ev.Ap_.rows();
  const Eigen::Index nc = controller.num_states();
  const Eigen::Index m = n + nc + 1;
  const Eigen::Index P = static_cast<Eigen::Index>(tangents.size());
  const Eigen::Index N = ev.num_samples_;
  const double T = ev.sample_time_s_;
  const double r = ev.spec_.travel_m;

  // ---- the loop and its tangents (as in DesignEvaluator::Fill) ----
  const auto fill = [&](const MatrixXd& Ac, const MatrixXd& Bc, const MatrixXd& Cc,
                        const MatrixXd& Dc, bool with_plant, MatrixXd& F, Eigen::RowVectorXd& u) {
    F.setZero(m, m);
    const double dr = Dc(0, 0), dp = Dc(0, 1), dv = Dc(0, 2);
    if (with_plant) F.topLeftCorner(n, n) = ev.Ap_;
    F.topLeftCorner(n, n).noalias() += ev.b_ * (dp * ev.cp_ + dv * ev.cv_);
    F.block(0, n, n, nc).noalias() = ev.b_ * Cc.row(0);
    F.block(0, m - 1, n, 1) = dr * ev.b_;
    F.block(n, 0, nc, n).noalias() = Bc.col(1) * ev.cp_;
    F.block(n, 0, nc, n).noalias() += Bc.col(2) * ev.cv_;
    F.block(n, n, nc, nc) = Ac;
    F.block(n, m - 1, nc, 1) = Bc.col(0);
    u.setZero(m);
    u.head(n) = dp * ev.cp_ + dv * ev.cv_;
    u.segment(n, nc) = Cc.row(0);
    u[m - 1] = dr;
  };
  MatrixXd F;
  Eigen::RowVectorXd u_row;
  fill(controller.A, controller.B, controller.C, controller.D, true, F, u_row);
  std::vector<MatrixXd> dF(P);
  MatrixXd dU(P, m);
  for (Eigen::Index j = 0; j < P; ++j) {
    Eigen::RowVectorXd du_row;
    fill(tangents[j].dA, tangents[j].dB, tangents[j].dC, tangents[j].dD, false, dF[j], du_row);
    dU.row(j) = du_row;
  }
  if (sampled) {
    F(m - 1, m - 1) = 1.0;
  } else {
    const MatrixXd G = F * T;
    for (Eigen::Index j = 0; j < P; ++j) dF[j] = ExponentialTangent(G, dF[j] * T);
    F = MatrixExponential(G);
  }
  // Sampled-data loop: the plant rows of dF^j are b times the command row's derivative dU^j
  // (F's plant block is Ap + b u_row), so dF^j w = [b (dU^j w); (controller rows of dF^j) w] and
  // only the nc controller rows need a product. The continuous loop's dF = d expm is dense.
  const Eigen::Index dense_rows = sampled ? nc : m;
  const Eigen::Index first_row = sampled ? n : 0;
  MatrixXd dF_stacked(P * dense_rows, m);
  for (Eigen::Index j = 0; j < P; ++j) {
    dF_stacked.middleRows(j * dense_rows, dense_rows) = dF[j].middleRows(first_row, dense_rows);
  }

  // ---- forward sensitivities of the step ----
  MatrixXd W = MatrixXd::Zero(m, P + 1), next(m, P + 1);
  W(m - 1, 0) = r;
  Eigen::VectorXd y(N), u(N);
  out.d_position.resize(N, P);
  out.d_command.resize(N, P);
  Eigen::VectorXd dFw(P * dense_rows), dUw(P);
  Eigen::RowVectorXd zy(P + 1), uu(P + 1);
  for (Eigen::Index k = 0; k < N; ++k) {
    // No allocation in this loop: every product goes into storage sized above.
    zy.noalias() = ev.cz_ * W.topRows(n);  // [y, dy^1..dy^P]
    uu.noalias() = u_row * W;
    dUw.noalias() = dU * W.col(0);
    y[k] = zy[0];
    u[k] = uu[0];
    out.d_position.row(k) = zy.tail(P);
    out.d_command.row(k) = uu.tail(P) + dUw.transpose();
    if (k + 1 == N) break;
    next.noalias() = F.lazyProduct(W);
    dFw.noalias() = dF_stacked * W.col(0);
    for (Eigen::Index j = 0; j < P; ++j) {
      next.col(j + 1).segment(first_row, dense_rows) += dFw.segment(j * dense_rows, dense_rows);
      if (sampled) next.col(j + 1).head(n) += dUw[j] * ev.b_;
    }
    W.swap(next);
  }

  // ---- metrics: derivative of the active sample ----
  const double sign = r >= 0.0 ? 1.0 : -1.0;
  const double ar = std::abs(r);
  Eigen::Index peak = 0, peak_u = 0, envelope_k = -1;
  double envelope = -1.0;
  const double envelope_from = ev.spec_.settling_time_s - T;
  for (Eigen::Index k = 0; k < N; ++k) {
    if (sign * y[k] > sign * y[peak]) peak = k;
    if (std::abs(u[k]) > std::abs(u[peak_u])) peak_u = k;
    const double t = static_cast<double>(k) * T;
    if (t > envelope_from && std::abs(y[k] - r) > envelope) {
      envelope = std::abs(y[k] - r);
      envelope_k = k;
    }
  }
  const auto sgn = [](double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); };
  out.d_overshoot_fraction = (sign * y[peak] - ar) / ar > 0.0
                                 ? Eigen::VectorXd(sign * out.d_position.row(peak).transpose() / ar)
                                 : Eigen::VectorXd(Eigen::VectorXd::Zero(P));
  out.d_peak_input = sgn(u[peak_u]) * out.d_command.row(peak_u).transpose();
  out.d_settling_envelope_m =
      envelope_k >= 0 ? Eigen::VectorXd(sgn(y[envelope_k] - r) *
                                        out.d_position.row(envelope_k).transpose())
                      : Eigen::VectorXd(Eigen::VectorXd::Zero(P));
  out.d_steady_state_error = sgn(y[N - 1] - r) * out.d_position.row(N - 1).transpose();

  // ---- disturbance amplitudes ----
  const double w_d = options.disturbance_frequency_rad_s;
  const cd s_d = sampled ? std::exp(cd(0.0, w_d * T)) : cd(0.0, w_d);
  const ControllerResponse C = ControllerResponseAt(controller, tangents, s_d);
  const cd rd = 1.0 - C.value[1] * ev.disturbance_Pp_ - C.value[2] * ev.disturbance_Pv_;
  out.d_position_disturbance_response_m = Eigen::VectorXd::Constant(P, kNaN);
  out.d_forward_disturbance_response_m = Eigen::VectorXd::Constant(P, kNaN);
  for (Eigen::Index j = 0; j < P; ++j) {
    const cd drd = -(C.tangent(j, 1) * ev.disturbance_Pp_ + C.tangent(j, 2) * ev.disturbance_Pv_);
    if (options.position_disturbance_amplitude_m > 0.0) {
      const cd h = ev.disturbance_Pz_ * C.value[1] / rd;
      const cd dh = ev.disturbance_Pz_ * (C.tangent(j, 1) * rd - C.value[1] * drd) / (rd * rd);
      out.d_position_disturbance_response_m[j] =
          AbsTangent(h, dh) * options.position_disturbance_amplitude_m;
    }
    if (options.forward_disturbance_amplitude > 0.0) {
      const cd h = ev.disturbance_Pz_ / rd;
      const cd dh = -ev.disturbance_Pz_ * drd / (rd * rd);
      out.d_forward_disturbance_response_m[j] =
          AbsTangent(h, dh) * options.forward_disturbance_amplitude;
    }
  }

  // ---- margins: implicit function at the active crossover ----
  out.d_phase_margin_deg = Eigen::VectorXd::Constant(P, kNaN);
  out.d_gain_margin_db = Eigen::VectorXd::Constant(P, kNaN);
  if (out.value.margins) {
    const double mT = sampled ? T : 0.0;
    const auto point = [&](double w) { return mT > 0.0 ? std::exp(cd(0.0, w * mT)) : cd(0.0, w); };
    const auto loop_at = [&](double w, ControllerResponse* response) {
      const ControllerResponse c = ControllerResponseAt(controller, tangents, point(w));
      const cd pp = ev.margin_plant_.Evaluate(w, 0), pv = ev.margin_plant_.Evaluate(w, 1);
      Eigen::VectorXcd dL(P);
      for (Eigen::Index j = 0; j < P; ++j) dL[j] = -(c.tangent(j, 1) * pp + c.tangent(j, 2) * pv);
      if (response != nullptr) *response = c;
      return std::make_pair(cd(-(c.value[1] * pp + c.value[2] * pv)), dL);
    };
    // dL/dω by a fourth-order central difference of the exact loop gain.
    const auto loop_slope = [&](double w) {
      const double hw = 1e-4 * w;
      const auto L = [&](double x) { return loop_at(x, nullptr).first; };
      return (-L(w + 2 * hw) + 8.0 * L(w + hw) - 8.0 * L(w - hw) + L(w - 2 * hw)) / (12.0 * hw);
    };
    const LoopMargins& mg = *out.value.margins;
    if (std::isfinite(mg.phase_margin_deg) && std::isfinite(mg.gain_crossover_rad_s)) {
      const double w = mg.gain_crossover_rad_s;
      const auto [L, dL] = loop_at(w, nullptr);
      const cd slope = loop_slope(w) / L;
      for (Eigen::Index j = 0; j < P; ++j) {
        const cd rel = dL[j] / L;
        const double dw = -rel.real() / slope.real();
        out.d_phase_margin_deg[j] = (180.0 / std::numbers::pi) * (rel.imag() + slope.imag() * dw);
      }
    } else {
      out.d_phase_margin_deg.setZero();
    }
    if (std::isfinite(mg.gain_margin_db) && std::isfinite(mg.phase_crossover_rad_s)) {
      const double w = mg.phase_crossover_rad_s;
      const auto [L, dL] = loop_at(w, nullptr);
      const cd slope = loop_slope(w) / L;
      for (Eigen::Index j = 0; j < P; ++j) {
        const cd rel = dL[j] / L;
        const double dw = -rel.imag() / slope.imag();
        out.d_gain_margin_db[j] = -(20.0 / std::numbers::ln10) * (rel.real() + slope.real() * dw);
      }
    } else {
      out.d_gain_margin_db.setZero();
    }
  }
  out.ok = true;
  return out;
}

}  // namespace internal

DesignSensitivity EvaluateFrlqSensitivity(const DesignEvaluator& evaluator,
                                          const FrlqWeights& weights,
                                          const std::vector<FrlqWeights>& directions) {
  DesignEvaluation value = evaluator.Evaluate(weights);
  if (!value.evaluated()) {
    DesignSensitivity out;
    out.value = std::move(value);
    out.message = "not evaluated: " + out.value.message;
    return out;
  }
  const FrlqSynthesis synthesis =
      SynthesizeFrlq(evaluator.design_model(), weights, evaluator.options().synthesis);
  std::vector<StateSpaceTangent> tangents;
  for (const FrlqSynthesisDerivative& d :
       DifferentiateFrlqSynthesis(evaluator.design_model(), synthesis, directions)) {
    tangents.push_back(d.controller);
  }
  return internal::DesignSensitivityAccess::Compute(evaluator, std::move(value),
                                                    synthesis.controller, tangents);
}

DesignSensitivity EvaluatePdSensitivity(const DesignEvaluator& evaluator, const PdGains& gains,
                                        const std::vector<PdGains>& directions) {
  DesignEvaluation value = evaluator.EvaluatePd(gains.kp_per_m, gains.kd_per_m_s);
  if (!value.evaluated()) {
    DesignSensitivity out;
    out.value = std::move(value);
    out.message = "not evaluated: " + out.value.message;
    return out;
  }
  std::vector<StateSpaceTangent> tangents;
  for (const PdGains& d : directions) {
    StateSpaceTangent t;
    t.dA = MatrixXd::Zero(0, 0);
    t.dB = MatrixXd::Zero(0, 3);
    t.dC = MatrixXd::Zero(1, 0);
    t.dD.resize(1, 3);
    t.dD << d.kp_per_m, -d.kp_per_m, -d.kd_per_m_s;
    tangents.push_back(t);
  }
  return internal::DesignSensitivityAccess::Compute(evaluator, std::move(value),
                                                    MakePdController(gains), tangents);
}

}  // namespace frlq
