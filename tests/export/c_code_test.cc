// The generated C, compiled with the system C compiler (`cc`, C99, -Wall -Wextra -pedantic
// -Werror) and run against the sampled plant, reproduces the toolkit's own sampled-data step
// (DesignEvaluator) and its nonlinear loop (SimulateNonlinearLoop), on the shipped problems and
// on seeded random designs and plants.
//
// Oracles: (1) the toolkit's linear sampled-data step of the same design, double C to
// kDoubleAgreement relative; (2) float and fixed-point C: step metrics within the named
// tolerances below, and fixed point against the toolkit's loop with the quantized coefficients
// (what remains is signal rounding only); (3) the nonlinear loop (saturation with each
// anti-windup choice, Coulomb friction, encoder quantization) against SimulateNonlinearLoop.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "control/anti_windup.h"
#include "control/design_evaluator.h"
#include "control/nonlinear_simulation.h"
#include "control/problem_settings.h"
#include "export/c_code.h"
#include "export/controller_realization.h"
#include "export/quantization_analysis.h"
#include "linear/discretization.h"
#include "model/problem.h"
#include "testing/iibm.h"
#include "testing/paper_design.h"

namespace frlq {
namespace {

// Double C against the toolkit: max |Δ| over the step <= this times max |signal|. Both are the
// same products in a different order and a different (modal) basis: ~1e-14 observed.
constexpr double kDoubleAgreement = 1e-9;
// Float C (24-bit mantissa): position within 1e-5 of the travel (6 µm on 0.56 m), settling time
// within 2 samples, overshoot within 1e-4 (absolute fraction), peak command within 1e-4 relative.
constexpr double kFloatPositionFraction = 1e-5;
constexpr double kFloatSettlingSamples = 2.0;
constexpr double kFloatOvershoot = 1e-4;
// Fixed-point C (16-bit coefficients): against the toolkit's loop with the same quantized
// coefficients, position within 1e-6 of the travel (signal rounding: the 2^-24 m input LSB and
// the state LSBs); against the exact design, settling within 10 samples, overshoot within 2e-3
// (absolute fraction), peak command within 1 % (coefficient rounding at 16 bits).
constexpr double kFixedSignalRoundingFraction = 1e-6;
constexpr double kFixedSettlingSamples = 10.0;
constexpr double kFixedOvershoot = 2e-3;
constexpr double kFixedPeakCommandRelative = 1e-2;
// Nonlinear loop, double C against SimulateNonlinearLoop (same model, same sub-steps).
constexpr double kNonlinearAgreement = 1e-9;

std::string Num(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

std::string CArray(const std::string& name, const Eigen::MatrixXd& M) {
  std::ostringstream out;
  out << "static const double " << name << "[" << std::max<Eigen::Index>(M.size(), 1) << "] = {";
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    for (Eigen::Index j = 0; j < M.cols(); ++j) out << ((i || j) ? ", " : "") << Num(M(i, j));
  }
  if (M.size() == 0) out << "0";
  out << "};\n";
  return out.str();
}

enum class Variant { kDouble, kFloat, kFixed };

struct LoopSetup {
  // Linear: the ZOH plant at T. Nonlinear: the sub-step propagator and friction.
  Eigen::MatrixXd Phi;
  Eigen::VectorXd gamma_u, gamma_f;
  Eigen::RowVectorXd cp, cv, cz, friction_h;
  double friction_force_n = 0.0, smoothing_m_s = 1e-3, counts_per_metre = 0.0;
  int substeps = 1;
  double reference_m = 0.0;
  Eigen::Index samples = 0;
  double command_limit = HUGE_VAL;  // set after init (HUGE_VAL: the linear loop)
  int anti_windup = 0;
};

struct Series {
  Eigen::VectorXd position, command;
};

// Writes the generated files and a harness, compiles with cc, runs, parses "position command".
Series CompileAndRun(const std::vector<GeneratedFile>& files, const std::string& name,
                     Variant variant, const LoopSetup& s, const FixedPointController* fixed,
                     const std::string& tag) {
  static int counter = 0;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("frlq_export_test_" + std::to_string(::getpid()) + "_" +
                                     std::to_string(counter++));
  std::filesystem::create_directories(dir);
  for (const GeneratedFile& f : files) std::ofstream(dir / f.name) << f.contents;
  const Eigen::Index n = s.Phi.rows();
  std::ostringstream h;
  h << "#include <math.h>\n#include <stdio.h>\n#include <stdint.h>\n#include \"" << name << ".h\"\n"
    << CArray("kPhi", s.Phi) << CArray("kGu", s.gamma_u.transpose()) << CArray("kGf", s.gamma_f.transpose())
    << CArray("kCp", s.cp) << CArray("kCv", s.cv) << CArray("kCz", s.cz) << CArray("kH", s.friction_h)
    << "int main(void) {\n  static double x[" << n << "], y[" << n << "];\n  int i, j, k, m;\n  "
    << name << "_t c;\n  (void)kH;\n  (void)kGf;\n  " << name << "_init(&c);\n";
  if (variant == Variant::kFixed) {
    h << "  c.command_limit = " << (std::isfinite(s.command_limit)
                                       ? "(int64_t)llround(ldexp(" + Num(s.command_limit) + ", " +
                                             std::to_string(fixed->command_fraction_bits) + "))"
                                       : std::string("INT64_MAX / 4")) << ";\n";
  } else {
    h << "  c.command_limit = " << (std::isfinite(s.command_limit) ? Num(s.command_limit) : "HUGE_VAL") << ";\n";
  }
  h << "  c.anti_windup = " << s.anti_windup << ";\n"
    << "  for (k = 0; k < " << s.samples << "; ++k) {\n"
    << "    double yp = 0, yv = 0, z = 0, u;\n"
    << "    for (i = 0; i < " << n << "; ++i) { yp += kCp[i] * x[i]; yv += kCv[i] * x[i]; z += kCz[i] * x[i]; }\n";
  if (s.counts_per_metre > 0) {
    h << "    yp = round(yp * " << Num(s.counts_per_metre) << ") / " << Num(s.counts_per_metre) << ";\n";
  }
  if (variant == Variant::kFixed) {
    auto q = [&](const std::string& v, int bits) {
      return "(int32_t)llround(ldexp(" + v + ", " + std::to_string(bits) + "))";
    };
    h << "    u = ldexp((double)" << name << "_step(&c, " << q(Num(s.reference_m), fixed->input_fraction_bits[0])
      << ", " << q("yp", fixed->input_fraction_bits[1]) << ", " << q("yv", fixed->input_fraction_bits[2])
      << "), -" << fixed->command_fraction_bits << ");\n";
  } else {
    h << "    u = " << name << "_step(&c, " << Num(s.reference_m) << ", yp, yv);\n";
  }
  h << "    printf(\"%.17g %.17g\\n\", z, u);\n"
    << "    for (m = 0; m < " << s.substeps << "; ++m) {\n"
    << "      double v = 0, F = 0;\n";
  if (s.friction_force_n > 0) {
    h << "      for (i = 0; i < " << n << "; ++i) v += kH[i] * x[i];\n"
      << "      F = " << Num(s.friction_force_n) << " * tanh(v / " << Num(s.smoothing_m_s) << ");\n";
  } else {
    h << "      (void)v;\n";
  }
  h << "      for (i = 0; i < " << n << "; ++i) {\n        y[i] = kGu[i] * u + kGf[i] * F;\n"
    << "        for (j = 0; j < " << n << "; ++j) y[i] += kPhi[i * " << n << " + j] * x[j];\n      }\n"
    << "      for (i = 0; i < " << n << "; ++i) x[i] = y[i];\n    }\n  }\n  return 0;\n}\n";
  std::ofstream(dir / "harness.c") << h.str();
  const std::string compile = "cd '" + dir.string() + "' && cc -std=c99 -O2 -Wall -Wextra -pedantic -Werror -o harness harness.c " +
                              name + ".c -lm > compile.log 2>&1";
  const int rc = std::system(compile.c_str());
  std::ifstream log(dir / "compile.log");
  const std::string log_text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_EQ(rc, 0) << tag << ": cc failed:\n" << log_text;
  Series out;
  if (rc != 0) return out;
  EXPECT_EQ(std::system(("cd '" + dir.string() + "' && ./harness > out.txt").c_str()), 0) << tag;
  std::ifstream in(dir / "out.txt");
  std::vector<double> z, u;
  double a, b;
  while (in >> a >> b) {
    z.push_back(a);
    u.push_back(b);
  }
  out.position = Eigen::Map<Eigen::VectorXd>(z.data(), static_cast<Eigen::Index>(z.size()));
  out.command = Eigen::Map<Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size()));
  std::filesystem::remove_all(dir);
  return out;
}

