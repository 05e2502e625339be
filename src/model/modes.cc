#include "model/modes.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "core/input_error.h"
#include "linear/balancing.h"

namespace frlq {
namespace {

// A pole is treated as real when |Im| is below this fraction of |s| (plus an absolute floor):
// the QR algorithm returns real eigenvalues of a real matrix exactly real, so this only guards
// against round-off in nearly-critical pairs.
constexpr double kRealPoleRelativeTolerance = 1e-9;

// W'N (zero eigenspace, left vs right) with reciprocal condition number below this is treated as
// singular: the zero eigenvalue is defective (a Jordan block), G(s) has a double pole at 0 that
// is not a pure integrator chain, and K_v is undefined.
constexpr double kDefectiveRcond = 1e-12;

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

const char* ToString(ModeKind kind) {
  switch (kind) {
    case ModeKind::kRigidBody:
      return "rigid body";
    case ModeKind::kOscillatory:
      return "oscillatory";
    case ModeKind::kRealPole:
      return "real pole";
  }
  return "?";
}

const char* ToString(LowFrequencyGainStatus status) {
  switch (status) {
    case LowFrequencyGainStatus::kOk:
      return "ok";
    case LowFrequencyGainStatus::kNoIntegrator:
      return "no integrator";
    case LowFrequencyGainStatus::kDefective:
      return "defective zero pole";
  }
  return "?";
}

bool ModeAnalysisOptions::IsValid(std::string* error) const {
  if (!(zero_pole_tolerance_rad_s > 0.0) || !std::isfinite(zero_pole_tolerance_rad_s)) {
    if (error) {
      *error = "zero_pole_tolerance_rad_s = " + std::to_string(zero_pole_tolerance_rad_s) +
               ": must be > 0";
    }
    return false;
  }
  if (!(name_share_threshold > 0.0 && name_share_threshold < 1.0)) {
    if (error) {
      *error =
          "name_share_threshold = " + std::to_string(name_share_threshold) + ": must be in (0, 1)";
    }
    return false;
  }
  return true;
}

BalancedEigenDecomposition EigenDecomposeBalanced(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  Require(A.rows() == A.cols(), "EigenDecomposeBalanced: A must be square");
  const BalancedMatrix balanced = BalanceMatrix(A);
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(balanced.balanced, true);
  Require(solver.info() == Eigen::Success, "EigenDecomposeBalanced: QR iteration did not converge");
  BalancedEigenDecomposition result;
  result.eigenvalues = solver.eigenvalues();
  // A_b w = s w with A_b = D^{-1} A D  =>  A (D w) = s (D w).
  result.eigenvectors =
      balanced.scaling.cast<std::complex<double>>().asDiagonal() * solver.eigenvectors();
  for (Eigen::Index k = 0; k < result.eigenvectors.cols(); ++k) {
    const double norm = result.eigenvectors.col(k).norm();
    if (norm > 0.0) result.eigenvectors.col(k) /= norm;
  }
  return result;
}

// Mode naming. Each eigenvector is weighted by energy: kinetic energy share of coordinate k is
// Re(conj(v_k) (M v)_k) with v the velocity part (for a zero pole, the position part: the rigid
// motion's velocity is proportional to it). For real poles the armature's magnetic energy
// 1/2 L |i|^2 joins in, so that the electrical pole is recognized. Coordinates moving against
// the largest one (negative real part of v_k conj(v_ref)) are listed after "vs".
ModeAnalysis AnalyzeModes(const SecondOrderModel<double>& model,
                          const std::vector<std::string>& coordinate_groups,
                          const ModeAnalysisOptions& options) {
  std::string error;
  Require(options.IsValid(&error), "AnalyzeModes: invalid options: " + error);
  const Eigen::Index n = model.num_coordinates();
  Require(coordinate_groups.empty() || coordinate_groups.size() == static_cast<std::size_t>(n),
          "AnalyzeModes: coordinate_groups must be empty or one per coordinate");
  const StateSpace system = SecondOrderToStateSpace(model);
  const BalancedEigenDecomposition decomposition = EigenDecomposeBalanced(system.A);
  const Eigen::Index offset = model.has_motor() ? 1 : 0;
  const Eigen::MatrixXcd M = model.M.cast<std::complex<double>>();

  ModeAnalysis analysis;
  for (Eigen::Index e = 0; e < decomposition.eigenvalues.size(); ++e) {
    const std::complex<double> pole = decomposition.eigenvalues[e];
    const double magnitude = std::abs(pole);
    const bool is_zero = magnitude < options.zero_pole_tolerance_rad_s;
    const bool is_real = std::abs(pole.imag()) <= kRealPoleRelativeTolerance * magnitude + 1e-300;
    if (!is_zero && !is_real && pole.imag() < 0.0) continue;  // report each pair once
    Mode mode;
    mode.pole = is_real || is_zero ? std::complex<double>(pole.real(), 0.0) : pole;
    mode.frequency_rad_s = is_zero ? 0.0 : magnitude;
    mode.frequency_hz = mode.frequency_rad_s / (2.0 * std::numbers::pi);
    mode.kind =
        is_zero ? ModeKind::kRigidBody : (is_real ? ModeKind::kRealPole : ModeKind::kOscillatory);
    mode.damping_ratio = is_zero ? 0.0 : -pole.real() / magnitude;

    const Eigen::VectorXcd v = decomposition.eigenvectors.col(e);
    Eigen::VectorXcd motion(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      motion[k] = is_zero ? v[offset + 2 * k] : v[offset + 2 * k + 1];
    }
    const Eigen::VectorXcd momentum = M * motion;
    std::vector<std::pair<std::string, double>> shares;
    double total = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) {
      const double energy = std::max(0.0, (std::conj(motion[k]) * momentum[k]).real());
      shares.emplace_back(model.coordinate_names[static_cast<std::size_t>(k)], energy);
      total += energy;
    }
    if (model.has_motor() && mode.kind == ModeKind::kRealPole) {
      const double magnetic = model.inductance_h * std::norm(v[0]);
      shares.emplace_back(model.current_state_name, magnetic);
      total += magnetic;
    }
    if (total > 0.0) {
      for (auto& share : shares) share.second /= total;
    }
    std::vector<std::size_t> order(shares.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&shares](std::size_t a, std::size_t b) {
      return shares[a].second > shares[b].second;
    });
    for (std::size_t k : order) mode.energy_shares.push_back(shares[k]);

