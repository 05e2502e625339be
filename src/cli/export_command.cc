// `frlq export RESULT_DIR --format c|coefficients|octave|python|all`: the tuned or evaluated
// design as code for a servo card (src/export/export_run.h).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "core/input_error.h"
#include "core/provenance.h"
#include "core/result_directory.h"
#include "export/export_run.h"

namespace frlq::cli {

void AddExportCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand(
      "export",
      "Write a tuned or evaluated design's sampled controller as C99 (double, float, fixed "
      "point), difference-equation coefficients, Octave and python-control scripts, with the "
      "quantization and nonlinear analysis (export.json)");
  struct Arguments {
    std::string result_directory, output, name = "frlq_controller", design, anti_windup;
    std::vector<std::string> formats;
    double command_limit = 0.0, back_calculation_gain = 1.0;
    int word_length = 16;
    bool no_fixed_point = false, quiet = false;
  };
  auto a = std::make_shared<Arguments>();
  app->add_option("result_dir", a->result_directory, "result folder of frlq tune or evaluate")
      ->required();
  app->add_option("--format", a->formats, "c, coefficients, octave, python or all (repeatable; default all)");
  app->add_option("--output", a->output, "output folder (default RESULT_DIR_export); new or frlq's own");
  app->add_option("--name", a->name, "C prefix and file stem (default frlq_controller)");
  app->add_option("--design", a->design, "controller.json entry (design or model label; default the first)");
  app->add_option("--anti-windup", a->anti_windup,
                  "none, clamping or back_calculation (default: the run config's, else clamping)");
  app->add_option("--back-calculation-gain", a->back_calculation_gain, "factor on the weight input (default 1)");
  app->add_option("--command-limit", a->command_limit, "|u| limit (default: the run's, else the spec's)");
  app->add_option("--word-length", a->word_length, "fixed-point coefficient bits, 8..24 (default 16)");
  app->add_flag("--no-fixed-point", a->no_fixed_point, "skip the fixed-point variant");
  app->add_flag("--quiet", a->quiet, "no progress line on stderr (errors still print)");
  commands.push_back({app, [a] {
    ExportOptions options;
    options.result_directory = a->result_directory;
    options.output_directory = a->output;
    options.name = a->name;
    options.design = a->design;
    options.word_length = a->word_length;
    options.fixed_point = !a->no_fixed_point;
    options.back_calculation_gain = a->back_calculation_gain;
    for (const std::string& f : a->formats) {
      if (f != "all") options.formats.insert(f);
    }
    if (!a->anti_windup.empty()) {
      options.anti_windup = ParseAntiWindup(a->anti_windup);
      if (!options.anti_windup) {
        throw InputError("command line", "--anti-windup", a->anti_windup,
                         "one of: none, clamping, back_calculation");
      }
    }
    if (a->command_limit != 0.0) options.command_limit = a->command_limit;
    std::string error;
    if (!options.IsValid(&error)) throw InputError("command line", "", "", error);
    // Refuse a bad output path and lock it before any computation.
    const OutputLock lock = ReserveResultFolder(options.output(), {"command line", "--output"});
    ProgressLine line("frlq export: ", {DefaultProgressLineStyle(a->quiet)});
    line.Stage("realisation and quantization analysis...");
    const ExportOutcome outcome = RunExport(options);
    line.Stage("writing " + options.output() + "/");
    WriteExport(options, outcome, Provenance::Now(InvocationCommandLine(), "", ""));
    line.Finish();
    const nlohmann::json& r = outcome.result;
    std::cout << "frlq export: " << r["num_states"] << " states, " << r["realization"].get<std::string>()
              << ", anti-windup " << r["anti_windup"].get<std::string>() << ", command limit "
              << r["command_limit"] << "\n";
    const nlohmann::json& q = r["analysis"]["quantization"];
    if (!q["modal_fixed_point"].is_null()) {
      std::cout << "  " << q["word_length_bits"] << "-bit coefficients: pole movement "
                << q["modal_fixed_point"]["max_pole_movement_z"] << " (modal) vs "
                << q["direct_form_fixed_point"]["max_pole_movement_z"] << " (direct form)\n";
    }
    if (r["analysis"]["status"] == "skipped") {
      std::cout << "  analysis skipped: " << r["analysis"]["reason"].get<std::string>() << "\n";
    }
    std::cout << "results: " << options.output() << "/\n";
    return kExitOk;
  }});
}

}  // namespace frlq::cli
