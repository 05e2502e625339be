// Largest counts an input may ask for (samples of a time simulation, points of a frequency sweep).
//
// Inputs are range-checked against these before any allocation, so that a typo such as
// `servo_rate_hz: 1e308` or `--points 2000000000` is a clear input error instead of a
// multi-gigabyte allocation, an overflow or an undefined float-to-integer cast.
#pragma once

#include <cstdint>

namespace frlq {

/// Samples of one simulated response (horizon_s * servo_rate_hz + 1): 2 million. A response
/// stores outputs, command and states per sample (~25 doubles for the 13th-order model plus
/// controller), so the limit is ~400 MB in the worst case; the shipped configs use 1,501.
inline constexpr std::int64_t kMaxTimeSamples = 2'000'000;

/// Points of one frequency sweep (Bode plots, margins): 1 million (the shipped configs use at
/// most 3,000; a complex response per point and output is ~16 bytes).
inline constexpr std::int64_t kMaxFrequencyPoints = 1'000'000;

}  // namespace frlq
