#include "control/problem_settings.h"

#include <cmath>

#include "core/input_error.h"

namespace frlq {

FeedbackSignals FeedbackSignalsOf(const Spec& spec) {
  FeedbackSignals signals;
  signals.position_output = spec.signals.position_output;
  signals.velocity_output = spec.signals.velocity_output;
  signals.performance_output = spec.signals.performance_output;
  signals.command_input = spec.signals.command_input;
  return signals;
}

EvaluationOptions WithProblemSettings(EvaluationOptions options, const Spec& spec) {
  options.signals = FeedbackSignalsOf(spec);
  const DisturbanceTest* feedback = spec.FindDisturbance(DisturbanceInjection::kPositionMeasurement);
  const DisturbanceTest* forward = spec.FindDisturbance(DisturbanceInjection::kCommand);
  if (feedback && forward && feedback->frequency_rad_s != forward->frequency_rad_s) {
    throw InputError("spec.yaml", "disturbances." + forward->name + ".frequency_rad_s",
                     std::to_string(forward->frequency_rad_s),
                     "the frequency of disturbances." + feedback->name + " (" +
                         std::to_string(feedback->frequency_rad_s) +
                         " rad/s): one disturbance frequency per problem is evaluated");
  }
  options.position_disturbance_amplitude_m =
      feedback ? spec.AmplitudeInSignalUnits(*feedback) : 0.0;
  options.forward_disturbance_amplitude = forward ? spec.AmplitudeInSignalUnits(*forward) : 0.0;
  if (feedback) options.disturbance_frequency_rad_s = feedback->frequency_rad_s;
  if (forward) options.disturbance_frequency_rad_s = forward->frequency_rad_s;
  if (spec.phase_margin_deg_min || spec.gain_margin_db_min) options.compute_margins = true;
  return options;
}

}  // namespace frlq
