// Tests of the tuning config: problem-neutral truth-model sets (sweeps over any named parameter,
// seeded samples), the spec as the one source of the limits (tighten only, recorded), and the
// deprecated key names.
#include "tune/tuning_config.h"

#include <gtest/gtest.h>

#include <iostream>
#include <random>
#include <set>
#include <sstream>

#include "core/input_error.h"
#include "tune/tuning_problem.h"

namespace frlq {
namespace {

std::string Config(const std::string& models, const std::string& constraints = "") {
  return R"(output_directory: /tmp/frlq_tuning_config_test
problem: problems/iibm_axis1
parameter_values: {amplifier_gain: 12.9}
design:
  controller: pd
  variables:
    kp_per_m: {initial: 30.0, lower: 1.0, upper: 2000.0, scale: log}
    kd_per_m_s: {initial: 1.0, lower: 0.01, upper: 100.0, scale: log}
)" + models + "\nevaluation: {horizon_s: 1.5, servo_rate_hz: 1000}\nobjective: feedback_disturbance\n" +
         constraints + "\noptimizer: {backend: nlopt, seed: 1}\n";
}

// Captures std::cerr for the duration of a scope.
class CerrCapture {
 public:
  CerrCapture() : old_(std::cerr.rdbuf(buffer_.rdbuf())) {}
  ~CerrCapture() { std::cerr.rdbuf(old_); }
  std::string text() const { return buffer_.str(); }

 private:
  std::ostringstream buffer_;
  std::streambuf* old_;
};

// The sampled constraint formulation is the default for every backend (issue 10 item 4: with
// the metric constraints NLopt stalls at the settling-time kinks); `metrics` stays selectable.
TEST(TuningConfigTest, SampledFormulationIsTheDefaultForEveryBackend) {
  const std::string nlopt = Config("models: {sweep: {carriage_offset_m: [0.0]}}");
  EXPECT_EQ(LoadTuningConfigString(nlopt, "n.yaml").formulation, ConstraintFormulation::kSampled);
  EXPECT_EQ(LoadTuningConfigString(nlopt + "formulation: metrics\n", "m.yaml").formulation,
            ConstraintFormulation::kMetrics);
  std::string ipopt = nlopt;
  ipopt.replace(ipopt.find("backend: nlopt"), 14, "backend: ipopt");
  EXPECT_EQ(LoadTuningConfigString(ipopt, "i.yaml").formulation, ConstraintFormulation::kSampled);
  // Ipopt needs the smooth formulation: asking for the metrics is refused, naming the key.
  try {
    (void)LoadTuningConfigString(ipopt + "formulation: metrics\n", "i.yaml");
    ADD_FAILURE() << "Ipopt with formulation: metrics was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("formulation"), std::string::npos) << e.what();
  }
}

TEST(TruthModelSetTest, SweepIsTheCartesianProductOfAnyNamedParameters) {
  // Property over random draws: for random value lists of two parameters of the model, the set
  // has |a| x |b| models, the last parameter varies fastest, and each plant carries its values
  // (the belt stiffness term depends on the carriage offset, the motor term on amplifier_gain).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> offset(-0.25, 0.25), gain(5.0, 20.0);
  for (int draw = 0; draw < 4; ++draw) {
    const int na = 1 + draw % 3, nb = 1 + (draw + 1) % 2;
    std::vector<double> a, b;
    std::string list_a = "[", list_b = "[";
    for (int i = 0; i < na; ++i) {
      a.push_back(offset(rng));
      list_a += (i ? ", " : "") + std::to_string(a.back());
    }
    for (int i = 0; i < nb; ++i) {
      b.push_back(gain(rng));
      list_b += (i ? ", " : "") + std::to_string(b.back());
    }
    const TuningConfig config = LoadTuningConfigString(
        Config("models: {sweep: {carriage_offset_m: " + list_a + "], amplifier_gain: " + list_b +
               "]}}"),
        "t.yaml");
    const std::vector<TruthModel> models = BuildTruthModels(config);
    ASSERT_EQ(models.size(), static_cast<std::size_t>(na * nb));
    for (int i = 0; i < na; ++i) {
      for (int j = 0; j < nb; ++j) {
        const TruthModel& m = models[static_cast<std::size_t>(i * nb + j)];
        ASSERT_EQ(m.swept_values.size(), 2u);
        EXPECT_EQ(m.swept_values[0].first, "carriage_offset_m");
        EXPECT_NEAR(m.swept_values[0].second, a[static_cast<std::size_t>(i)], 1e-6);
        EXPECT_EQ(m.swept_values[1].first, "amplifier_gain");
        EXPECT_NEAR(m.swept_values[1].second, b[static_cast<std::size_t>(j)], 1e-6);
        EXPECT_NE(m.label.find("amplifier_gain="), std::string::npos) << m.label;
      }
    }
    // Different values give different plants.
    if (nb > 1) {
      EXPECT_GT((models[0].plant.B - models[1].plant.B).norm(), 0.0);
    }
  }
}

TEST(TruthModelSetTest, NoSweepIsTheNominalModelAndSamplesAreSeeded) {
  const std::string samples =
      "models: {samples: {count: 3, seed: 5, relative_sd: {amplifier_gain: 0.2}}}";
  const std::vector<TruthModel> first =
      BuildTruthModels(LoadTuningConfigString(Config(samples), "t.yaml"));
  const std::vector<TruthModel> again =
      BuildTruthModels(LoadTuningConfigString(Config(samples), "t.yaml"));
  ASSERT_EQ(first.size(), 4u);  // nominal + 3 samples
  EXPECT_EQ(first[0].label, "nominal");
  EXPECT_EQ(first[0].parameter_sample, -1);
  std::set<double> distinct;
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ((first[i].plant.B - again[i].plant.B).norm(), 0.0) << "same seed, same set";
    distinct.insert(first[i].plant.B.norm());
  }
  EXPECT_EQ(distinct.size(), 4u) << "each sample perturbs the plant";
}

