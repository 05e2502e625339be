// Parameter override files: change named model parameters without editing the model.
//
//   # overrides.yaml
//   parameters:
//     amplifier_gain: 12.9
//     b_f: 40.0
//
// Accepted by `frlq model`, `frlq evaluate` and `frlq tune` (--parameters FILE), and written by
// `frlq identify`.
#pragma once

#include <Eigen/Dense>
#include <map>
#include <string>

#include "model/mechanical_network.h"

namespace frlq {

/// Reads an override file: name -> value (file order is irrelevant). Only the top-level key
/// `parameters` is allowed. Throws InputError naming the file, key and value on a missing file,
/// unknown key, non-numeric value or (when `network` is given) a parameter the network does not
/// have.
std::map<std::string, double> LoadParameterOverrides(const std::string& path,
                                                     const MechanicalNetwork* network = nullptr);

/// Returns `p` (default: the network's nominal parameters when p is empty) with the overrides in
/// `path` applied. Throws InputError as LoadParameterOverrides does, and when the resulting
/// parameters are not physical (MechanicalNetwork::ValidateParameters), naming the file.
Eigen::VectorXd ApplyParameterOverrides(const MechanicalNetwork& network, const std::string& path,
                                        const Eigen::VectorXd& p = Eigen::VectorXd());

/// Same for overrides already in memory; `source` names their origin in error messages.
Eigen::VectorXd ApplyParameterOverrides(const MechanicalNetwork& network,
                                        const std::map<std::string, double>& overrides,
                                        const Eigen::VectorXd& p = Eigen::VectorXd(),
                                        const std::string& source = "");

/// Changes the network's nominal values in place (so that AssembleStateSpace() and everything
/// built on the nominal parameters see the overrides). Same errors.
void ApplyParameterOverridesInPlace(MechanicalNetwork& network, const std::string& path);

/// Text of an override file for the given values (what `frlq identify` writes).
std::string FormatParameterOverrides(const std::map<std::string, double>& overrides,
                                     const std::string& header_comment = "");

}  // namespace frlq
