// docs/config_reference.md cannot drift from the loaders: every shipped problem file and config
// is loaded with a YamlKeyRecorder (core/yaml_view.h), which records the keys each loader
// accepts (CheckKeys) or looks up; the recorded key patterns of each file kind must equal the
// keys of that kind's tables in the doc, both ways (a key the loaders accept but the doc omits,
// and a documented key no loader knows, both fail, naming the key).
//
// To regenerate the key column after a loader change:
//   FRLQ_PRINT_KEYS=1 build/tests/docs/docs_config_reference_test
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "batch/batch_spec.h"
#include "cli/example_configs.h"
#include "core/yaml_view.h"
#include "frf/excite_config.h"
#include "frf/frf_config.h"
#include "identify/identification_config.h"
#include "model/design_model.h"
#include "model/mechanical_network.h"
#include "model/parameter_overrides.h"
#include "model/spec.h"
#include "pipeline/evaluation_config.h"
#include "pipeline/main_job.h"
#include "tune/tuning_config.h"

namespace frlq {
namespace {

namespace fs = std::filesystem;

struct FileKind {
  std::string name;  ///< the doc's marker: <!-- keys: NAME -->
  std::function<void(const std::string&)> load;
};

std::vector<FileKind> Kinds() {
  return {
      {"model", [](const std::string& f) { (void)MechanicalNetwork::LoadFile(f); }},
      {"design_model", [](const std::string& f) { (void)LoadDesignModels(f); }},
      {"spec", [](const std::string& f) { (void)LoadSpec(f); }},
      {"parameter_overrides", [](const std::string& f) { (void)LoadParameterOverrides(f); }},
      {"identify", [](const std::string& f) { (void)LoadIdentificationConfig(f); }},
      {"tune", [](const std::string& f) { (void)LoadTuningConfig(f); }},
      {"evaluate", [](const std::string& f) { (void)LoadEvaluationConfig(f); }},
      {"run",
       [](const std::string& f) {
         // configs/run_<problem>.yaml runs problems/<problem>; the example runs the belt axis.
         const std::string stem = fs::path(f).stem().string();
         const std::string problem = stem.rfind("run_", 0) == 0 ? stem.substr(4) : "two_mass_belt";
         (void)LoadMainJobConfig(f, "problems/" + problem);
       }},
      {"batch", [](const std::string& f) { (void)batch::LoadBatchSpec(f); }},
      {"excite", [](const std::string& f) { (void)frf::LoadExciteConfig(f); }},
      {"frf", [](const std::string& f) { (void)frf::LoadFrfConfig(f); }},
  };
}

// Which kind a shipped file is; "" for a file the test does not know (a failure: classify it).
std::string KindOf(const fs::path& file) {
  const std::string name = file.filename().string();
  const std::string parent = file.parent_path().filename().string();
  auto starts = [&name](const char* prefix) { return name.rfind(prefix, 0) == 0; };
  if (file.parent_path().parent_path().filename() == "problems" ||
      file.parent_path().parent_path().parent_path().filename() == "problems") {
    if (parent == "data") return name.find("parameters") != std::string::npos
                                     ? "parameter_overrides"
                                     : "";
    if (starts("model")) return "model";
    if (name == "design_model.yaml") return "design_model";
    if (name == "spec.yaml") return "spec";
    return "";
  }
  if (starts("identify_")) return "identify";
  if (starts("tune_") || starts("bench_tune_")) return "tune";
  if (starts("run_")) return "run";
  if (starts("batch_")) return "batch";
  if (starts("excite_")) return "excite";
  if (starts("frf_")) return "frf";
  if (starts("paper_table2") || starts("evaluate_")) return "evaluate";
  return "";
}

std::vector<fs::path> ShippedYamlFiles() {
  std::vector<fs::path> files;
  for (const char* root : {"configs", "problems"}) {
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
      if (entry.is_regular_file() && entry.path().extension() == ".yaml") {
        files.push_back(entry.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Keys of the doc's tables, by kind: rows "| `key` | ..." after a "<!-- keys: KIND -->" marker,
// up to the next marker.
std::map<std::string, std::set<std::string>> DocumentedKeys(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::map<std::string, std::set<std::string>> keys;
  std::string line, kind;
  while (std::getline(in, line)) {
    const std::string marker = "<!-- keys: ";
    if (line.rfind(marker, 0) == 0) {
      kind = line.substr(marker.size(), line.find(" -->") - marker.size());
      keys[kind];
      continue;
    }
    if (kind.empty() || line.rfind("| `", 0) != 0) continue;
    const std::size_t end = line.find('`', 3);
    if (end != std::string::npos) keys[kind].insert(line.substr(3, end - 3));
  }
  return keys;
}

TEST(ConfigReferenceTest, EveryShippedFileLoadsAndItsKeysAreDocumentedBothWays) {
  std::map<std::string, std::set<std::string>> recorded;
  std::map<std::string, std::function<void(const std::string&)>> loaders;
  for (const auto& kind : Kinds()) {
    loaders[kind.name] = kind.load;
    recorded[kind.name];
  }
  for (const fs::path& file : ShippedYamlFiles()) {
    const std::string kind = KindOf(file);
    if (kind.empty()) {
      ADD_FAILURE() << file << ": not classified; add its kind to KindOf and its keys to "
                               "docs/config_reference.md";
      continue;
    }
    YamlKeyRecorder recorder;
    try {
      loaders.at(kind)(file.string());
    } catch (const std::exception& e) {
      ADD_FAILURE() << file << " (" << kind << ") does not load: " << e.what();
      continue;
    }
    const std::set<std::string> keys = recorder.KeysOf(file.string());
    EXPECT_FALSE(keys.empty()) << file << ": no keys recorded";
    recorded[kind].insert(keys.begin(), keys.end());
  }
  // Every command's --example-config loads, and its keys count like a shipped file's.
  const fs::path examples = fs::temp_directory_path() / "frlq_config_reference_examples";
  fs::create_directories(examples);
  for (const std::string& command : cli::CommandsWithExampleConfig()) {
    const std::string kind = command;
    const std::string path = (examples / ("example_" + command + ".yaml")).string();
    std::ofstream(path) << cli::ExampleConfig(command);
    YamlKeyRecorder recorder;
    try {
      loaders.at(kind)(path);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "frlq " << command << " --example-config does not load: " << e.what();
      continue;
    }
    const std::set<std::string> keys = recorder.KeysOf(path);
    recorded[kind].insert(keys.begin(), keys.end());
  }
  if (std::getenv("FRLQ_PRINT_KEYS")) {
    for (const auto& [kind, keys] : recorded) {
      std::cout << "<!-- keys: " << kind << " -->\n";
      for (const auto& key : keys) std::cout << "| `" << key << "` |  |  |  |  |\n";
    }
  }
  const auto documented = DocumentedKeys("docs/config_reference.md");
  for (const auto& [kind, keys] : recorded) {
    const auto doc = documented.find(kind);
    if (doc == documented.end()) {
      ADD_FAILURE() << "docs/config_reference.md has no table '<!-- keys: " << kind << " -->'";
      continue;
    }
    for (const auto& key : keys) {
      EXPECT_TRUE(doc->second.count(key)) << kind << ": key `" << key
                                          << "` is accepted by the loader but not documented";
    }
    for (const auto& key : doc->second) {
      EXPECT_TRUE(keys.count(key)) << kind << ": key `" << key
                                   << "` is documented but no shipped file's loader knows it";
    }
  }
}

TEST(ConfigReferenceTest, RecorderNamesFreeMapEntriesAndSequenceElements) {
  YamlKeyRecorder recorder;
  const YamlView root = YamlView::LoadString(
      "parameters: {a: {value: 1}, b: {value: 2}}\nlist: [{x: 1}, {x: 2}]\n", "inline");
  root.CheckKeys({"parameters", "list"});
  for (const auto& [name, entry] : root.Required("parameters").Entries()) {
    entry.CheckKeys({"value", "unit"});
  }
  for (const auto& element : root.Required("list").Elements()) (void)element.GetDouble("x", 0);
  const std::set<std::string> expected = {"list",
                                          "list[].x",
                                          "parameters",
                                          "parameters.<name>",
                                          "parameters.<name>.unit",
                                          "parameters.<name>.value"};
  EXPECT_EQ(recorder.KeysOf("inline"), expected);
  {
    YamlKeyRecorder inner;  // nesting: the inner recorder takes the keys, the outer none
    (void)root.Has("other");
    EXPECT_EQ(inner.KeysOf("inline"), std::set<std::string>{"other"});
  }
  EXPECT_EQ(recorder.KeysOf("inline").count("other"), 0u);
}

}  // namespace
}  // namespace frlq
