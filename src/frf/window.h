// Data windows for spectral estimation.
//
// Periodic ("DFT-even") windows of length n as scipy.signal.get_window(name, n) returns them by
// default (fftbins=True), so that frlq's Welch estimates match scipy.signal.welch / csd sample
// for sample (tests/frf/spectral_density_test.cc):
//   rectangular  1                                       (scipy "boxcar")
//   hann         0.5 - 0.5 cos(2 pi t / n)
//   hamming      0.54 - 0.46 cos(2 pi t / n)
//   blackman     0.42 - 0.5 cos(2 pi t / n) + 0.08 cos(4 pi t / n)
//   flattop      scipy's five-term flat top (amplitude-accurate, wide main lobe)
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>

namespace frlq::frf {

enum class WindowKind { kRectangular, kHann, kHamming, kBlackman, kFlatTop };

/// "rectangular", "hann", "hamming", "blackman", "flattop".
const char* ToString(WindowKind kind);
/// Inverse of ToString; nullopt for an unknown name.
std::optional<WindowKind> WindowKindFromString(const std::string& name);

/// The window of length n >= 1 (ContractError otherwise).
Eigen::VectorXd MakeWindow(WindowKind kind, int n);

}  // namespace frlq::frf
