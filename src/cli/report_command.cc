// `frlq report DIR... [--output OUT] [--title TEXT]`: an HTML report from existing result
// folders (identify, tune, evaluate, batch, run), re-running nothing (pipeline/result_report.h).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/progress_line.h"
#include "pipeline/result_report.h"

namespace frlq::cli {

void AddReportCommand(CLI::App& root, std::vector<Command>& commands) {
  CLI::App* app = root.add_subcommand(
      "report",
      "Build an HTML report from existing result folders of identify, tune, evaluate, batch "
      "or run, without re-running anything (reads their result.json / fit.json / CSVs)");
  auto request = std::make_shared<ResultReportRequest>();
  auto quiet = std::make_shared<bool>(false);
  app->add_option("dirs", request->folders, "result folders, in page order")->required();
  app->add_option("--output", request->output_directory,
                  "output folder for report.html and report.json (default FIRST_DIR_report); "
                  "new or a previous frlq report output");
  app->add_option("--title", request->title, "page title (default: frlq report: <folders>)");
  app->add_flag("--quiet", *quiet, "no progress line on stderr (errors still print)");
  commands.push_back({app, [request, quiet] {
                        ProgressLine line("frlq report: ", {DefaultProgressLineStyle(*quiet)});
                        line.Stage("reading " + std::to_string(request->folders.size()) +
                                   " result folder(s) and writing the report");
                        const std::string path =
                            WriteResultReport(*request, InvocationCommandLine());
                        line.Finish();
                        std::cout << "frlq report: " << request->folders.size()
                                  << " result folder(s) -> " << path << "\n";
                        return kExitOk;
                      }});
}

}  // namespace frlq::cli
