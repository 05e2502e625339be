// `frlq evaluate CONFIG [--designs CSV] [--output DIR]`: evaluates FRLQ designs and a PD
// baseline on the design and truth models of a problem (pipeline/evaluation_config.h for the
// config, pipeline/evaluation_run.h for the run and the files written, docs/results.md for the
// result layout).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "core/input_error.h"
#include "core/provenance.h"
#include "core/result_directory.h"
#include "pipeline/evaluation_config.h"
#include "pipeline/evaluation_run.h"

namespace frlq::cli {
namespace {

int RunEvaluate(const std::string& config_path, const std::string& designs_csv,
                const std::string& output_override, bool quiet) {
  EvaluationConfig config = LoadEvaluationConfig(config_path);
  if (!output_override.empty()) config.output_directory = output_override;
  // Refuse a bad output path and lock it before any computation.
  const OutputLock output_lock = ReserveResultFolder(
      config.output_directory, output_override.empty()
                                   ? OutputSource{config_path, "output_directory"}
                                   : OutputSource{"command line", "--output"});
  const std::string table_file = designs_csv.empty() ? config.designs_file : designs_csv;
  std::vector<EvaluationDesign> table;
  if (!table_file.empty()) table = LoadDesignsCsv(table_file);
  if (config.designs.empty() && table.empty()) {
    throw InputError(config_path, "designs", "", "at least one design (or --designs CSV)");
  }
  ProgressLine line("frlq evaluate: ", {DefaultProgressLineStyle(quiet)});
  EvaluationRunOptions run_options;
  if (line.enabled()) {
    // A line per model; the designs within it (PD, config designs, CSV rows) throttled.
    run_options.progress = [&line, model = std::string()](const EvaluationProgress& p) mutable {
      std::string text = p.model + ": " + p.stage;
      if (!p.design.empty()) text += " " + p.design;
      if (p.stage != "disturbance simulation") {
        text += " (" + std::to_string(p.done + 1) + "/" + std::to_string(p.total) + ")";
      }
      if (p.model != model || p.stage == "disturbance simulation") {
        model = p.model;
        line.Stage(text);
      } else {
        line.Update(text);
      }
    };
  }
  const EvaluationOutcome outcome = RunEvaluation(config, table, run_options);
  line.Stage(config.nonlinear.enabled ? "nonlinear verification and results"
                                      : "writing results");
  const Provenance provenance = Provenance::Now(InvocationCommandLine(), config.path, config.text);
  WriteEvaluationResults(config, outcome, provenance);
  line.Finish();
  for (const EvaluatedModel& m : outcome.models) {
    for (const EvaluatedDesign& d : m.designs) {
      std::cout << m.name << " " << d.name << ": " << d.evaluation.BriefReport() << "\n";
    }
  }
  std::cout << ToString(outcome.status) << ": " << outcome.message << "\n"
            << "results: " << config.output_directory << "/\n";
  return outcome.status == EvaluationRunStatus::kCompleted ? kExitOk : kExitResultFailed;
}

}  // namespace

void AddEvaluateCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app =
      root.add_subcommand("evaluate",
                          "Evaluate FRLQ designs and a PD baseline on the design and truth models "
                          "(step, disturbance tests, margins) against the problem's spec");
  auto config_path = std::make_shared<std::string>();
  auto designs_csv = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  app->add_option("config", *config_path, "evaluation config (configs/paper_table2.yaml)")
      ->required();
  app->add_option("--designs", *designs_csv,
                  "CSV of designs (header name,alpha_s,beta_s,r,q); one metrics row per design");
  app->add_option("--output", *output,
                  "result directory (overrides the config's output_directory)");
  app->add_flag("--quiet", *quiet, "no progress line on stderr (errors still print)");
  commands.push_back({app, [config_path, designs_csv, output, quiet] {
                        return RunEvaluate(*config_path, *designs_csv, *output, *quiet);
                      }});
}

}  // namespace frlq::cli
