// `frlq export`: a tuned or evaluated design's controller as code and scripts for a servo
// card, with the coefficient-quantization and nonlinear analysis.
//
// Reads RESULT_DIR/controller.json (written by `frlq tune` and `frlq evaluate`: per entry the
// continuous controller and its sampled form) and, for the analysis, RESULT_DIR/config.yaml
// (the run's config: problem, parameters, truth models, servo rate). Writes, atomically into a
// new or frlq-owned folder (core/result_directory.h):
//   c/<name>.h, c/<name>.c              double precision          (--format c)
//   c/<name>_float.h, c/<name>_float.c  single precision
//   c/<name>_fixed.h, c/<name>_fixed.c  fixed point, stated word length
//   coefficients.csv, coefficients.json difference equations     (--format coefficients)
//   controller.m                        Octave/MATLAB ss(A,B,C,D,Ts)  (--format octave)
//   controller.py                       python-control            (--format python)
//   export.json                         schema frlq.export_result: the choices (realisation,
//                                       command limit, anti-windup), the quantization analysis
//                                       (pole movement modal vs direct form, closed-loop step
//                                       with double / float / fixed-point coefficients per
//                                       truth model) and the nonlinear step per anti-windup
//                                       choice; provenance
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "control/anti_windup.h"
#include "core/provenance.h"
#include "export/c_code.h"
#include "export/controller_realization.h"
#include "linear/state_space.h"

namespace frlq {

inline constexpr int kExportResultSchemaVersion = 1;

struct ExportOptions {
  /// The result folder to export (a `frlq tune` or `frlq evaluate` output).
  std::string result_directory;
  /// Where to write; empty = <result_directory>_export.
  std::string output_directory;
  /// Subset of {"c", "coefficients", "octave", "python"}; empty = all.
  std::set<std::string> formats;
  /// C prefix and file stem. [a-z_][a-z0-9_]*.
  std::string name = "frlq_controller";
  /// controller.json entry: its "design" or "model" label; empty = the first entry.
  std::string design;
  /// Default: the run config's nonlinear.anti_windup when it sets one, else clamping (with the
  /// command limit active it keeps the overshoot closest to the linear design's).
  std::optional<AntiWindup> anti_windup;
  /// Back-calculation gain factor (>= 0). Default 1: the weight sees the applied command.
  double back_calculation_gain = 1.0;
  /// Default: the config's (possibly tightened) command limit, else the spec's, else none.
  std::optional<double> command_limit;
  /// Fixed-point coefficient word length, bits. [8, 24]. Default 16.
  int word_length = 16;
  /// Generate the fixed-point variant.
  bool fixed_point = true;

  bool IsValid(std::string* error) const;
  std::string output() const;
};

struct ExportOutcome {
  nlohmann::json result;  ///< export.json without provenance
  std::vector<GeneratedFile> files;
  /// The pieces, for tests.
  StateSpace continuous, sampled;
  ControllerRealization realization;
  FixedPointController fixed;
};

/// A StateSpace from the JSON layout of tune/result_json.h ToJson(StateSpace). Throws
/// InputError naming `file` and the missing or malformed field.
StateSpace StateSpaceFromJson(const nlohmann::json& j, const std::string& file);

/// Throws InputError for a missing/unreadable controller.json, an unknown design or options
/// that are invalid.
ExportOutcome RunExport(const ExportOptions& options);

/// Writes options.output() atomically (ResultDirectory).
void WriteExport(const ExportOptions& options, const ExportOutcome& outcome,
                 const Provenance& provenance);

}  // namespace frlq
