// The FRLQ synthesis differentiated by hand, stage by stage, each stage the product rule applied
// to the formula that builds it (frequency_weight.cc, augmentation.cc, controller.cc): nothing
// here is a finite difference, so the derivatives are exact to rounding.
#include "control/frlq_sensitivity.h"

#include <string>
#include <variant>

#include "control/controller.h"
#include "control/riccati_sensitivity.h"
#include "core/input_error.h"

namespace frlq {
namespace {

using Eigen::MatrixXd;

// A realization and its tangent, carried together through the cascade.
struct Dual {
  MatrixXd A, B, C, D;
  MatrixXd dA, dB, dC, dD;
};

// SectionRealization (frequency_weight.cc) and its derivative.
//   first order:  A = -1/a, B = 1, C = (a - b)/a^2, D = b/a
//   second order: A = [0 1; -w^2 -2 zd w], B = [0; 1], C = [0, 2 (zn - zd) w], D = 1
Dual SectionDual(const WeightSection& section, const WeightSection& direction,
                 std::size_t index) {
  Dual s;
  if (const auto* first = std::get_if<FirstOrderWeightSection>(&section)) {
    const auto* d = std::get_if<FirstOrderWeightSection>(&direction);
    Require(d != nullptr, "InputWeightRealizationTangent: direction section " +
                              std::to_string(index) + " is not first order like the weight's");
    const double a = first->alpha_s, b = first->beta_s, da = d->alpha_s, db = d->beta_s;
    s.A = MatrixXd::Constant(1, 1, -1.0 / a);
    s.B = MatrixXd::Constant(1, 1, 1.0);
    s.C = MatrixXd::Constant(1, 1, (a - b) / (a * a));
    s.D = MatrixXd::Constant(1, 1, b / a);
    s.dA = MatrixXd::Constant(1, 1, da / (a * a));
    s.dB = MatrixXd::Zero(1, 1);
    s.dC = MatrixXd::Constant(1, 1, (da - db) / (a * a) - 2.0 * (a - b) * da / (a * a * a));
    s.dD = MatrixXd::Constant(1, 1, db / a - b * da / (a * a));
    return s;
  }
  const auto& second = std::get<SecondOrderWeightSection>(section);
  const auto* d = std::get_if<SecondOrderWeightSection>(&direction);
  Require(d != nullptr, "InputWeightRealizationTangent: direction section " +
                            std::to_string(index) + " is not second order like the weight's");
  const double w = second.frequency_rad_s, zn = second.numerator_damping,
               zd = second.denominator_damping;
  const double dw = d->frequency_rad_s, dzn = d->numerator_damping, dzd = d->denominator_damping;
  s.A.resize(2, 2);
  s.A << 0.0, 1.0, -w * w, -2.0 * zd * w;
  s.B.resize(2, 1);
  s.B << 0.0, 1.0;
  s.C.resize(1, 2);
  s.C << 0.0, 2.0 * (zn - zd) * w;
  s.D = MatrixXd::Identity(1, 1);
  s.dA.resize(2, 2);
  s.dA << 0.0, 0.0, -2.0 * w * dw, -2.0 * (dzd * w + zd * dw);
  s.dB = MatrixXd::Zero(2, 1);
  s.dC.resize(1, 2);
  s.dC << 0.0, 2.0 * ((dzn - dzd) * w + (zn - zd) * dw);
  s.dD = MatrixXd::Zero(1, 1);
  return s;
}

// SeriesSiso(first, second) (frequency_weight.cc) and its derivative.
Dual SeriesDual(const Dual& f, const Dual& g) {
  const Eigen::Index n1 = f.A.rows(), n2 = g.A.rows();
  Dual s;
  s.A = MatrixXd::Zero(n1 + n2, n1 + n2);
  s.dA = MatrixXd::Zero(n1 + n2, n1 + n2);
  s.A.topLeftCorner(n1, n1) = f.A;
  s.dA.topLeftCorner(n1, n1) = f.dA;
  s.A.bottomLeftCorner(n2, n1) = g.B * f.C;
  s.dA.bottomLeftCorner(n2, n1) = g.dB * f.C + g.B * f.dC;
  s.A.bottomRightCorner(n2, n2) = g.A;
  s.dA.bottomRightCorner(n2, n2) = g.dA;
  s.B.resize(n1 + n2, 1);
  s.dB.resize(n1 + n2, 1);
  s.B.topRows(n1) = f.B;
  s.dB.topRows(n1) = f.dB;
  s.B.bottomRows(n2) = g.B * f.D;
  s.dB.bottomRows(n2) = g.dB * f.D + g.B * f.dD;
  s.C.resize(1, n1 + n2);
  s.dC.resize(1, n1 + n2);
  s.C.leftCols(n1) = g.D * f.C;
  s.dC.leftCols(n1) = g.dD * f.C + g.D * f.dC;
  s.C.rightCols(n2) = g.C;
  s.dC.rightCols(n2) = g.dC;
  s.D = g.D * f.D;
  s.dD = g.dD * f.D + g.D * f.dD;
  return s;
}

}  // namespace

StateSpaceTangent InputWeightRealizationTangent(const InputWeight& weight,
                                                const InputWeight& direction) {
  std::string error;
  Require(weight.IsValid(&error), "InputWeightRealizationTangent: invalid weight: " + error);
  Require(direction.sections.size() == weight.sections.size(),
          "InputWeightRealizationTangent: the direction has " +
              std::to_string(direction.sections.size()) + " sections, the weight " +
              std::to_string(weight.sections.size()));
  Dual total;
  total.A = MatrixXd::Zero(0, 0);
  total.dA = MatrixXd::Zero(0, 0);
  total.B = MatrixXd::Zero(0, 1);
  total.dB = MatrixXd::Zero(0, 1);
  total.C = MatrixXd::Zero(1, 0);
  total.dC = MatrixXd::Zero(1, 0);
  total.D = MatrixXd::Identity(1, 1);
  total.dD = MatrixXd::Zero(1, 1);
  for (std::size_t i = 0; i < weight.sections.size(); ++i) {
    total = SeriesDual(total, SectionDual(weight.sections[i], direction.sections[i], i));
  }
  // r folded into the output: C r, D r.
  StateSpaceTangent t;
  t.dA = total.dA;
  t.dB = total.dB;
  t.dC = direction.r * total.C + weight.r * total.dC;
  t.dD = direction.r * total.D + weight.r * total.dD;
  return t;
}

FrlqWeights ZeroWeightDirection(const FrlqWeights& weights) {
  FrlqWeights d = weights;
  d.input.r = 0.0;
  for (WeightSection& section : d.input.sections) {
    if (auto* first = std::get_if<FirstOrderWeightSection>(&section)) {
      *first = FirstOrderWeightSection{0.0, 0.0};
    } else {
      section = SecondOrderWeightSection{0.0, 0.0, 0.0};
    }
  }
  d.output.q = 0.0;
  d.output.integral_weight = 0.0;
  return d;
}

// AugmentPlant (augmentation.cc): Aa = [A 0 0; 0 Aw 0; C 0 0], Ba = [B; Bw; 0],
// Q = blkdiag(q C'C, Cw'Cw, q_i), N = [0; Cw'Dw; 0], R = Dw'Dw.
AugmentedPlantTangent AugmentPlantTangent(const StateSpace& design_model,
                                          const FrlqWeights& weights,
                                          const FrlqWeights& direction) {
  Require(weights.output.has_integral_action() || direction.output.integral_weight == 0.0,
          "AugmentPlantTangent: a direction in integral_weight at weights without integral "
          "action changes the augmented plant's structure");
  const StateSpace weight = weights.input.Realization();
  const StateSpaceTangent dw = InputWeightRealizationTangent(weights.input, direction.input);
  const Eigen::Index n = design_model.num_states();
  const Eigen::Index nw = weight.num_states();
  const Eigen::Index ni = weights.output.has_integral_action() ? 1 : 0;
  const Eigen::Index na = n + nw + ni;
  AugmentedPlantTangent t;
  t.dA = MatrixXd::Zero(na, na);
  t.dA.block(n, n, nw, nw) = dw.dA;
  t.dB = MatrixXd::Zero(na, 1);
  t.dB.middleRows(n, nw) = dw.dB;
  t.dQ = MatrixXd::Zero(na, na);
  t.dQ.topLeftCorner(n, n) =
      direction.output.q * design_model.C.transpose() * design_model.C;
  t.dQ.block(n, n, nw, nw) = dw.dC.transpose() * weight.C + weight.C.transpose() * dw.dC;
  if (ni == 1) t.dQ(n + nw, n + nw) = direction.output.integral_weight;
  t.dN = MatrixXd::Zero(na, 1);
  t.dN.middleRows(n, nw) = dw.dC.transpose() * weight.D + weight.C.transpose() * dw.dD;
  t.dR = dw.dD.transpose() * weight.D + weight.D.transpose() * dw.dD;
  return t;
}

// MakeFrlqController (controller.cc): Cc = [-Kz, -Ki], Dc = [Kx d, -Kx],
// Ac = [Aw + Bw Cc_w, Bw Cc_i; 0 0], Bc = [Bw Dc; -1, C], with d the fixed rest state.
StateSpaceTangent FrlqControllerTangent(const AugmentedPlant& augmented,
                                        const Eigen::Ref<const Eigen::MatrixXd>& K,
                                        const AugmentedPlantTangent& plant_tangent,
                                        const Eigen::Ref<const Eigen::MatrixXd>& dK) {
  const Eigen::Index n = augmented.num_plant_states;
  const Eigen::Index nw = augmented.num_weight_states;
  const Eigen::Index ni = augmented.num_integrator_states;
  const Eigen::Index na = augmented.num_states();
  Require(K.rows() == 1 && K.cols() == na && dK.rows() == 1 && dK.cols() == na,
          "FrlqControllerTangent: K and dK must be 1x" + std::to_string(na));
  const MatrixXd A = augmented.system.A.topLeftCorner(n, n);
  const MatrixXd C = augmented.system.C.block(0, 0, 1, n);
  const MatrixXd Bw = augmented.system.B.middleRows(n, nw);
  const MatrixXd dAw = plant_tangent.dA.block(n, n, nw, nw);
  const MatrixXd dBw = plant_tangent.dB.middleRows(n, nw);
  Eigen::VectorXd d = RestStateWithUnitOutput(A, C);
  if (d.size() == 0) d = Eigen::VectorXd::Zero(n);
  const Eigen::Index nc = nw + ni;
  MatrixXd Cc = MatrixXd::Zero(1, nc), Dc = MatrixXd::Zero(1, 1 + n);
  Cc.leftCols(nw) = -K.middleCols(n, nw);
  Cc.rightCols(ni) = -K.rightCols(ni);
  Dc(0, 0) = (K.leftCols(n) * d)(0, 0);
  Dc.rightCols(n) = -K.leftCols(n);
  StateSpaceTangent t;
  t.dC = MatrixXd::Zero(1, nc);
  t.dC.leftCols(nw) = -dK.middleCols(n, nw);
  t.dC.rightCols(ni) = -dK.rightCols(ni);
  t.dD = MatrixXd::Zero(1, 1 + n);
  t.dD(0, 0) = (dK.leftCols(n) * d)(0, 0);
  t.dD.rightCols(n) = -dK.leftCols(n);
  t.dA = MatrixXd::Zero(nc, nc);
  t.dA.topRows(nw) = dBw * Cc + Bw * t.dC;
  t.dA.topLeftCorner(nw, nw) += dAw;
  t.dB = MatrixXd::Zero(nc, 1 + n);
  t.dB.topRows(nw) = dBw * Dc + Bw * t.dD;
  return t;
}

std::vector<FrlqSynthesisDerivative> DifferentiateFrlqSynthesis(
    const StateSpace& design_model, const FrlqSynthesis& synthesis,
    const std::vector<FrlqWeights>& directions) {
  Require(synthesis.ok(), "DifferentiateFrlqSynthesis: the synthesis did not succeed (" +
                              std::string(ToString(synthesis.status)) + ")");
  const AugmentedPlant& aug = synthesis.augmented;
  const ContinuousRiccatiSensitivity sensitivity(aug.system.A, aug.system.B, aug.R,
                                                 synthesis.riccati.X, synthesis.K);
  std::vector<FrlqSynthesisDerivative> out;
  out.reserve(directions.size());
  for (const FrlqWeights& direction : directions) {
    const AugmentedPlantTangent t = AugmentPlantTangent(design_model, synthesis.weights, direction);
    const RiccatiDerivative d = sensitivity.Differentiate({t.dA, t.dB, t.dQ, t.dR, t.dN});
    FrlqSynthesisDerivative result;
    result.dK = d.dK;
    result.riccati_relative_residual = d.relative_residual;
    result.controller = FrlqControllerTangent(aug, synthesis.K, t, d.dK);
    out.push_back(std::move(result));
  }
  return out;
}

}  // namespace frlq