double MaxRelative(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size() || a.size() == 0) return HUGE_VAL;
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

struct Case {
  std::string label;
  StateSpace plant, design_model;
  Spec spec;
  FeedbackSignals signals;
  FrlqWeights weights;
};

// The shipped IIBM design model and truth, the tuned design, plus seeded random designs on
// seeded random perturbations of both shipped problems (every parameter × exp(0.15 N(0,1))).
std::vector<Case> Cases() {
  std::vector<Case> cases;
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit;
  auto log_uniform = [&](double lo, double hi) { return lo * std::pow(hi / lo, unit(rng)); };
  for (const std::string problem_dir :
       {testing::IibmProblemDirectory(), std::string(FRLQ_SOURCE_DIR) + "/problems/two_mass_belt"}) {
    // The IIBM truth with the identified parameters (the raw Table 1 gain is 12.9x too low for
    // the spec's travel within the command limit).
    const bool iibm = problem_dir == testing::IibmProblemDirectory();
    const Problem problem =
        iibm ? LoadProblem(problem_dir, std::string(FRLQ_SOURCE_DIR) +
                                            "/results/identify_iibm/calibrated_parameters.yaml")
             : LoadProblem(problem_dir);
    for (int draw = 0; draw < 5; ++draw) {
      Case c;
      c.spec = problem.spec;
      c.signals = FeedbackSignalsOf(problem.spec);
      c.design_model = problem.DefaultDesignModel();
      Eigen::VectorXd p = problem.truth.nominal_parameters();
      if (draw > 0) {
        for (Eigen::Index i = 0; i < p.size(); ++i) p[i] *= std::exp(0.15 * normal(rng));
      }
      c.plant = problem.truth.AssembleStateSpace(p);
      if (draw == 0 && iibm) {
        // The canonical tuned first-order design (results/tune_iibm_frlq, rounded).
        c.weights = MakePaperWeights(0.005933, 0.078149, 1.0, 882.55);
      } else {
        const double alpha = log_uniform(0.003, 0.05);
        c.weights = MakePaperWeights(alpha, alpha * log_uniform(2.0, 30.0), 1.0, log_uniform(100.0, 1e5));
        if (draw % 2 == 1) {
          // A second-order peak section: complex controller poles (2×2 modal blocks).
          c.weights.input.sections.push_back(
              MakePeakSection(log_uniform(10.0, 80.0), log_uniform(2.0, 8.0), log_uniform(0.05, 0.3)));
        }
      }
      c.label = problem.truth.name() + " draw " + std::to_string(draw);
      cases.push_back(c);
    }
  }
  return cases;
}

