// What a report shows of each design itself: its parameters in physical units (FRLQ: r, every
// weight section with its time constants or centre frequency and dampings, q, q_i; PD: Kp, Kd),
// its state-feedback gains, and the frequency response of its input weight W(s).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "control/controller.h"
#include "control/frequency_weight.h"
#include "report/plot.h"
#include "report/table.h"

namespace frlq {

struct DesignParameters {
  std::string label;
  std::string controller = "frlq";  ///< "frlq" or "pd"
  FrlqWeights weights;              ///< FRLQ only
  PdGains pd;                       ///< PD only
  /// u = -K x_a (FRLQ: plant design-model states then weight states; PD: [Kp, Kd]); may be
  /// empty (not recorded).
  std::vector<double> gain_K;
};

/// One row per parameter: (design, parameter, value, unit, meaning). Corner frequencies of
/// first-order sections are given in rad/s and Hz beside the time constants.
report::Table DesignParameterTable(const std::vector<DesignParameters>& designs);

/// One row per design with gains: (design, K = [...]).
report::Table GainTable(const std::vector<DesignParameters>& designs);

/// Magnitude [dB] and continuous phase [deg] of W(j 2 pi f) over frequency [Hz, log] for every
/// FRLQ design, 0.01..1000 Hz widened to a decade beyond the weights' corner frequencies.
/// Empty plots (no series) when no design is FRLQ.
std::pair<report::Plot, report::Plot> WeightResponsePlots(
    const std::vector<DesignParameters>& designs);

}  // namespace frlq
