// Bode phase curves without wrap artefacts: the phase of a frequency response as a continuous
// function of frequency.
//
// Unwrapping a sampled phase (adding multiples of 360 deg so that adjacent samples differ by at
// most 180 deg) is ambiguous wherever the true phase turns by about 180 deg between two samples,
// which is what a lightly damped resonance or anti-resonance does on any fixed grid: the
// unwrapped curve then jumps by ~±180 deg and drifts by 360 deg from there on. When the response
// can be evaluated anywhere (a model, not measured data), ContinuousFrequencyResponse bisects
// each grid interval until the phase changes by at most PhaseCurveOptions::max_step_deg between
// adjacent points, and accumulates the principal phase increments arg(H_{k+1}/H_k): every
// increment is then unambiguous and the sum is the continuous phase. Generic (no frlq types):
// the response is any callable of frequency.
#pragma once

#include <complex>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace frlq::report {

struct PhaseCurveOptions {
  /// Largest phase change between adjacent points of the refined curve, deg; range 1..90.
  /// 20 deg keeps every increment far from the 180 deg ambiguity, and a lightly damped mode
  /// (which turns 180 deg) gets ~9 points across its transition, enough to draw it.
  double max_step_deg = 20.0;
  /// Bisection depth limit per grid interval; range 1..60. 40 halvings resolve a transition
  /// 2^-40 ~ 1e-12 times the grid spacing wide (a damping ratio of ~1e-14 on a 600-point
  /// grid over 4 decades); an interval still turning faster than max_step_deg at that depth
  /// (a pole or zero on the frequency axis) is kept and counted as unresolved.
  int max_bisections = 40;
  /// Limit on the number of points of the refined curve (the grid's own points are always
  /// kept, so a longer grid is returned unrefined); >= 2. Refinement stops (remaining intervals
  /// counted unresolved) when reached, so a pathological response cannot exhaust memory. 50000 points: ~1 MB of doubles, far above a normal Bode plot's need (a few
  /// thousand), and the report downsamples before embedding.
  std::size_t max_points = 50000;

  bool IsValid(std::string* error) const;
};

struct FrequencyResponseCurve {
  std::vector<double> frequency;     ///< the input grid plus the inserted points, increasing
  std::vector<double> magnitude_db;  ///< 20 log10 |H|
  /// Continuous phase, deg; starts at the principal value (-180, 180] of the first point and is
  /// accumulated from there. NaN where H is zero or non-finite (the accumulation restarts at
  /// the principal value after such a point).
  std::vector<double> phase_deg;
  /// Intervals that still turn by more than max_step_deg (depth or point limit reached).
  std::size_t unresolved_intervals = 0;
};

/// Unwraps a wrapped phase sequence (deg), in order: adds the multiple of 360 deg to each value
/// that brings its difference to the previous unwrapped value into [-180, 180). NaN values are
/// kept (and the next finite value is unwrapped against the last finite one).
std::vector<double> UnwrapPhaseDeg(const std::vector<double>& phase_deg);

/// Response H(f) on `frequencies` (strictly increasing, finite; the callable's unit, e.g. Hz or
/// rad/s), refined as described in the file comment. New points are geometric means of their
/// neighbours when both are > 0 (log-spaced grids), arithmetic means otherwise.
///
/// Bisection sees only what an interval's end points show: an interval holding two lightly
/// damped resonances turns by -360 deg and looks like no turn at all. `critical_frequencies`
/// (same unit; those outside the grid's range or non-finite are ignored) are added to the grid
/// first: give the centre and the half-power frequencies (omega_d, omega_d -+ |Re p|) of every
/// lightly damped pole (and zero, when known), so that no interval holds more than a quarter of
/// any mode's turn. Throws ContractError for invalid options or a grid that is not strictly
/// increasing and finite.
FrequencyResponseCurve ContinuousFrequencyResponse(
    const std::function<std::complex<double>(double)>& response,
    const std::vector<double>& frequencies, const PhaseCurveOptions& options = {},
    const std::vector<double>& critical_frequencies = {});

}  // namespace frlq::report
