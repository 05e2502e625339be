// Text renderings of an exported controller for other tools: difference-equation coefficients
// (CSV and JSON, for cards that take filter coefficients) and scripts that rebuild the sampled
// controller as ss(A, B, C, D, Ts) in Octave/MATLAB and python-control.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "export/controller_realization.h"
#include "linear/state_space.h"

namespace frlq {

/// One row per input and parallel section: input,section,order,b0_,b1,b2,a1,a2 (z^-1
/// coefficients, a0 = 1), then one "direct" row per input (the feedthrough D_j) and one
/// "direct_form" row per input with the full polynomials as ';'-separated lists. Comment lines
/// start with '#'.
std::string CoefficientsCsv(const ControllerRealization& realization);
/// The same content, plus the realisation's state space.
nlohmann::json CoefficientsJson(const ControllerRealization& realization);

/// Octave/MATLAB script defining Ts, A, B, C, D and sys = ss(A, B, C, D, Ts) of `controller`
/// (the sampled controller as tune wrote it) and sys_modal of the realisation.
std::string OctaveScript(const StateSpace& controller, const ControllerRealization& realization,
                         const std::string& title);
/// python-control snippet doing the same (numpy arrays, control.ss).
std::string PythonScript(const StateSpace& controller, const ControllerRealization& realization,
                         const std::string& title);

}  // namespace frlq
