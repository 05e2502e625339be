// A MechanicalNetwork's frequency response as a FrequencyResponseModel of chosen parameters.
//
// The response of one named output to the network's command u, as a function of a subset of the
// network's named parameters (the "free" ones, e.g. amplifier_gain, b_m, b_f, K_belt); the others
// stay at the values of `base_parameters` (default: the network's nominal values). Evaluation
// assembles the second-order form with MechanicalNetwork::AssembleSecondOrder<T> (T = double and
// T = FitJet, so the parameter derivatives of M, C, K, b and the motor data come from Jets;
// cached per parameter set), then solves the n x n complex dynamic stiffness per frequency
// (EvaluationMethod):
//   kDirectSolve (default): LU with partial pivoting in doubles, 8 frequencies per vector
//     instruction (lanes); the Jet derivatives from the same factors by the adjoint equation
//     dy = mu'(df - dZ q) + dl'q, Z' mu = l: exact, no truncation. 300 points of the shipped
//     13-state belt-drive model: 28 us in doubles, 47 us with 8 Jet directions
//     (benchmarks/identify_benchmark, BM_Evaluate*), against 85 / 135 us for kJetElimination.
//   kJetElimination: the same elimination carried out in Jets; the reference the unit test
//     (tests/identify/network_frequency_model_test.cc) compares kDirectSolve with.
//   kModal (opt-in, not recommended): one eigendecomposition per parameter set
//     (ModalFrequencyResponse), falling back to kDirectSolve per frequency where its error
//     estimate says the partial fractions cancel; its agreement test does not pass above the
//     belt mode, and it is slower for <= 300 points (110 / 330 us).
// Accuracy: both eliminations are backward stable; where Z is nearly singular (the belt's
// singular K plus a tiny w^2 M at the lowest frequencies of a stiff drive, condition ~1e7) both
// are ~1e-9 relative from the closed form, elsewhere ~1e-11.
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

namespace internal {
struct NetworkValueParts;  // the assembled model's value parts (network_frequency_model.cc)
}  // namespace internal

enum class EvaluationMethod {
  kModal,  ///< one eigendecomposition per parameter set (falls back to kDirectSolve)
  /// Complex Gaussian elimination (partial pivoting) of the dynamic stiffness per frequency in
  /// doubles; Jet derivatives from the same LU factors by the adjoint equation. The default.
  kDirectSolve,
  /// The same elimination carried out in Jets (derivatives by differentiating every operation):
  /// about 3x slower with 8 directions; the reference the unit tests compare kDirectSolve with.
  kJetElimination,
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
    std::shared_ptr<const internal::NetworkValueParts> parts;  // kDirectSolve; null: not built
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
