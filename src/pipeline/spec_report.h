// The spec-compliance report of a run: what a control engineer reads in a browser.
//
// Contents, in order: the design x spec-item matrix (one verdict badge per cell with the value;
// limit and margin on hover; pipeline/spec_matrix.h); each design's parameters in physical
// units, its gains and its input weight's frequency response (pipeline/design_summary.h); the
// step responses of every design against the spec envelope; the tracking error zoomed to the
// settling band; the commands with their limit; the responses to the problem's position-feedback
// disturbance test; Bode plots (continuous phase, report/continuous_phase.h) of the design
// model, the raw truth model, the calibrated (fitted) model and the measured data; the loop gain
// of every design with its crossover marked; the input sensitivity; the caller's further
// sections (add_sections: identification, nonlinear verification); provenance.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "control/design_evaluator.h"
#include "identify/frequency_data.h"
#include "linear/state_space.h"
#include "model/spec.h"
#include "report/html_report.h"

namespace frlq {

struct ReportDesign {
  std::string label;            ///< "reference design", "tuned FRLQ", "tuned PD", ...
  DesignEvaluation evaluation;  ///< on the truth plant, with time series and margins
};

struct SpecReportInputs {
  std::string title;
  std::string summary;  ///< paragraph under the title
  Spec spec;            ///< limits (settling, overshoot, error, command)
  std::optional<double> phase_margin_deg_min;
  std::optional<double> gain_margin_db_min;
  StateSpace truth_plant;                ///< calibrated truth model (nominal parameters)
  StateSpace raw_truth_plant;            ///< truth model without calibration; may be empty
  StateSpace design_model;               ///< the design model
  EvaluationOptions evaluation_options;  ///< signals, servo rate, disturbance settings
  std::vector<ReportDesign> designs;
  std::optional<FrequencyData> measured;  ///< the identification data
  std::string measured_output;            ///< truth output the data were compared with
  std::vector<std::pair<std::string, std::string>> provenance;  ///< key/value list
  std::vector<std::pair<std::string, std::string>> configs;     ///< (path, text) pairs
  /// Called after the plots and before the provenance section, to add further sections (the
  /// run's identification fit and nonlinear verification, pipeline/result_report.h); may be
  /// empty.
  std::function<void(report::HtmlReport&)> add_sections;
};

/// Builds the report. Throws ContractError when a design lacks time series or a named output is
/// missing from the plants.
report::HtmlReport BuildSpecReport(const SpecReportInputs& inputs);

}  // namespace frlq
