#include "model/design_model.h"

#include "core/input_file.h"
#include "core/result_directory.h"
#include "core/yaml_view.h"

namespace frlq {
namespace {

// A matrix written as a list of rows: [[a, b], [c, d]]. Rows must have equal length.
Eigen::MatrixXd ReadMatrix(const YamlView& view) {
  const std::vector<YamlView> rows = view.Elements();
  if (rows.empty()) view.Fail("a non-empty list of rows, e.g. [[0, 1], [0, -25]]");
  std::vector<std::vector<double>> values;
  for (const YamlView& row : rows) values.push_back(row.AsDoubleVector());
  const std::size_t columns = values.front().size();
  if (columns == 0) view.Fail("rows with at least one entry");
  for (std::size_t r = 0; r < values.size(); ++r) {
    if (values[r].size() != columns) {
      rows[r].Fail("a row of " + std::to_string(columns) + " entries like the first row");
    }
  }
  Eigen::MatrixXd matrix(static_cast<Eigen::Index>(values.size()),
                         static_cast<Eigen::Index>(columns));
  for (std::size_t r = 0; r < values.size(); ++r) {
    for (std::size_t c = 0; c < columns; ++c) {
      matrix(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = values[r][c];
    }
  }
  return matrix;
}

std::vector<std::string> ReadNames(const YamlView& view) {
  std::vector<std::string> names;
  for (const YamlView& element : view.Elements()) names.push_back(element.AsString());
  return names;
}

}  // namespace

DesignModels LoadDesignModelsString(const std::string& text, const std::string& file_label) {
  const YamlView root = YamlView::LoadString(text, file_label);
  if (!root.IsMap()) root.Fail("a mapping with keys 'default' and 'models'");
  root.CheckKeys({"default", "models", "description"});
  DesignModels result;
  for (const auto& [name, view] : root.Required("models").Entries()) {
    view.CheckKeys(
        {"description", "A", "B", "C", "D", "state_names", "input_names", "output_names"});
    if (result.models.count(name)) {
      throw InputError(file_label, view.path(), name, "a unique model name (duplicate)",
                       view.line());
    }
    StateSpace system;
    system.A = ReadMatrix(view.Required("A"));
    system.B = ReadMatrix(view.Required("B"));
    system.C = ReadMatrix(view.Required("C"));
    if (const auto d = view.Optional("D")) {
      system.D = ReadMatrix(*d);
    } else {
      system.D = Eigen::MatrixXd::Zero(system.C.rows(), system.B.cols());
    }
    if (const auto names = view.Optional("state_names")) system.state_names = ReadNames(*names);
    if (const auto names = view.Optional("input_names")) system.input_names = ReadNames(*names);
    if (const auto names = view.Optional("output_names")) system.output_names = ReadNames(*names);
    // Shape checks here (rather than only StateSpace::IsValid) so that the message names the key.
    const Eigen::Index n = system.A.rows();
    if (system.A.cols() != n) view.Required("A").Fail("a square matrix");
    if (system.B.rows() != n) view.Required("B").Fail(std::to_string(n) + " rows (as A)");
    if (system.C.cols() != n) view.Required("C").Fail(std::to_string(n) + " columns (as A)");
    if (system.D.rows() != system.C.rows() || system.D.cols() != system.B.cols()) {
      view.Required("D").Fail("a " + std::to_string(system.C.rows()) + "x" +
                              std::to_string(system.B.cols()) + " matrix");
    }
    std::string error;
    if (!system.IsValid(&error)) {
      throw InputError(file_label, view.path(), name, "a valid state-space model: " + error,
                       view.line());
    }
    result.models[name] = system;
    result.descriptions[name] = view.GetString("description", "");
  }
  if (result.models.empty()) root.Required("models").Fail("at least one model");
  const YamlView default_view = root.Required("default");
  result.default_model = default_view.AsString();
  if (!result.models.count(result.default_model)) {
    std::string list;
    for (const auto& [name, system] : result.models) list += (list.empty() ? "" : ", ") + name;
    default_view.Fail("the name of a model under 'models' (one of: " + list + ")");
  }
  return result;
}

DesignModels LoadDesignModels(const std::string& path) {
  return LoadDesignModelsString(ReadInputFile(path, InputFileKind::kConfig), path);
}

}  // namespace frlq
