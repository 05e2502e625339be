// Realisation choice (why real block-diagonal modal form):
// - Pole sensitivity. In the direct form the poles are the roots of one polynomial, whose
//   coefficients a_k are sums of products of poles; for poles clustered near z = 1 (a 1 kHz
//   controller with time constants of 5-100 ms has poles at 0.8-0.999) a relative change ε in
//   a_k moves a root by about ε·|a_k| / |∏(p_i - p_j)|, which for n = 3..5 clustered poles is
//   several orders of magnitude more than ε (measured in the export's quantization analysis).
//   In the modal form each pole is given directly by its own block (a, or σ and ω), so a
//   coefficient error δ moves that pole by at most ~δ: the best possible sensitivity.
// - Sections are decoupled: an overflow or a limit cycle stays in one section, and each section
//   can be scaled on its own (here: its input row and output entry to equal norm, so the states
//   use the same range as the signals they combine).
// - The same number of states as the controller (a minimal realisation; an SOS cascade per input
//   channel would need three copies of the states for the three inputs).
// - Cost: the transform T must be well conditioned. Repeated or nearly repeated poles make the
//   eigenvector matrix ill-conditioned; then the real Schur form (an orthogonal transform,
//   condition 1, poles still on the diagonal blocks) is used instead.
// Balanced realisation was not chosen: its A is dense (n² coefficients, each pole depending on
// all of them), and its benefit, good conditioning of the Gramians, the diagonal scaling of the
// modal sections gives for these low-order controllers as well.
#include "export/controller_realization.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "core/input_error.h"

namespace frlq {

bool RealizationOptions::IsValid(std::string* error) const {
  if (!(max_modal_condition >= 1.0) || !std::isfinite(max_modal_condition)) {
    if (error) *error = "RealizationOptions.max_modal_condition must be finite and >= 1";
    return false;
  }
  return true;
}

Eigen::VectorXd CharacteristicPolynomial(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  const Eigen::Index n = A.rows();
  Eigen::VectorXcd c = Eigen::VectorXcd::Zero(n + 1);
  c[0] = 1.0;
  if (n == 0) return Eigen::VectorXd::Ones(1);
  const Eigen::VectorXcd p = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index k = i + 1; k >= 1; --k) c[k] -= p[i] * c[k - 1];
  }
  return c.real();
}

