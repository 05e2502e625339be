// Writes a spec-compliance report of the paper's design and a PD on the IIBM model to argv[1],
// for the headless-browser check (tests/pipeline/CMakeLists.txt). The model is the Table 1 model
// with amplifier_gain 12.9 (the factor that matches eq. (1)'s velocity constant,
// problems/iibm_axis1/README.md); the measured data are the shipped eq. (1) points.
#include <iostream>

#include "control/design_evaluator.h"
#include "control/problem_settings.h"
#include "identify/frequency_data.h"
#include "model/problem.h"
#include "pipeline/spec_report.h"
#include "testing/paper_design.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: spec_report_sample OUTPUT.html\n";
    return 2;
  }
  using namespace frlq;
  Problem problem = LoadProblem("problems/iibm_axis1");
  const StateSpace raw = problem.truth.AssembleStateSpace();
  problem.truth.SetNominalParameter("amplifier_gain", 12.9);
  const StateSpace truth = problem.truth.AssembleStateSpace();
  const Spec spec = problem.spec;
  EvaluationOptions options = WithProblemSettings(EvaluationOptions{}, spec);
  options.record_time_series = true;
  options.record_poles = true;
  const DesignEvaluator evaluator(truth, problem.DefaultDesignModel(), spec, options);
  SpecReportInputs in;
  in.title = "frlq spec report (browser-check sample)";
  in.summary = "Paper design and a PD on the IIBM model with amplifier gain 12.9.";
  in.spec = spec;
  in.phase_margin_deg_min = spec.phase_margin_deg_min;
  in.gain_margin_db_min = spec.gain_margin_db_min;
  in.truth_plant = truth;
  in.raw_truth_plant = raw;
  in.design_model = problem.DefaultDesignModel();
  in.evaluation_options = options;
  in.designs.push_back({"paper design", evaluator.Evaluate(MakePaperWeights())});
  in.designs.push_back({"PD", evaluator.EvaluatePd(60.0, 3.0)});
  in.measured = ReadFrequencyData("problems/iibm_axis1/data/eq1_analyzer_0p1_6hz.csv");
  in.measured_output = "motor_position_m";
  in.provenance = {{"purpose", "browser check"}};
  in.configs = {{"inline", "amplifier_gain: 12.9"}};
  BuildSpecReport(in).WriteFile(argv[1]);
  return 0;
}