    // Name.
    const std::size_t lead = order.front();
    std::vector<std::string> with, against;
    std::string group;
    const bool lead_is_coordinate = lead < static_cast<std::size_t>(n);
    if (lead_is_coordinate && !coordinate_groups.empty()) group = coordinate_groups[lead];
    for (std::size_t k : order) {
      if (shares[k].second < options.name_share_threshold && k != lead) continue;
      if (k >= static_cast<std::size_t>(n)) {
        with.push_back("armature current");
        continue;
      }
      bool opposite = false;
      if (lead_is_coordinate && k != lead) {
        opposite = (motion[static_cast<Eigen::Index>(k)] *
                    std::conj(motion[static_cast<Eigen::Index>(lead)]))
                       .real() < 0.0;
      }
      (opposite ? against : with).push_back(shares[k].first);
    }
    std::string what = Join(with);
    if (!against.empty()) what += " vs " + Join(against);
    switch (mode.kind) {
      case ModeKind::kRigidBody:
        mode.name = "rigid body: " + what;
        break;
      case ModeKind::kOscillatory:
        mode.name = (group.empty() ? "" : group + ": ") + what;
        break;
      case ModeKind::kRealPole:
        mode.name = (!lead_is_coordinate ? std::string("electrical: ")
                                         : std::string("real (mechanical time constant): ")) +
                    what;
        break;
    }
    analysis.modes.push_back(mode);
  }
  std::stable_sort(analysis.modes.begin(), analysis.modes.end(), [](const Mode& a, const Mode& b) {
    return a.frequency_rad_s < b.frequency_rad_s;
  });
  return analysis;
}

std::string ModeAnalysis::FullReport() const {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof(line), "%-12s %14s %12s %10s  %s\n", "kind", "pole (rad/s)",
                "freq (Hz)", "damping", "what moves (energy share >= 10 %)");
  out << line;
  for (const Mode& mode : modes) {
    char pole[64];
    if (mode.kind == ModeKind::kOscillatory) {
      std::snprintf(pole, sizeof(pole), "%.4g", mode.frequency_rad_s);
    } else {
      std::snprintf(pole, sizeof(pole), "%.4g", mode.pole.real());
    }
    std::snprintf(line, sizeof(line), "%-12s %14s %12.4g %10.3g  %s\n", ToString(mode.kind), pole,
                  mode.frequency_hz, mode.damping_ratio, mode.name.c_str());
    out << line;
  }
  return out.str();
}

