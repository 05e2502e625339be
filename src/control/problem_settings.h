// The problem's facts an evaluation needs, taken from its spec (problems/<name>/spec.yaml) so
// that no library default names a problem: which plant signals close the loop, and the
// disturbance-rejection tests (injection point, frequency, amplitude, units).
#pragma once

#include "control/closed_loop.h"
#include "control/design_evaluator.h"
#include "model/spec.h"

namespace frlq {

/// The loop signals the spec names (spec.signals).
FeedbackSignals FeedbackSignalsOf(const Spec& spec);

/// `options` with signals and disturbance tests from the spec: the position_measurement test
/// sets position_disturbance_amplitude_m (counts converted with spec.counts_per_metre), the
/// command test forward_disturbance_amplitude, both disturbance_frequency_rad_s; a test the
/// spec does not declare gets amplitude 0 (not evaluated). When the spec sets margin minima,
/// compute_margins is switched on (the verdict needs them). Throws InputError naming
/// spec.yaml's `disturbances` when the two tests have different frequencies (the evaluator
/// evaluates one disturbance frequency per design).
EvaluationOptions WithProblemSettings(EvaluationOptions options, const Spec& spec);

}  // namespace frlq
