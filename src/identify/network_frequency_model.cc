#include "identify/network_frequency_model.h"

#include <algorithm>

#include "core/input_error.h"
#include "model/second_order_model.h"

namespace frlq {

NetworkFrequencyModel::NetworkFrequencyModel(MechanicalNetwork network,
                                             std::vector<std::string> free_parameters,
                                             const std::string& output_name,
                                             Eigen::VectorXd base_parameters)
    : network_(std::move(network)),
      free_parameters_(std::move(free_parameters)),
      base_(std::move(base_parameters)),
      output_name_(output_name) {
  if (base_.size() == 0) base_ = network_.nominal_parameters();
  if (base_.size() != network_.num_parameters()) {
    throw InputError(network_.file(), "base parameters", std::to_string(base_.size()),
                     std::to_string(network_.num_parameters()) + " values (one per parameter)");
  }
  for (const std::string& name : free_parameters_) {
    const Eigen::Index index = network_.ParameterIndex(name);  // throws InputError when unknown
    if (std::find(free_indices_.begin(), free_indices_.end(), index) != free_indices_.end()) {
      throw InputError(network_.file(), "free parameters", name, "each parameter listed once");
    }
    free_indices_.push_back(index);
  }
  const std::vector<std::string> outputs = network_.output_names();
  const auto it = std::find(outputs.begin(), outputs.end(), output_name);
  if (it == outputs.end()) {
    std::string list;
    for (const auto& o : outputs) list += (list.empty() ? "" : ", ") + o;
    throw InputError(network_.file(), "output", output_name,
                     "an output of the model (" + list + ")");
  }
  output_ = static_cast<int>(it - outputs.begin());
}

template <typename T>
std::vector<Complex<T>> NetworkFrequencyModel::EvaluateTemplate(
    const std::vector<T>& parameters, const std::vector<double>& omega_rad_s) const {
  Require(parameters.size() == free_indices_.size(),
          "NetworkFrequencyModel: " + std::to_string(parameters.size()) + " values for " +
              std::to_string(free_indices_.size()) + " free parameters");
  Eigen::Matrix<T, Eigen::Dynamic, 1> p(base_.size());
  for (Eigen::Index i = 0; i < base_.size(); ++i) p[i] = T(base_[i]);
  for (std::size_t i = 0; i < free_indices_.size(); ++i) p[free_indices_[i]] = parameters[i];
  const SecondOrderModel<T> model = network_.AssembleSecondOrder<T>(p);
  const std::vector<ComplexResponse<T>> h =
      SecondOrderFrequencyResponse<T>(model, omega_rad_s, output_);
  std::vector<Complex<T>> out;
  out.reserve(h.size());
  for (const auto& value : h) out.push_back(Complex<T>{value.real, value.imag});
  return out;
}

std::vector<Complex<double>> NetworkFrequencyModel::Evaluate(
    const std::vector<double>& parameters, const std::vector<double>& omega_rad_s) const {
  return EvaluateTemplate(parameters, omega_rad_s);
}

std::vector<Complex<FitJet>> NetworkFrequencyModel::Evaluate(
    const std::vector<FitJet>& parameters, const std::vector<double>& omega_rad_s) const {
  return EvaluateTemplate(parameters, omega_rad_s);
}

Eigen::VectorXd NetworkFrequencyModel::FullParameters(
    const std::vector<double>& free_values) const {
  Require(free_values.size() == free_indices_.size(),
          "NetworkFrequencyModel::FullParameters: wrong number of values");
  Eigen::VectorXd p = base_;
  for (std::size_t i = 0; i < free_indices_.size(); ++i) p[free_indices_[i]] = free_values[i];
  return p;
}

std::vector<double> NetworkFrequencyModel::BaseFreeValues() const {
  std::vector<double> values;
  for (const Eigen::Index index : free_indices_) values.push_back(base_[index]);
  return values;
}

}  // namespace frlq
