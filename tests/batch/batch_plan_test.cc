// Job expansion (count, order, ids) and dotted-path overrides on YAML.
#include "batch/batch_plan.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "batch/yaml_override.h"
#include "core/input_error.h"

namespace frlq::batch {
namespace {

const std::string kBase = std::string(FRLQ_SOURCE_DIR) + "/tests/data/batch/base_config.yaml";

std::vector<int> AllJobs(const BatchPlan& plan) {
  std::vector<int> indices;
  for (const PlannedJob& job : plan.jobs) indices.push_back(job.index);
  return indices;
}

// The plan with every job's config made (PlanBatch alone makes only the keys).
BatchPlan Plan(const std::string& body) {
  const std::string text = "batch_name: t\nkind: evaluate\nbase_config: " + kBase +
                           "\noutput_directory: /tmp/frlq_batch_plan_test\n" + body;
  BatchPlan plan = PlanBatch(ParseBatchSpec(text, "plan.yaml"));
  GenerateConfigs(plan, AllJobs(plan));
  return plan;
}

const OverrideSource kSource{"batch.yaml", "sweep.x", "base.yaml"};

std::string ReadBase() {
  std::ifstream in(kBase);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(WithOverride, SetsAnExistingScalarAndLeavesTheInputAlone) {
  const YAML::Node root = YAML::Load("optimizer: {seed: 1, backend: nlopt}");
  const YAML::Node out = WithOverride(root, "optimizer.seed", YAML::Node(7), kSource);
  EXPECT_EQ(out["optimizer"]["seed"].as<int>(), 7);
  EXPECT_EQ(out["optimizer"]["backend"].as<std::string>(), "nlopt");
  EXPECT_EQ(root["optimizer"]["seed"].as<int>(), 1);  // not aliased
}

TEST(WithOverride, CreatesMissingMaps) {
  const YAML::Node root = YAML::Load("a: 1");
  const YAML::Node out = WithOverride(root, "b.c.d", YAML::Load("[1, 2]"), kSource);
  ASSERT_TRUE(out["b"]["c"]["d"].IsSequence());
  EXPECT_EQ(out["b"]["c"]["d"][1].as<int>(), 2);
  EXPECT_EQ(out["a"].as<int>(), 1);
}

TEST(WithOverride, NullNodeBecomesAMap) {
  const YAML::Node out = WithOverride(YAML::Load("a: ~"), "a.b", YAML::Node(3), kSource);
  EXPECT_EQ(out["a"]["b"].as<int>(), 3);
}

TEST(WithOverride, ReplacesAWholeSubtree) {
  const YAML::Node out =
      WithOverride(YAML::Load("m: {x: 1, y: 2}"), "m", YAML::Load("{z: 3}"), kSource);
  EXPECT_FALSE(out["m"]["x"]);
  EXPECT_EQ(out["m"]["z"].as<int>(), 3);
}

TEST(WithOverride, IndexesIntoSequences) {
  const YAML::Node root = YAML::Load("stages: [{gain: 1}, {gain: 2}]");
  const YAML::Node out = WithOverride(root, "stages.1.gain", YAML::Node(5.5), kSource);
  EXPECT_DOUBLE_EQ(out["stages"][1]["gain"].as<double>(), 5.5);
  EXPECT_DOUBLE_EQ(out["stages"][0]["gain"].as<double>(), 1.0);
}

std::string OverrideError(const std::string& yaml, const std::string& path) {
  try {
    WithOverride(YAML::Load(yaml), path, YAML::Node(1), kSource);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for " << path;
  return "";
}

TEST(WithOverride, MissingSequenceIndexIsAnError) {
  const std::string message = OverrideError("stages: [{gain: 1}, {gain: 2}]", "stages.2.gain");
  EXPECT_NE(message.find("batch.yaml"), std::string::npos) << message;
  EXPECT_NE(message.find("sweep.x"), std::string::npos) << message;
  EXPECT_NE(message.find("0..1"), std::string::npos) << message;
  EXPECT_NE(message.find("base.yaml"), std::string::npos) << message;
  EXPECT_NE(OverrideError("stages: [1]", "stages.gain").find("gain"), std::string::npos);
}

TEST(WithOverride, PathThroughAScalarIsAnError) {
  const std::string message = OverrideError("a: 3", "a.b");
  EXPECT_NE(message.find("scalar"), std::string::npos) << message;
}

TEST(WithOverride, EmptyComponentIsAnError) {
  EXPECT_THROW(WithOverride(YAML::Load("a: 1"), "a..b", YAML::Node(1), kSource), InputError);
  EXPECT_THROW(WithOverride(YAML::Load("a: 1"), "", YAML::Node(1), kSource), InputError);
}

TEST(FlowText, CompactOneLine) {
  EXPECT_EQ(FlowText(YAML::Load("[-0.25]")), "[-0.25]");
  EXPECT_EQ(FlowText(YAML::Load("nlopt")), "nlopt");
  EXPECT_EQ(FlowText(YAML::Load("{a: 1}")), "{a: 1}");
}

TEST(PlanBatch, ProductCountAndOrderLastAxisFastest) {
  const BatchPlan plan = Plan(
      "sweep:\n  models.carriage_offsets_m: [[-0.25], [0.0], [0.25]]\n"
      "  optimizer.seed: [1, 2]\n");
  ASSERT_EQ(plan.jobs.size(), 6u);
  const std::vector<std::string> expected = {
      "0000-carriage_offsets_m_-0.25-seed_1", "0001-carriage_offsets_m_-0.25-seed_2",
      "0002-carriage_offsets_m_0.0-seed_1",   "0003-carriage_offsets_m_0.0-seed_2",
      "0004-carriage_offsets_m_0.25-seed_1",  "0005-carriage_offsets_m_0.25-seed_2"};
  for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
    EXPECT_EQ(plan.jobs[i].index, static_cast<int>(i));
    EXPECT_EQ(plan.jobs[i].id, expected[i]);
  }
  const std::vector<std::string> columns = {"base_config", "models.carriage_offsets_m",
                                            "optimizer.seed"};
  EXPECT_EQ(plan.parameter_columns, columns);
  EXPECT_EQ(plan.jobs[3].parameter_values[1], "[0.0]");
  EXPECT_EQ(plan.jobs[3].parameter_values[2], "2");
  EXPECT_EQ(plan.jobs[3].parameter_values[0], kBase);
}

TEST(PlanBatch, SameFileGivesSameIdsAndConfigs) {
  const std::string body =
      "sweep:\n  optimizer.seed: [1, 2, 3]\n  optimizer.backend: [nlopt, ipopt]\n";
  const BatchPlan first = Plan(body);
  const BatchPlan second = Plan(body);
  ASSERT_EQ(first.jobs.size(), 6u);
  std::set<std::string> ids;
  for (std::size_t i = 0; i < first.jobs.size(); ++i) {
    EXPECT_EQ(first.jobs[i].id, second.jobs[i].id);
    EXPECT_EQ(first.jobs[i].config_text, second.jobs[i].config_text);
    EXPECT_EQ(first.jobs[i].config_hash, second.jobs[i].config_hash);
    EXPECT_EQ(first.jobs[i].config_key, second.jobs[i].config_key);
    EXPECT_EQ(first.jobs[i].config_key.size(), 16u);
    ids.insert(first.jobs[i].id);
  }
  EXPECT_EQ(ids.size(), first.jobs.size());  // unique
}

TEST(PlanBatch, GeneratedConfigHasOverridesAndForcedOutputDirectory) {
  const BatchPlan plan = Plan("sweep:\n  optimizer.seed: [4]\n  stages.0.gain: [9.5]\n");
  ASSERT_EQ(plan.jobs.size(), 1u);
  const PlannedJob& job = plan.jobs[0];
  // Single-valued axes do not distinguish jobs: the id is just the index.
  EXPECT_EQ(job.id, "0000");
  const YAML::Node config = YAML::Load(job.config_text);
  EXPECT_EQ(config["optimizer"]["seed"].as<int>(), 4);
  EXPECT_EQ(config["optimizer"]["backend"].as<std::string>(), "nlopt");
  EXPECT_DOUBLE_EQ(config["stages"][0]["gain"].as<double>(), 9.5);
  EXPECT_EQ(config["output_directory"].as<std::string>(),
            "/tmp/frlq_batch_plan_test/jobs/0000/result");
  EXPECT_EQ(plan.ResultDirectoryOf(job).string(), "/tmp/frlq_batch_plan_test/jobs/0000/result");
  EXPECT_EQ(plan.ConfigPath(job).string(), "/tmp/frlq_batch_plan_test/jobs/0000/config.yaml");
  EXPECT_EQ(job.config_hash, StableHash(job.config_text));
}

TEST(PlanBatch, OutputKeyNamesTheForcedKeyAndResultFileTheSummarySource) {
  const BatchPlan plan = Plan("output_key: run.out\nresult_file: metrics.json\n");
  const YAML::Node config = YAML::Load(plan.jobs[0].config_text);
  EXPECT_EQ(config["run"]["out"].as<std::string>(),
            "/tmp/frlq_batch_plan_test/jobs/0000-base_config/result");
  // output_directory is then an ordinary key of the config, left as it was.
  EXPECT_EQ(config["output_directory"].as<std::string>(), "results/should_be_replaced");
  EXPECT_EQ(plan.ResultJsonPath(plan.jobs[0]).string(),
            "/tmp/frlq_batch_plan_test/jobs/0000-base_config/result/metrics.json");
}

TEST(PlanBatch, ExplicitJobsComeFirstThenTheSweep) {
  const BatchPlan plan = Plan(
      "jobs:\n  - {name: centre, overrides: {models.carriage_offsets_m: [0.0], fake.value: 3}}\n"
      "sweep:\n  optimizer.seed: [1, 2]\n");
  ASSERT_EQ(plan.jobs.size(), 3u);
  EXPECT_EQ(plan.jobs[0].id, "0000-centre");
  EXPECT_EQ(plan.jobs[0].name, "centre");
  EXPECT_EQ(plan.jobs[1].id, "0001-seed_1");
  EXPECT_EQ(plan.jobs[2].id, "0002-seed_2");
  const std::vector<std::string> columns = {"base_config", "optimizer.seed",
                                            "models.carriage_offsets_m", "fake.value"};
  EXPECT_EQ(plan.parameter_columns, columns);
  EXPECT_EQ(plan.jobs[0].parameter_values[1], "");  // the explicit job does not set the seed
  EXPECT_EQ(plan.jobs[0].parameter_values[3], "3");
  EXPECT_EQ(YAML::Load(plan.jobs[0].config_text)["fake"]["value"].as<int>(), 3);
  // One job's overrides do not leak into the next job's config (the base config is shared).
  EXPECT_DOUBLE_EQ(YAML::Load(plan.jobs[1].config_text)["fake"]["value"].as<double>(), 1.0);
  EXPECT_FALSE(YAML::Load(plan.jobs[1].config_text)["models"]["carriage_offsets_m"].IsNull());
  EXPECT_EQ(YAML::Load(plan.jobs[2].config_text)["optimizer"]["seed"].as<int>(), 2);
  EXPECT_EQ(YAML::Load(plan.jobs[1].config_text)["optimizer"]["seed"].as<int>(), 1);
}

TEST(PlanBatch, BaseConfigAxisUsesTheFileStemInIds) {
  const std::string text =
      "batch_name: t\nkind: evaluate\noutput_directory: /tmp/o\nsweep:\n"
      "  base_config: [" +
      kBase + ", " + kBase + "]\n";
  const BatchPlan plan = PlanBatch(ParseBatchSpec(text, "plan.yaml"));
  ASSERT_EQ(plan.jobs.size(), 2u);
  EXPECT_EQ(plan.jobs[0].id, "0000-base_config");
  EXPECT_EQ(plan.jobs[1].id, "0001-base_config");
}

TEST(PlanBatch, NoJobsNoSweepRunsTheBaseConfigOnce) {
  const BatchPlan plan = Plan("");
  ASSERT_EQ(plan.jobs.size(), 1u);
  EXPECT_EQ(plan.jobs[0].id, "0000-base_config");
}

TEST(PlanBatch, LongIdsAreCutWithAHash) {
  const BatchPlan plan = Plan(
      "sweep:\n  a_very_long_parameter_name_number_one: [aaaaaaaaaaaaaaaaaaaa, b]\n"
      "  a_very_long_parameter_name_number_two: [cccccccccccccccccccc, d]\n");
  ASSERT_EQ(plan.jobs.size(), 4u);
  EXPECT_LE(plan.jobs[0].id.size(), 5u + 60u);
  EXPECT_NE(plan.jobs[0].id, plan.jobs[1].id);
}

TEST(PlanBatch, MissingBaseConfigNamesTheBatchKey) {
  try {
    PlanBatch(ParseBatchSpec(
        "batch_name: t\nkind: tune\nbase_config: /nonexistent.yaml\noutput_directory: o\n",
        "plan.yaml"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("plan.yaml"), std::string::npos) << e.what();
  }
}

// PlanBatch makes no config text, so an invalid override path is found when the configs of the
// jobs that will run are made (before `frlq batch` writes anything); the message names the
// job's own sweep position, recovered from its index (here job 3 of a 2 x 2 sweep: [1]).
TEST(PlanBatch, OverrideIntoMissingSequenceIndexFailsWhenConfigsAreGenerated) {
  const std::string text = "batch_name: t\nkind: evaluate\nbase_config: " + kBase +
                           "\noutput_directory: /tmp/frlq_batch_plan_test\n"
                           "sweep:\n  stages.5.gain: [1, 2]\n  optimizer.seed: [1, 2]\n";
  BatchPlan plan = PlanBatch(ParseBatchSpec(text, "plan.yaml"));
  ASSERT_EQ(plan.jobs.size(), 4u);
  EXPECT_TRUE(plan.jobs[3].config_text.empty());
  try {
    GenerateConfigs(plan, {3});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep.stages.5.gain[1]"), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), "plan.yaml");
  }
  EXPECT_THROW(ConfigTextOf(plan, plan.jobs[0]), InputError);
  EXPECT_THROW(Plan("sweep:\n  stages.5.gain: [1, 2]\n"), InputError);
}

// The config key: the same for the same base config bytes, output folder and overrides; another
// for any change of the base file (even a comment, which leaves the text alone), of an override
// value (also of its type: quoted "3" against 3, or its style: flow against block), of the
// output folder; ConfigTextOf makes the same text as GenerateConfigs.
TEST(PlanBatch, ConfigKeyChangesWithEveryInputOfTheConfig) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("frlq_plan_key_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string base_text = ReadBase();
  auto plan_with = [&](const std::string& base, const std::string& sweep,
                       const std::string& output) {
    std::ofstream(dir / "base.yaml") << base;
    const std::string text = "batch_name: t\nkind: evaluate\nbase_config: " +
                             (dir / "base.yaml").string() + "\noutput_directory: " + output +
                             "\nsweep:\n" + sweep;
    return PlanBatch(ParseBatchSpec(text, "plan.yaml"));
  };
  const std::string sweep = "  fake.value: [1, 2, '3']\n  models.carriage_offsets_m: [[0.0]]\n";
  const BatchPlan reference = plan_with(base_text, sweep, "/tmp/o");
  ASSERT_EQ(reference.jobs.size(), 3u);
  std::set<std::string> keys;
  for (const PlannedJob& job : reference.jobs) keys.insert(job.config_key);
  EXPECT_EQ(keys.size(), 3u);

  const BatchPlan same = plan_with(base_text, sweep, "/tmp/o");
  const BatchPlan comment = plan_with(base_text + "# a comment\n", sweep, "/tmp/o");
  const BatchPlan edited = plan_with(base_text + "extra: 1\n", sweep, "/tmp/o");
  const BatchPlan elsewhere = plan_with(base_text, sweep, "/tmp/o2");
  const BatchPlan quoted =
      plan_with(base_text, "  fake.value: ['1', 2, '3']\n  models.carriage_offsets_m: [[0.0]]\n",
                "/tmp/o");
  const BatchPlan block = plan_with(
      base_text, "  fake.value: [1, 2, '3']\n  models.carriage_offsets_m:\n    - - 0.0\n", "/tmp/o");
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(same.jobs[i].config_key, reference.jobs[i].config_key) << i;
    EXPECT_NE(comment.jobs[i].config_key, reference.jobs[i].config_key) << i;
    EXPECT_EQ(ConfigTextOf(comment, comment.jobs[i]), ConfigTextOf(reference, reference.jobs[i]));
    EXPECT_NE(edited.jobs[i].config_key, reference.jobs[i].config_key) << i;
    EXPECT_NE(elsewhere.jobs[i].config_key, reference.jobs[i].config_key) << i;
    EXPECT_NE(block.jobs[i].config_key, reference.jobs[i].config_key) << i;
  }
  EXPECT_NE(quoted.jobs[0].config_key, reference.jobs[0].config_key);
  EXPECT_EQ(quoted.jobs[1].config_key, reference.jobs[1].config_key);

  BatchPlan generated = plan_with(base_text, sweep, "/tmp/o");
  GenerateConfigs(generated, {0, 2});
  EXPECT_TRUE(generated.jobs[1].config_text.empty());
  for (int i : {0, 2}) {
    const PlannedJob& job = generated.jobs[static_cast<std::size_t>(i)];
    EXPECT_EQ(job.config_text, ConfigTextOf(reference, reference.jobs[static_cast<std::size_t>(i)]));
    EXPECT_EQ(job.config_hash, StableHash(job.config_text));
  }
  std::filesystem::remove_all(dir);
}

// A sweep whose product passes the job limit (1,000,000) is refused before any job is expanded:
// 20 two-value axes (2^20 = 1,048,576 jobs) and 64 (2^64, which wraps a std::size_t product to
// 0 and would silently plan no sweep job at all).
TEST(PlanBatch, RefusesASweepOverTheJobLimit) {
  for (int axes : {20, 64}) {
    std::string body = "sweep:\n";
    for (int a = 0; a < axes; ++a) body += "  fake.a" + std::to_string(a) + ": [1, 2]\n";
    try {
      Plan(body);
      ADD_FAILURE() << axes << " two-value axes accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "plan.yaml");
      EXPECT_EQ(e.location(), "sweep");
      EXPECT_NE(std::string(e.what()).find("at most 1000000 jobs"), std::string::npos) << e.what();
    }
  }
}

// PlanBatch applies overrides while it emits the config (no copy of the base config per job);
// the definition of a job's config is WithOverride per override, then the forced output key,
// then one emit. Property over 40 random base configs (nested block and flow maps and
// sequences, quoted, tagged, null and multi-word scalars) and random overrides (existing
// scalars, new keys, paths through null, sequence indices, list and map values, overlapping
// paths, which take the copying path): the texts, hence the config hashes that resume compares
// with job.json of earlier versions, are identical.
std::string RandomScalar(std::mt19937& rng) {
  static const std::vector<std::string> kScalars = {
      "1",  "-0.25", "nlopt", "\"quoted text\"", "'single'", "~",    "true", "a b c",
      "1e-3", "!!str 5", "\"with: colon\"", "x#y", "\"\"", "[]", "{}", "0x1F"};
  return kScalars[std::uniform_int_distribution<std::size_t>(0, kScalars.size() - 1)(rng)];
}

// A random YAML value of at most `depth` levels, in block style (indented by `indent`) or flow.
std::string RandomYaml(std::mt19937& rng, int depth, int indent, bool flow) {
  std::uniform_int_distribution<int> kind(0, depth > 0 ? 3 : 0);
  const int k = kind(rng);
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  const int n = std::uniform_int_distribution<int>(1, 3)(rng);
  if (k == 0) return RandomScalar(rng);
  if (k == 1 || flow) {  // flow collection
    const bool map = std::uniform_int_distribution<int>(0, 1)(rng) == 1;
    std::string text = map ? "{" : "[";
    for (int i = 0; i < n; ++i) {
      text += (i ? ", " : "") + (map ? "k" + std::to_string(i) + ": " : std::string()) +
              RandomYaml(rng, depth - 1, 0, true);
    }
    return text + (map ? "}" : "]");
  }
  std::string text;
  for (int i = 0; i < n; ++i) {
    const std::string child = RandomYaml(rng, depth - 1, indent + 2, false);
    const bool nested = child.find('\n') != std::string::npos;
    text += "\n" + pad + (k == 2 ? "k" + std::to_string(i) + ":" : "-") +
            (nested ? child : " " + child);
  }
  return text;
}

TEST(PlanBatch, ConfigTextEqualsTheCopyingDefinitionOnRandomConfigs) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("frlq_plan_fast_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::mt19937 rng(20261217);
  const std::vector<std::string> paths = {"a", "a.k0", "a.k1.k0", "b", "b.0", "b.1.k0",
                                          "c.new", "c.new.deeper", "n.x", "s.0", "s.2",
                                          "fresh.key", "a.k0.k1"};
  int compared = 0, fast_eligible = 0;
  for (int draw = 0; draw < 40; ++draw) {
    std::string base = "output_directory: old\n";
    base += "a:" + RandomYaml(rng, 2, 2, false) + "\n";
    if (base.back() == '\n' && base[base.size() - 2] == ':') base.insert(base.size() - 1, " ~");
    base += "b:" + RandomYaml(rng, 2, 2, false) + "\n";
    base += "n:\ns: [1, {q: 2}, three]\ntagged: !custom value\n";
    // Scalars after "a:" need a space: RandomYaml returns "1" for them.
    std::string fixed;
    for (std::size_t i = 0; i < base.size(); ++i) {
      fixed += base[i];
      if (base[i] == ':' && i + 1 < base.size() && base[i + 1] != ' ' && base[i + 1] != '\n') {
        fixed += ' ';
      }
    }
    const std::filesystem::path file = dir / ("base" + std::to_string(draw) + ".yaml");
    std::ofstream(file) << fixed;
    YAML::Node parsed;
    try {
      parsed = YAML::LoadFile(file.string());
    } catch (const YAML::Exception&) {
      continue;  // the generator made invalid YAML; draw again
    }
    // Two to four overrides of random paths with random values.
    const int count = std::uniform_int_distribution<int>(1, 3)(rng);
    std::string overrides;
    std::vector<std::pair<std::string, std::string>> chosen;
    for (int i = 0; i < count; ++i) {
      const std::string path =
          paths[std::uniform_int_distribution<std::size_t>(0, paths.size() - 1)(rng)];
      const std::string value = RandomYaml(rng, 1, 0, true);
      chosen.emplace_back(path, value);
      overrides += "      " + path + ": " + value + "\n";
    }
    const std::string batch = "batch_name: t\nkind: evaluate\nbase_config: " + file.string() +
                              "\noutput_directory: " + (dir / ("out" + std::to_string(draw))).string() +
                              "\njobs:\n  - name: j\n    overrides:\n" + overrides;
    BatchPlan plan;
    try {
      plan = PlanBatch(ParseBatchSpec(batch, "random.yaml"));
      GenerateConfigs(plan, AllJobs(plan));
    } catch (const InputError&) {
      continue;  // an invalid path for this config (through a scalar, a missing index)
    }
    ASSERT_EQ(plan.jobs.size(), 1u);
    // The definition.
    YAML::Node config = YAML::Clone(parsed);
    for (const Override& o : plan.jobs[0].overrides) {
      config.reset(WithOverride(config, o.path, o.value, kSource));
    }
    config.reset(WithOverride(config, "output_directory",
                              YAML::Node(plan.ResultDirectoryOf(plan.jobs[0]).string()), kSource));
    YAML::Emitter out;
    out << config;
    EXPECT_EQ(plan.jobs[0].config_text, std::string(out.c_str()) + "\n")
        << "draw " << draw << ", base:\n" << fixed << "overrides:\n" << overrides;
    ++compared;
    std::set<std::string> distinct;
    for (const auto& [path, value] : chosen) distinct.insert(path);
    if (distinct.size() == chosen.size()) ++fast_eligible;
  }
  EXPECT_GE(compared, 20);  // enough valid draws to mean something
  EXPECT_GE(fast_eligible, 10);
  std::filesystem::remove_all(dir);
}

TEST(StableHash, KnownFnv1aValues) {
  // FNV-1a 64 reference values (the FNV specification's test vectors).
  EXPECT_EQ(StableHash(""), "cbf29ce484222325");
  EXPECT_EQ(StableHash("a"), "af63dc4c8601ec8c");
}

}  // namespace
}  // namespace frlq::batch