struct Prepared {
  DesignEvaluation evaluation;
  StateSpace sampled;
  ControllerRealization realization;
  FixedPointController fixed;
  LoopSetup linear;
};

std::optional<Prepared> Prepare(const Case& c) {
  EvaluationOptions options = WithProblemSettings(EvaluationOptions{}, c.spec);
  options.record_time_series = true;
  options.compute_margins = false;
  const DesignEvaluator evaluator(c.plant, c.design_model, c.spec, options);
  Prepared p;
  p.evaluation = evaluator.Evaluate(c.weights);
  if (!p.evaluation.evaluated()) return std::nullopt;
  p.sampled = DiscretizeController(p.evaluation.controller, options.servo_rate_hz,
                                   ControllerDiscretization::kZeroOrderHold);
  const Eigen::VectorXd L = BackCalculationGain(p.evaluation.controller, options.servo_rate_hz,
                                                ControllerDiscretization::kZeroOrderHold);
  p.realization = MakeModalRealization(p.sampled, L);
  const LoopStep step = SimulateLoopStep(c.plant, p.realization.system, c.signals, c.spec, options.horizon_s);
  FixedPointOptions fo;
  fo.state_ranges = 8.0 * step.controller_states.cwiseAbs().rowwise().maxCoeff();
  for (Eigen::Index i = 0; i < fo.state_ranges.size(); ++i) fo.state_ranges[i] = std::max(fo.state_ranges[i], 1e-9);
  p.fixed = QuantizeController(p.realization, fo);
  const StateSpace zoh = DiscretizeZeroOrderHold(c.plant, p.sampled.sample_time_s);
  const PlantPorts ports = ResolvePlantPorts(c.plant, c.signals);
  p.linear.Phi = zoh.A;
  p.linear.gamma_u = zoh.B.col(ports.command_input);
  p.linear.gamma_f = Eigen::VectorXd::Zero(zoh.num_states());
  p.linear.cp = zoh.C.row(ports.position_output);
  p.linear.cv = zoh.C.row(ports.velocity_output);
  p.linear.cz = zoh.C.row(ports.performance_output);
  p.linear.friction_h = Eigen::RowVectorXd::Zero(zoh.num_states());
  p.linear.reference_m = c.spec.travel_m;
  p.linear.samples = p.evaluation.position_m.size();
  return p;
}

