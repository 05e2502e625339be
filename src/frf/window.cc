#include "frf/window.h"

#include <cmath>
#include <string>
#include <vector>

#include "core/input_error.h"

namespace frlq::frf {

const char* ToString(WindowKind kind) {
  switch (kind) {
    case WindowKind::kRectangular: return "rectangular";
    case WindowKind::kHann: return "hann";
    case WindowKind::kHamming: return "hamming";
    case WindowKind::kBlackman: return "blackman";
    case WindowKind::kFlatTop: return "flattop";
  }
  return "unknown";
}

std::optional<WindowKind> WindowKindFromString(const std::string& name) {
  for (WindowKind kind : {WindowKind::kRectangular, WindowKind::kHann, WindowKind::kHamming,
                          WindowKind::kBlackman, WindowKind::kFlatTop}) {
    if (name == ToString(kind)) return kind;
  }
  return std::nullopt;
}

Eigen::VectorXd MakeWindow(WindowKind kind, int n) {
  Require(n >= 1, "MakeWindow: length " + std::to_string(n) + " < 1");
  // Cosine-sum coefficients a_k of w(t) = sum_k (-1)^k a_k cos(2 pi k t / n), as scipy's
  // general_cosine with sym=False (it evaluates cos(k (-pi + 2 pi t / n)), the same values).
  std::vector<double> a;
  switch (kind) {
    case WindowKind::kRectangular: return Eigen::VectorXd::Ones(n);
    case WindowKind::kHann: a = {0.5, 0.5}; break;
    case WindowKind::kHamming: a = {0.54, 0.46}; break;
    case WindowKind::kBlackman: a = {0.42, 0.50, 0.08}; break;
    case WindowKind::kFlatTop:
      a = {0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368};
      break;
  }
  Eigen::VectorXd w(n);
  const double pi = std::acos(-1.0);
  for (int t = 0; t < n; ++t) {
    const double phase = -pi + 2.0 * pi * t / n;
    double value = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) value += a[k] * std::cos(k * phase);
    w[t] = value;
  }
  return w;
}

}  // namespace frlq::frf