Eigen::VectorXcd PolynomialRoots(const Eigen::Ref<const Eigen::VectorXd>& a) {
  Require(a.size() >= 1 && a[0] == 1.0, "PolynomialRoots: a[0] must be 1");
  const Eigen::Index n = a.size() - 1;
  if (n == 0) return Eigen::VectorXcd();
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  companion.row(0) = -a.tail(n).transpose();
  for (Eigen::Index i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
  return Eigen::EigenSolver<Eigen::MatrixXd>(companion, false).eigenvalues();
}

namespace {

double ConditionNumber(const Eigen::MatrixXd& T) {
  if (T.size() == 0) return 1.0;
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(T).singularValues();
  const double smallest = s[s.size() - 1];
  return smallest > 0.0 ? s[0] / smallest : std::numeric_limits<double>::infinity();
}

// Sections of a quasi-triangular matrix: a 2×2 block wherever the subdiagonal is non-zero.
std::vector<RealizationSection> SectionsOf(const Eigen::MatrixXd& A) {
  std::vector<RealizationSection> sections;
  for (Eigen::Index i = 0; i < A.rows();) {
    const bool pair = i + 1 < A.rows() && A(i + 1, i) != 0.0;
    sections.push_back({i, pair ? 2 : 1});
    i += pair ? 2 : 1;
  }
  return sections;
}

}  // namespace

ControllerRealization MakeModalRealization(
    const StateSpace& controller, const Eigen::Ref<const Eigen::VectorXd>& back_calculation_gain,
    const RealizationOptions& options) {
  std::string error;
  Require(controller.IsValid(&error), "MakeModalRealization: invalid controller: " + error);
  Require(controller.is_discrete(), "MakeModalRealization: the controller must be discrete");
  Require(options.IsValid(&error), "MakeModalRealization: " + error);
  const Eigen::Index n = controller.num_states();
  Require(back_calculation_gain.size() == 0 || back_calculation_gain.size() == n,
          "MakeModalRealization: back_calculation_gain must be empty or have one entry per state");

  ControllerRealization r;
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(n, n);
  r.form = "real_modal";
  if (n > 0) {
    Eigen::EigenSolver<Eigen::MatrixXd> eigen(controller.A, true);
    const Eigen::VectorXcd p = eigen.eigenvalues();
    const Eigen::MatrixXcd V = eigen.eigenvectors();
    Eigen::Index column = 0;
    // Real poles first (ascending), then pairs: a stable, readable order.
    std::vector<Eigen::Index> order;
    for (Eigen::Index i = 0; i < n; ++i) order.push_back(i);
    std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
      const bool ra = p[a].imag() == 0.0, rb = p[b].imag() == 0.0;
      if (ra != rb) return ra;
      if (p[a].real() != p[b].real()) return p[a].real() < p[b].real();
      return p[a].imag() > p[b].imag();
    });
    for (Eigen::Index i : order) {
      if (p[i].imag() == 0.0) {
        r.sections.push_back({column, 1});
        T.col(column++) = V.col(i).real().normalized();
      } else if (p[i].imag() > 0.0) {
        r.sections.push_back({column, 2});
        // A [vr vi] = [vr vi] [[σ, ω], [−ω, σ]] for A v = (σ + jω) v, v = vr + j vi.
        T.col(column++) = V.col(i).real();
        T.col(column++) = V.col(i).imag();
      }
    }
    Require(column == n, "MakeModalRealization: eigenvalues do not come in conjugate pairs");
    r.transform_condition = ConditionNumber(T);
    if (!(r.transform_condition <= options.max_modal_condition)) {
      r.form = "real_schur";
      Eigen::RealSchur<Eigen::MatrixXd> schur(controller.A);
      T = schur.matrixU();
      r.sections = SectionsOf(schur.matrixT());
      r.transform_condition = 1.0;
    }
  }
  StateSpace& s = r.system;
  s.sample_time_s = controller.sample_time_s;
  s.input_names = controller.input_names;
  s.output_names = controller.output_names;
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(T);
  s.A = n ? Eigen::MatrixXd(lu.solve(controller.A * T)) : Eigen::MatrixXd(0, 0);
  s.B = n ? Eigen::MatrixXd(lu.solve(controller.B)) : Eigen::MatrixXd(0, controller.num_inputs());
  s.C = controller.C * T;
  s.D = controller.D;
  Eigen::VectorXd L = back_calculation_gain.size() ? Eigen::VectorXd(lu.solve(back_calculation_gain))
                                                   : Eigen::VectorXd();
  // Clean the structural zeros of the blocks (rounding in T^-1 A T) and fix the sections.
  if (r.form == "real_modal") {
    Eigen::MatrixXd blocks = Eigen::MatrixXd::Zero(n, n);
    for (const RealizationSection& section : r.sections) {
      const Eigen::Index i = section.offset;
      if (section.size == 2) {
        const double sigma = 0.5 * (s.A(i, i) + s.A(i + 1, i + 1));
        const double omega = 0.5 * (s.A(i, i + 1) - s.A(i + 1, i));
        blocks(i, i) = blocks(i + 1, i + 1) = sigma;
        blocks(i, i + 1) = omega;
        blocks(i + 1, i) = -omega;
      } else {
        blocks(i, i) = s.A(i, i);
      }
    }
    s.A = blocks;
  } else if (n > 0) {
    Eigen::RealSchur<Eigen::MatrixXd> schur(controller.A);
    s.A = schur.matrixT();
    s.A.triangularView<Eigen::StrictlyLower>().setZero();
    for (const RealizationSection& section : r.sections) {
      if (section.size == 2) {
        s.A(section.offset + 1, section.offset) = schur.matrixT()(section.offset + 1, section.offset);
      }
    }
  }
  // Scale each section so that its input row and its output entries have equal norm.
  for (const RealizationSection& section : r.sections) {
    const double b = s.B.middleRows(section.offset, section.size).norm();
    const double c = s.C.middleCols(section.offset, section.size).norm();
    if (!(b > 0.0) || !(c > 0.0) || r.form != "real_modal") continue;
    const double scale = std::sqrt(b / c);  // new state = old state / scale
    s.B.middleRows(section.offset, section.size) /= scale;
    s.C.middleCols(section.offset, section.size) *= scale;
    T.middleCols(section.offset, section.size) *= scale;
    if (L.size()) L.segment(section.offset, section.size) /= scale;
  }
  for (std::size_t k = 0; k < r.sections.size(); ++k) {
    for (int i = 0; i < r.sections[k].size; ++i) {
      s.state_names.push_back("section_" + std::to_string(k) + "_" + std::to_string(i));
    }
  }
  r.T = T;
  r.back_calculation_gain = L;

  // Difference equations per input.
  const Eigen::Index m = s.num_inputs();
  r.denominator = CharacteristicPolynomial(s.A);
  for (Eigen::Index j = 0; j < m; ++j) {
    Eigen::VectorXd num = s.D(0, j) * r.denominator;
    if (n > 0) {
      num += CharacteristicPolynomial(s.A - s.B.col(j) * s.C) - r.denominator;
    }
    r.numerators.push_back(num);
    if (r.form != "real_modal") continue;
    for (std::size_t k = 0; k < r.sections.size(); ++k) {
      const RealizationSection& section = r.sections[k];
      SectionCoefficients c;
      c.input = static_cast<int>(j);
      c.section = static_cast<int>(k);
      const Eigen::Index o = section.offset;
      if (section.size == 1) {
        c.a1 = -s.A(o, o);
        c.b1 = s.C(0, o) * s.B(o, j);
      } else {
        const double sigma = s.A(o, o), omega = s.A(o, o + 1);
        const double c1 = s.C(0, o), c2 = s.C(0, o + 1), b1 = s.B(o, j), b2 = s.B(o + 1, j);
        const double cb = c1 * b1 + c2 * b2;
        c.a1 = -2.0 * sigma;
        c.a2 = sigma * sigma + omega * omega;
        c.b1 = cb;
        c.b2 = -sigma * cb + omega * (c1 * b2 - c2 * b1);
      }
      r.section_coefficients.push_back(c);
    }
  }
  return r;
}

}  // namespace frlq