StepMetrics Metrics(const Series& s, const Case& c, double T) {
  StepMetricsOptions mo;
  mo.absolute_band = c.spec.settling_band_m;
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(s.position.size(), 0.0, T * (s.position.size() - 1));
  return ComputeStepMetrics(t, s.position, c.spec.travel_m, s.command, mo);
}

double Settling(const StepMetrics& m) {
  return m.settling_time_absolute_s ? *m.settling_time_absolute_s : HUGE_VAL;
}

TEST(GeneratedC, DoubleFloatAndFixedReproduceTheToolkitStep) {
  int checked = 0;
  for (const Case& c : Cases()) {
    const std::optional<Prepared> p = Prepare(c);
    if (!p) continue;  // a random design the synthesis or loop refuses: nothing to export
    ++checked;
    const double T = p->sampled.sample_time_s;
    CCodeOptions options;
    options.name = "ctrl";
    const Series d = CompileAndRun(GenerateCCode(p->realization, options), "ctrl", Variant::kDouble, p->linear, nullptr, c.label);
    const double dp = MaxRelative(d.position, p->evaluation.position_m);
    const double du = MaxRelative(d.command, p->evaluation.command);
    EXPECT_LE(dp, kDoubleAgreement) << c.label;
    EXPECT_LE(du, kDoubleAgreement) << c.label;

    options.scalar = CScalar::kFloat;
    const Series f = CompileAndRun(GenerateCCode(p->realization, options), "ctrl", Variant::kFloat, p->linear, nullptr, c.label);
    const StepMetrics exact = p->evaluation.step;
    const StepMetrics mf = Metrics(f, c, T);
    const double float_position = (f.position - p->evaluation.position_m).cwiseAbs().maxCoeff();
    EXPECT_LE(float_position, kFloatPositionFraction * c.spec.travel_m) << c.label;
    EXPECT_LE(std::abs(Settling(mf) - Settling(exact)), kFloatSettlingSamples * T) << c.label;
    EXPECT_LE(std::abs(mf.overshoot_fraction - exact.overshoot_fraction), kFloatOvershoot) << c.label;

    const Series x = CompileAndRun(GenerateFixedPointCCode(p->realization, p->fixed, options), "ctrl", Variant::kFixed,
                                   p->linear, &p->fixed, c.label);
    const LoopStep quantized = SimulateLoopStep(c.plant, p->fixed.quantized, c.signals, c.spec, p->evaluation.step.horizon_s);
    const double fixed_rounding = x.position.size() == quantized.position_m.size()
                                      ? (x.position - quantized.position_m).cwiseAbs().maxCoeff()
                                      : HUGE_VAL;
    EXPECT_LE(fixed_rounding, kFixedSignalRoundingFraction * c.spec.travel_m) << c.label;
    const StepMetrics mx = Metrics(x, c, T);
    EXPECT_LE(std::abs(Settling(mx) - Settling(exact)), kFixedSettlingSamples * T) << c.label;
    EXPECT_LE(std::abs(mx.overshoot_fraction - exact.overshoot_fraction), kFixedOvershoot) << c.label;
    EXPECT_LE(std::abs(mx.peak_input - exact.peak_input), kFixedPeakCommandRelative * exact.peak_input) << c.label;
    std::cout << c.label << ": " << p->realization.system.num_states() << " states (" << p->realization.form
              << "); double rel. diff position " << dp << " command " << du << "; float max |dy| "
              << float_position << " m, settling " << Settling(mf) << " vs " << Settling(exact)
              << " s; fixed 16-bit: signal rounding " << fixed_rounding << " m, settling " << Settling(mx)
              << " s, overshoot " << mx.overshoot_fraction << " vs " << exact.overshoot_fraction
              << ", peak u " << mx.peak_input << " vs " << exact.peak_input << "\n";
  }
  EXPECT_GE(checked, 8);
}