TEST(TruthModelSetTest, UnknownSweptParameterNamesTheKey) {
  try {
    BuildTruthModels(
        LoadTuningConfigString(Config("models: {sweep: {no_such_parameter: [1.0]}}"), "t.yaml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "models.sweep.no_such_parameter") << e.what();
  }
}

TEST(TuningConfigVocabularyTest, OldNamesStillLoadWithAWarning) {
  CerrCapture capture;
  const std::string old_text = R"(output_directory: /tmp/x
problem: problems/iibm_axis1
parameter_overrides: {amplifier_gain: 12.9}
design:
  controller: pd
  variables:
    kp_per_m: {initial: 30.0, lower: 1.0, upper: 2000.0, scale: log}
    kd_per_m_s: {initial: 1.0, lower: 0.01, upper: 100.0, scale: log}
models: {sweep: {carriage_offset_m: [-0.1, 0.1]}, parameter_samples: {count: 1, relative_sd: {b_f: 0.1}}}
objective: feedback_disturbance
optimizer: {backend: nlopt}
)";
  const TuningConfig config = LoadTuningConfigString(old_text, "old.yaml");
  ASSERT_EQ(config.models.sweep.size(), 1u);
  EXPECT_EQ(config.models.sweep[0].name, "carriage_offset_m");
  EXPECT_EQ(config.models.sweep[0].values, (std::vector<double>{-0.1, 0.1}));
  EXPECT_EQ(config.models.parameter_sample_count, 1);
  EXPECT_EQ(config.parameter_values.at("amplifier_gain"), 12.9);
  const std::string warnings = capture.text();
  EXPECT_NE(warnings.find("warning: old.yaml: key 'parameter_overrides' is deprecated; use "
                          "'parameter_values'"),
            std::string::npos)
      << warnings;
  EXPECT_NE(warnings.find("'models.parameter_samples' is deprecated; use 'models.samples'"),
            std::string::npos)
      << warnings;
  // The first release's one-parameter sweep ("<name>s_m: [...]" sweeps "<name>_m") still loads
  // with a warning, for any parameter name (the library knows none in particular).
  for (const std::string name : {"carriage_offset", "pulley_radius"}) {
    CerrCapture old_sweep_capture;
    const TuningConfig swept =
        LoadTuningConfigString(Config("models: {" + name + "s_m: [-0.1, 0.1]}"), "t.yaml");
    ASSERT_EQ(swept.models.sweep.size(), 1u) << name;
    EXPECT_EQ(swept.models.sweep[0].name, name + "_m");
    EXPECT_EQ(swept.models.sweep[0].values, (std::vector<double>{-0.1, 0.1}));
    EXPECT_NE(old_sweep_capture.text().find("'models." + name + "s_m' is deprecated; use 'models.sweep." +
                                            name + "_m'"),
              std::string::npos)
        << old_sweep_capture.text();
  }
  // Both spellings at once: which was meant is unknowable.
  EXPECT_THROW(LoadTuningConfigString(
                   Config("models: {sweep: {b_f: [1.0]}, pulley_radiuss_m: [0.0]}"), "t.yaml"),
               InputError);
  // An unknown key that is not of that form is still refused.
  EXPECT_THROW(LoadTuningConfigString(Config("models: {sweeps: {b_f: [1.0]}}"), "t.yaml"),
               InputError);
}

TEST(TuningConstraintsTest, TheSpecIsTheSourceAndConfigsMayOnlyTighten) {
  // No constraints section: the spec's limits, nothing tightened.
  const TuningConfig plain = LoadTuningConfigString(Config(""), "t.yaml");
  const Spec spec = LoadSpec("problems/iibm_axis1/spec.yaml");
  EXPECT_EQ(plain.constraints.settling_time_s, spec.settling_time_s);
  EXPECT_EQ(plain.constraints.overshoot_fraction_max, spec.overshoot_fraction_max);
  EXPECT_EQ(plain.constraints.command_limit, spec.command_limit_v);
  EXPECT_EQ(plain.constraints.phase_margin_deg_min, spec.phase_margin_deg_min);
  EXPECT_TRUE(plain.constraints.tightened.empty());

  // Tighter values are accepted and listed.
  const TuningConfig tight = LoadTuningConfigString(
      Config("", "constraints: {settling_time_s: 0.4, command_limit_v: spec, "
                 "phase_margin_deg_min: 45}"),
      "t.yaml");
  EXPECT_EQ(tight.constraints.settling_time_s, 0.4);
  ASSERT_EQ(tight.constraints.tightened.size(), 2u);
  EXPECT_EQ(tight.constraints.tightened[0].key, "settling_time_s");
  EXPECT_EQ(*tight.constraints.tightened[0].spec_value, spec.settling_time_s);
  EXPECT_EQ(tight.constraints.tightened[1].key, "phase_margin_deg_min");

  // Looser values are input errors naming the key.
  for (const std::string loose :
       {"settling_time_s: 0.8", "command_limit_v: 12", "gain_margin_db_min: 3",
        "overshoot_fraction_max: 0.1"}) {
    try {
      LoadTuningConfigString(Config("", "constraints: {" + loose + "}"), "t.yaml");
      ADD_FAILURE() << "accepted a looser " << loose;
    } catch (const InputError& e) {
      EXPECT_EQ(e.location(), "constraints." + loose.substr(0, loose.find(':'))) << e.what();
    }
  }
}

// constraints.constraint_window_s: the backend's default when absent (Ipopt windows, NLopt one
// row per sample), a given value for either backend, and bad values as InputErrors naming the key.
TEST(TuningConfigTest, ConstraintWindowDefaultsByBackendAndRejectsBadValues) {
  const std::string nlopt = Config("");
  std::string ipopt = nlopt;
  ipopt.replace(ipopt.find("backend: nlopt"), 14, "backend: ipopt");
  const TuningConfig n = LoadTuningConfigString(nlopt, "n.yaml");
  const TuningConfig i = LoadTuningConfigString(ipopt, "i.yaml");
  EXPECT_FALSE(n.constraints.constraint_window_s.has_value());
  EXPECT_EQ(EffectiveConstraintWindowS(n), 0.0);
  EXPECT_EQ(EffectiveConstraintWindowS(i), kDefaultIpoptConstraintWindowS);
  const TuningConfig given =
      LoadTuningConfigString(Config("", "constraints: {constraint_window_s: 0.05}"), "g.yaml");
  EXPECT_EQ(EffectiveConstraintWindowS(given), 0.05);
  std::string ipopt_zero = ipopt;
  ipopt_zero.replace(ipopt_zero.find("objective: feedback_disturbance"), 31,
                     "objective: feedback_disturbance\nconstraints: {constraint_window_s: 0}");
  EXPECT_EQ(EffectiveConstraintWindowS(LoadTuningConfigString(ipopt_zero, "z.yaml")), 0.0);
  for (const std::string bad : {"-0.1", "2.0", "abc", ".nan"}) {  // horizon is 1.5 s
    try {
      LoadTuningConfigString(Config("", "constraints: {constraint_window_s: " + bad + "}"),
                             "t.yaml");
      ADD_FAILURE() << "accepted constraint_window_s " << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.location(), "constraints.constraint_window_s") << e.what();
    }
  }
}

