#include "tune/identified_uncertainty.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "core/input_error.h"
#include "core/input_file.h"

namespace frlq {
namespace {

constexpr const char* kSchema = "frlq.identification_result";
constexpr int kSchemaVersion = 1;
// Eigenvalues of the covariance below -kSemidefiniteTolerance * largest are refused (a
// covariance from a pseudo-inverse is semi-definite up to round-off).
constexpr double kSemidefiniteTolerance = 1e-10;

double NumberOrNan(const nlohmann::json& value) {
  return value.is_number() ? value.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::vector<std::string> IdentifiedUncertainty::unsampled_names() const {
  std::vector<std::string> names;
  for (const IdentifiedParameter& p : parameters) {
    if (!p.sampled) names.push_back(p.name);
  }
  return names;
}

std::vector<std::map<std::string, double>> IdentifiedUncertainty::Draw(int count,
                                                                        std::uint64_t seed) const {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Index k = static_cast<Eigen::Index>(sampled.size());
  std::vector<std::map<std::string, double>> draws;
  for (int s = 0; s < count; ++s) {
    Eigen::VectorXd z(k);
    for (Eigen::Index i = 0; i < k; ++i) z[i] = normal(rng);  // fixed order: sample, parameter
    const Eigen::VectorXd delta = theta_factor * z;
    std::map<std::string, double> draw;
    for (Eigen::Index i = 0; i < k; ++i) {
      const IdentifiedParameter& p = parameters[sampled[i]];
      draw[p.name] = p.log_scale ? p.value * std::exp(delta[i]) : p.value + delta[i];
    }
    draws.push_back(std::move(draw));
  }
  return draws;
}

IdentifiedUncertainty LoadIdentifiedUncertainty(const std::string& path,
                                                const std::string& referrer,
                                                const std::string& key) {
  const std::string text = ReadInputFile(path, InputFileKind::kConfig);
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(referrer, key, path, std::string("a JSON identification result (") +
                                              e.what() + ")");
  }
  const auto fail = [&](const std::string& where, const std::string& value,
                        const std::string& expected) {
    throw InputError(path, where, value, expected + " (file named by " + key + " in " + referrer +
                                             ")");
  };
  if (!json.is_object() || json.value("schema", std::string()) != kSchema) {
    fail("schema", json.is_object() && json.contains("schema") ? json["schema"].dump() : "",
         std::string("an identification result (schema ") + kSchema + ", from frlq identify)");
  }
  if (!json.contains("schema_version") || !json["schema_version"].is_number_integer() ||
      json["schema_version"].get<int>() != kSchemaVersion) {
    fail("schema_version", json.contains("schema_version") ? json["schema_version"].dump() : "",
         "schema version " + std::to_string(kSchemaVersion));
  }
  if (!json.contains("parameters") || !json["parameters"].is_array() ||
      json["parameters"].empty()) {
    fail("parameters", "", "a non-empty array of fitted parameters");
  }
  IdentifiedUncertainty out;
  out.file = path;
  const nlohmann::json& parameters = json["parameters"];
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const nlohmann::json& p = parameters[i];
    const std::string where = "parameters[" + std::to_string(i) + "]";
    if (!p.is_object() || !p.contains("name") || !p["name"].is_string() || !p.contains("value") ||
        !p["value"].is_number() || !p.contains("scale") || !p["scale"].is_string()) {
      fail(where, p.dump().substr(0, 80), "an object with name, value and scale");
    }
    IdentifiedParameter parameter;
    parameter.name = p["name"].get<std::string>();
    parameter.value = p["value"].get<double>();
    const std::string scale = p["scale"].get<std::string>();
    if (scale != "log" && scale != "linear") fail(where + ".scale", scale, "log or linear");
    parameter.log_scale = scale == "log";
    if (parameter.log_scale && !(parameter.value > 0.0)) {
      fail(where + ".value", p["value"].dump(), "a positive value (log scale)");
    }
    parameter.theta_sd = p.contains("theta_sd") ? NumberOrNan(p["theta_sd"]) : std::nan("");
    if (parameter.theta_sd < 0.0) fail(where + ".theta_sd", p["theta_sd"].dump(), ">= 0");
    const bool identifiable = p.value("identifiable", true);
    parameter.sampled = identifiable && std::isfinite(parameter.theta_sd);
    if (parameter.sampled) out.sampled.push_back(static_cast<int>(i));
    out.parameters.push_back(parameter);
  }
  if (out.sampled.empty()) {
    fail("parameters", "", "at least one identifiable parameter with a finite theta_sd");
  }
  const std::size_t n = parameters.size();
  const nlohmann::json* correlation = json.contains("correlation") ? &json["correlation"] : nullptr;
  if (correlation != nullptr && !(correlation->is_array() && correlation->size() == n)) {
    fail("correlation", "", "a " + std::to_string(n) + "x" + std::to_string(n) + " matrix");
  }
  const Eigen::Index k = static_cast<Eigen::Index>(out.sampled.size());
  out.theta_covariance.resize(k, k);
  for (Eigen::Index a = 0; a < k; ++a) {
    for (Eigen::Index b = 0; b < k; ++b) {
      const int i = out.sampled[a], j = out.sampled[b];
      double r = a == b ? 1.0 : 0.0;
      if (correlation != nullptr && a != b) {
        const nlohmann::json& row = (*correlation)[i];
        if (!row.is_array() || row.size() != n) {
          fail("correlation[" + std::to_string(i) + "]", "", "a row of " + std::to_string(n));
        }
        r = NumberOrNan(row[j]);
        if (!(r >= -1.0 && r <= 1.0)) {
          fail("correlation[" + std::to_string(i) + "][" + std::to_string(j) + "]", row[j].dump(),
               "a number in [-1, 1] (both parameters are identifiable)");
        }
      }
      out.theta_covariance(a, b) = out.parameters[i].theta_sd * out.parameters[j].theta_sd * r;
    }
  }
  out.theta_covariance = 0.5 * (out.theta_covariance + out.theta_covariance.transpose()).eval();
  // Symmetric square root: exact for a semi-definite covariance (a Cholesky factor needs it
  // definite, and the correlations of a nearly determined pair are ~0.97 and more).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(out.theta_covariance);
  const Eigen::VectorXd lambda = eigen.eigenvalues();
  const double largest = std::max(lambda.cwiseAbs().maxCoeff(), 1e-300);
  if (lambda.minCoeff() < -kSemidefiniteTolerance * largest) {
    fail("correlation", "", "a positive semi-definite covariance (smallest eigenvalue " +
                                std::to_string(lambda.minCoeff() / largest) + " of the largest)");
  }
  out.theta_factor = eigen.eigenvectors() * lambda.cwiseMax(0.0).cwiseSqrt().asDiagonal() *
                     eigen.eigenvectors().transpose();
  return out;
}

}  // namespace frlq