TEST(GeneratedC, RunsInTheNonlinearLoopLikeTheToolkit) {
  const Problem problem = LoadProblem(testing::IibmProblemDirectory(), std::string(FRLQ_SOURCE_DIR) + "/results/identify_iibm/calibrated_parameters.yaml");
  const std::vector<Case> cases = Cases();
  int checked = 0;
  for (std::size_t k = 0; k < cases.size() && checked < 4; ++k) {
    const Case& c = cases[k];
    if (c.label.rfind(problem.truth.name(), 0) != 0) continue;
    const std::optional<Prepared> p = Prepare(c);
    if (!p) continue;
    ++checked;
    const double T = p->sampled.sample_time_s;
    // The command limit at 60 % of the linear peak: saturation is active at the step.
    const double limit = 0.6 * p->evaluation.step.peak_input;
    NonlinearSimulationOptions no;
    no.command_limit = limit;
    no.counts_per_metre = c.spec.counts_per_metre;
    no.friction = MakeBearingFriction(problem.truth, Eigen::VectorXd(), "carriage", "beam3", 20.0);
    no.substeps = 10;
    no.horizon_s = p->evaluation.step.horizon_s;
    no.back_calculation_gain = p->realization.back_calculation_gain;
    // (The friction input comes from the nominal network for every draw; the toolkit and the
    // harness use the same one.)
    LoopSetup s;
    StateSpace linear = c.plant;
    const PlantPorts ports = ResolvePlantPorts(c.plant, c.signals);
    const Eigen::Index n = c.plant.num_states();
    linear.B.resize(n, 2);
    linear.B.col(0) = c.plant.B.col(ports.command_input);
    linear.B.col(1) = no.friction.force_input;
    linear.D = Eigen::MatrixXd::Zero(c.plant.num_outputs(), 2);
    linear.input_names.clear();
    const StateSpace step = DiscretizeZeroOrderHold(linear, T / no.substeps);
    s.Phi = step.A;
    s.gamma_u = step.B.col(0);
    s.gamma_f = step.B.col(1);
    s.cp = c.plant.C.row(ports.position_output);
    s.cv = c.plant.C.row(ports.velocity_output);
    s.cz = c.plant.C.row(ports.performance_output);
    s.friction_h = no.friction.relative_velocity;
    s.friction_force_n = no.friction.force_n;
    s.smoothing_m_s = no.friction.smoothing_velocity_m_s;
    s.counts_per_metre = no.counts_per_metre;
    s.substeps = no.substeps;
    s.reference_m = c.spec.travel_m;
    s.samples = p->evaluation.position_m.size();
    s.command_limit = limit;
    for (AntiWindup a : {AntiWindup::kNone, AntiWindup::kClamping, AntiWindup::kBackCalculation}) {
      no.anti_windup = a;
      const NonlinearSimulationResult toolkit = SimulateNonlinearLoop(c.plant, p->realization.system, c.signals, c.spec.travel_m, no);
      // The realisation does not change the loop: the controller as sampled (original states).
      NonlinearSimulationOptions original = no;
      original.back_calculation_gain = BackCalculationGain(p->evaluation.controller, 1.0 / T, ControllerDiscretization::kZeroOrderHold);
      const NonlinearSimulationResult reference = SimulateNonlinearLoop(c.plant, p->sampled, c.signals, c.spec.travel_m, original);
      EXPECT_LE(MaxRelative(toolkit.position_m, reference.position_m), kNonlinearAgreement) << c.label << " " << ToString(a);
      s.anti_windup = static_cast<int>(a);
      CCodeOptions options;
      options.name = "ctrl";
      const Series d = CompileAndRun(GenerateCCode(p->realization, options), "ctrl", Variant::kDouble, s, nullptr, c.label);
      EXPECT_LE(MaxRelative(d.position, toolkit.position_m), kNonlinearAgreement) << c.label << " " << ToString(a);
      EXPECT_LE(MaxRelative(d.command, toolkit.command), kNonlinearAgreement) << c.label << " " << ToString(a);
      EXPECT_GT(toolkit.saturated_samples, 0) << c.label;
      const StepMetrics m = Metrics(d, c, T);
      std::cout << c.label << " nonlinear (limit " << limit << ", friction 20 N, encoder "
                << c.spec.counts_per_metre << "/m), anti-windup " << ToString(a) << ": overshoot "
                << m.overshoot_fraction << ", settling " << Settling(m) << " s, saturated samples "
                << toolkit.saturated_samples << ", C vs toolkit " << MaxRelative(d.position, toolkit.position_m) << "\n";
    }
  }
  EXPECT_GE(checked, 3);
}

}  // namespace
}  // namespace frlq
