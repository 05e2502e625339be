#include "model/parameter_overrides.h"

#include <cstdio>
#include <sstream>

#include "core/input_file.h"
#include "core/result_directory.h"
#include "core/yaml_view.h"

namespace frlq {

std::map<std::string, double> LoadParameterOverrides(const std::string& path,
                                                     const MechanicalNetwork* network) {
  const YamlView root = YamlView::LoadString(ReadInputFile(path, InputFileKind::kConfig), path);
  if (!root.IsMap()) root.Fail("a mapping with the key 'parameters'");
  root.CheckKeys({"parameters"});
  std::map<std::string, double> overrides;
  const YamlView section = root.Required("parameters");
  for (const auto& [name, view] : section.Entries()) {
    if (overrides.count(name)) {
      throw InputError(path, view.path(), name, "each parameter once (duplicate)", view.line());
    }
    if (network && !network->HasParameter(name)) {
      std::string list;
      for (const auto& n : network->parameter_names()) list += (list.empty() ? "" : ", ") + n;
      throw InputError(path, view.path(), name,
                       "a parameter of model " + network->file() + " (one of: " + list + ")",
                       view.line());
    }
    overrides[name] = view.AsDouble();
  }
  return overrides;
}

Eigen::VectorXd ApplyParameterOverrides(const MechanicalNetwork& network,
                                        const std::map<std::string, double>& overrides,
                                        const Eigen::VectorXd& p, const std::string& source) {
  Eigen::VectorXd result = p.size() == 0 ? network.nominal_parameters() : p;
  Require(result.size() == network.num_parameters(),
          "ApplyParameterOverrides: parameter vector has the wrong size");
  for (const auto& [name, value] : overrides) {
    if (!network.HasParameter(name)) {
      throw InputError(source, "parameters." + name, name,
                       "a parameter of model " + network.file());
    }
    result[network.ParameterIndex(name)] = value;
  }
  const std::string problem = network.ValidateParameters(result);
  if (!problem.empty()) {
    throw InputError(source, "parameters", problem,
                     "overrides that keep model " + network.file() + " physical");
  }
  return result;
}

Eigen::VectorXd ApplyParameterOverrides(const MechanicalNetwork& network, const std::string& path,
                                        const Eigen::VectorXd& p) {
  return ApplyParameterOverrides(network, LoadParameterOverrides(path, &network), p, path);
}

void ApplyParameterOverridesInPlace(MechanicalNetwork& network, const std::string& path) {
  const Eigen::VectorXd p = ApplyParameterOverrides(network, path);
  for (Eigen::Index k = 0; k < p.size(); ++k) {
    network.SetNominalParameter(network.parameter_names()[static_cast<std::size_t>(k)], p[k]);
  }
}

std::string FormatParameterOverrides(const std::map<std::string, double>& overrides,
                                     const std::string& header_comment) {
  std::ostringstream out;
  if (!header_comment.empty()) {
    std::istringstream lines(header_comment);
    std::string line;
    while (std::getline(lines, line)) out << "# " << line << "\n";
  }
  out << "parameters:\n";
  for (const auto& [name, value] : overrides) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%.17g", value);
    out << "  " << name << ": " << buffer << "\n";
  }
  if (overrides.empty()) out << "  {}\n";
  return out.str();
}

}  // namespace frlq