// optimizer.ipopt.limited_memory_max_history (issue 10 item 7): read into IpoptOptions, Ipopt's
// 6 without it, and a negative or non-integer value refused naming the key.
TEST(TuningConfigTest, IpoptLimitedMemoryHistoryIsReadAndBadValuesNameTheKey) {
  const auto with_ipopt = [](const std::string& ipopt) {
    std::string text = Config("");
    text.replace(text.find("optimizer: {backend: nlopt, seed: 1}"), 36,
                 "optimizer: {backend: ipopt, seed: 1, ipopt: {" + ipopt + "}}");
    return text;
  };
  EXPECT_EQ(LoadTuningConfigString(with_ipopt("tol: 1.0e-6"), "d.yaml").ipopt
                .limited_memory_max_history,
            IpoptOptions{}.limited_memory_max_history);
  EXPECT_EQ(LoadTuningConfigString(with_ipopt("limited_memory_max_history: 3"), "h.yaml").ipopt
                .limited_memory_max_history,
            3);
  for (const std::string bad : {"-1", "2.5", "many"}) {
    try {
      LoadTuningConfigString(with_ipopt("limited_memory_max_history: " + bad), "t.yaml");
      ADD_FAILURE() << "accepted limited_memory_max_history " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("limited_memory_max_history"), std::string::npos)
          << e.what();
    }
  }
}