// Zero poles and K_v. With N, W the right and left null spaces of A (A N = 0, W'A = 0) and the
// zero eigenvalue semisimple, Pi = N (W'N)^{-1} W' is the spectral projector onto the zero
// eigenspace and (sI - A)^{-1} = Pi/s + (sI - A)^{-1}(I - Pi), the second term analytic at 0
// with value -A^D (Drazin inverse, A^D = (A + Pi)^{-1} - Pi). Hence
//   s G(s) = C Pi B + s (D - C A^D B) + O(s^2),
// K_v = C Pi B and the first-order fit s G ~ b/(s + a) has a = -K_v / (D - C A^D B).
// Everything is computed on the balanced A (exact power-of-2 similarity) because a belt-axis A spans
// ~14 decades and an SVD of the raw matrix cannot separate its zero singular values.
LowFrequencyGain ComputeLowFrequencyGain(const StateSpace& system, Eigen::Index output,
                                         Eigen::Index input, double rank_tolerance) {
  Require(!system.is_discrete(), "ComputeLowFrequencyGain: continuous systems only");
  Require(output >= 0 && output < system.num_outputs() && input >= 0 && input < system.num_inputs(),
          "ComputeLowFrequencyGain: output/input index out of range");
  Require(rank_tolerance > 0.0, "ComputeLowFrequencyGain: rank_tolerance must be > 0");
  const Eigen::Index n = system.num_states();
  const BalancedMatrix balanced = BalanceMatrix(system.A);
  const Eigen::MatrixXd& Ab = balanced.balanced;
  const Eigen::VectorXd& d = balanced.scaling;
  const Eigen::VectorXd Bb = d.cwiseInverse().asDiagonal() * system.B.col(input);
  const Eigen::RowVectorXd Cb = system.C.row(output) * d.asDiagonal();
  const double Dv = system.D(output, input);

  // Number of zero poles from the eigenvalues (more robust than singular-value gaps).
  const Eigen::VectorXcd poles = Eigen::EigenSolver<Eigen::MatrixXd>(Ab, false).eigenvalues();
  const double scale = std::max(1.0, Ab.cwiseAbs().maxCoeff());
  int zeros = 0;
  for (Eigen::Index k = 0; k < poles.size(); ++k) {
    if (std::abs(poles[k]) < rank_tolerance * scale) ++zeros;
  }
  LowFrequencyGain gain;
  gain.num_zero_poles = zeros;
  if (zeros == 0) {
    gain.status = LowFrequencyGainStatus::kNoIntegrator;
    gain.dc_gain = Dv - (Cb * Ab.partialPivLu().solve(Bb)).value();
    gain.message = "no pole at s = 0: DC gain G(0) = " + std::to_string(gain.dc_gain);
    return gain;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Ab, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::MatrixXd N = svd.matrixV().rightCols(zeros);
  const Eigen::MatrixXd W = svd.matrixU().rightCols(zeros);
  const Eigen::MatrixXd WtN = W.transpose() * N;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(WtN);
  if (lu.rcond() < kDefectiveRcond) {
    gain.status = LowFrequencyGainStatus::kDefective;
    gain.message = "the zero pole is defective (Jordan block): not a type-1 plant";
    return gain;
  }
  const Eigen::MatrixXd Pi = N * lu.solve(W.transpose());
  gain.velocity_constant = (Cb * Pi * Bb).value();
  const Eigen::MatrixXd drazin =
      (Ab + Pi).partialPivLu().solve(Eigen::MatrixXd::Identity(n, n)) - Pi;
  const double slope = Dv - (Cb * drazin * Bb).value();
  if (std::isfinite(slope) && slope * gain.velocity_constant < 0.0) {
    gain.equivalent_pole_rad_s = -gain.velocity_constant / slope;
    gain.equivalent_gain = gain.velocity_constant * gain.equivalent_pole_rad_s;
  }
  gain.status = LowFrequencyGainStatus::kOk;
  char text[256];
  std::snprintf(text, sizeof(text),
                "%d zero pole(s); K_v = lim s G(s) = %.6g; low-frequency fit %.6g/(s(s + %.6g))",
                zeros, gain.velocity_constant, gain.equivalent_gain, gain.equivalent_pole_rad_s);
  gain.message = text;
  return gain;
}

}  // namespace frlq
