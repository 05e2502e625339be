// A MechanicalNetwork's frequency response as a FrequencyResponseModel of chosen parameters.
//
// The response of one named output to the network's command u, as a function of a subset of the
// network's named parameters (the "free" ones, e.g. amplifier_gain, b_m, b_f, K_belt); the others
// stay at the values of `base_parameters` (default: the network's nominal values). Evaluation
// assembles the second-order form with MechanicalNetwork::AssembleSecondOrder<T> (T = double and
// T = FitJet, so the parameter derivatives of M, C, K, b and the motor data come from Jets), then
// (EvaluationMethod::kModal, opt-in: its agreement test with the direct solve does not pass yet
// above the belt mode, where the partial fractions cancel) forms the first-order state matrices and their
// derivatives and evaluates every frequency from ONE eigendecomposition per parameter set
// (ModalFrequencyResponse): O(n) per frequency for the value and O(n^2) per derivative
// direction, instead of a complex n x n elimination per frequency carried out in Jets. When the
// eigenvector matrix is ill-conditioned (defective A), it falls back to the elimination
// (kDirectSolve, the default), which is always available and is what the unit test compares
// against.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "identify/frequency_model.h"
#include "identify/modal_frequency_response.h"
#include "model/mechanical_network.h"
#include "model/second_order_model.h"

namespace frlq {

enum class EvaluationMethod {
  kModal,        ///< one eigendecomposition per parameter set (falls back to kDirectSolve)
  kDirectSolve,  ///< complex Gaussian elimination of the dynamic stiffness per frequency
};

class NetworkFrequencyModel final : public FrequencyResponseModel {
 public:
  /// Throws InputError naming the unknown parameter or output (listing the available names), a
  /// parameter listed twice, or a base vector of the wrong size.
  NetworkFrequencyModel(MechanicalNetwork network, std::vector<std::string> free_parameters,
                        const std::string& output_name,
                        Eigen::VectorXd base_parameters = Eigen::VectorXd(),
                        EvaluationMethod method = EvaluationMethod::kDirectSolve);

  std::vector<std::string> ParameterNames() const override { return free_parameters_; }
  std::vector<Complex<double>> Evaluate(const std::vector<double>& parameters,
                                        const std::vector<double>& omega_rad_s) const override;
  std::vector<Complex<FitJet>> Evaluate(const std::vector<FitJet>& parameters,
                                        const std::vector<double>& omega_rad_s) const override;

  /// The network's full parameter vector with the free values inserted (network order).
  Eigen::VectorXd FullParameters(const std::vector<double>& free_values) const;
  /// Current values of the free parameters in `base_parameters`.
  std::vector<double> BaseFreeValues() const;

  const MechanicalNetwork& network() const { return network_; }
  const std::string& output_name() const { return output_name_; }
  int output_index() const { return output_; }

 private:
  template <typename T>
  std::vector<Complex<T>> EvaluateTemplate(const std::vector<T>& parameters,
                                           const std::vector<double>& omega_rad_s) const;

  // Last assembled second-order model per scalar type. With a robust loss every frequency point
  // is its own residual block, and Ceres evaluates all blocks at the same parameters (and, for
  // Jets, the same derivative seeds): re-assembling for each point would cost more than the
  // solve. Not thread-safe: fits run with one thread (FitFrequencyResponse sets num_threads 1).
  template <typename T>
  struct AssemblyCache {
    std::vector<T> parameters;
    SecondOrderModel<T> model;
    bool valid = false;
    std::shared_ptr<const ModalFrequencyResponse> modal;  // null: not built or not valid
    bool modal_tried = false;
  };
  template <typename T>
  AssemblyCache<T>& Assemble(const std::vector<T>& parameters) const;
  mutable AssemblyCache<double> double_cache_;
  mutable AssemblyCache<FitJet> jet_cache_;

  MechanicalNetwork network_;
  std::vector<std::string> free_parameters_;
  std::vector<Eigen::Index> free_indices_;
  Eigen::VectorXd base_;
  std::string output_name_;
  int output_ = -1;
  EvaluationMethod method_ = EvaluationMethod::kDirectSolve;
};

}  // namespace frlq