// The verification section (issue 10 item 5): defaults, the named landscape, and bad values as
// InputErrors naming the key and the value; --verify N through EnableVerification.
TEST(TuningConfigTest, VerificationKeysAreReadAndBadValuesNameKeyAndValue) {
  const TuningConfig off = LoadTuningConfigString(Config(""), "t.yaml");
  EXPECT_FALSE(off.verification.enabled);
  const TuningConfig defaults = LoadTuningConfigString(Config("", "verification: {}"), "t.yaml");
  EXPECT_TRUE(defaults.verification.enabled);
  EXPECT_EQ(defaults.verification.samples, 256);
  EXPECT_EQ(defaults.verification.seed, 1u);
  EXPECT_EQ(defaults.verification.landscape_points, 31);
  EXPECT_EQ(defaults.verification.landscape,
            (std::vector<std::string>{"kp_per_m", "kd_per_m_s"}));  // the free ones, in order
  const TuningConfig named = LoadTuningConfigString(
      Config("", "verification: {samples: 64, seed: 9, objective_tolerance: 0.01, "
                 "landscape: [kd_per_m_s, kp_per_m], landscape_points: 11}"),
      "t.yaml");
  EXPECT_EQ(named.verification.samples, 64);
  EXPECT_EQ(named.verification.seed, 9u);
  EXPECT_EQ(named.verification.objective_tolerance, 0.01);
  EXPECT_EQ(named.verification.landscape,
            (std::vector<std::string>{"kd_per_m_s", "kp_per_m"}));
  EXPECT_EQ(named.verification.landscape_points, 11);

  const auto expect_error = [](const std::string& section, const std::string& key,
                               const std::string& value) {
    try {
      LoadTuningConfigString(Config("", "verification: " + section), "t.yaml");
      ADD_FAILURE() << "accepted verification: " << section;
    } catch (const InputError& e) {
      EXPECT_EQ(e.location(), key) << e.what();
      EXPECT_NE(std::string(e.what()).find(value), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("t.yaml"), std::string::npos) << e.what();
    }
  };
  expect_error("{samples: 0}", "verification.samples", "0");
  expect_error("{samples: -5}", "verification.samples", "-5");
  expect_error("{samples: 2.5}", "verification.samples", "2.5");
  expect_error("{samples: 100001}", "verification.samples", "100001");
  expect_error("{seed: -1}", "verification.seed", "-1");
  expect_error("{objective_tolerance: 1.5}", "verification.objective_tolerance", "1.5");
  expect_error("{landscape_points: 2}", "verification.landscape_points", "2");
  expect_error("{landscape: [kp_per_m, ki_per_m]}", "verification.landscape[1]", "ki_per_m");
  expect_error("{landscape: [kp_per_m, kp_per_m]}", "verification.landscape[1]", "kp_per_m");
  expect_error("{landscape: [kp_per_m]}", "verification.landscape", "two free design variables");
  expect_error("{landscape: kp_per_m}", "verification.landscape", "kp_per_m");
  expect_error("{sample: 10}", "verification.sample", "known key");

  // --verify N: enables the section's settings (or the defaults) with N samples.
  TuningConfig flagged = LoadTuningConfigString(Config(""), "t.yaml");
  EnableVerification(flagged, 32);
  EXPECT_TRUE(flagged.verification.enabled);
  EXPECT_EQ(flagged.verification.samples, 32);
  EXPECT_EQ(flagged.verification.landscape.size(), 2u);
  for (long long bad : {0LL, -4LL, 100001LL}) {
    try {
      EnableVerification(flagged, bad);
      ADD_FAILURE() << "accepted --verify " << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.location(), "--verify");
      EXPECT_EQ(e.value(), std::to_string(bad));
    }
  }
}

}  // namespace
}  // namespace frlq
