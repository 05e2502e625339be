// The parameter uncertainty an identification run left (fit.json, schema
// frlq.identification_result v1, written by `frlq identify`), as a distribution to draw truth
// models from.
//
// The fit works in theta-space (theta = ln p for `scale: log`, theta = p for `scale: linear`;
// src/identify/frequency_fit.h) and reports, per fitted parameter, theta_sd and the correlation
// matrix of the identifiable ones. The distribution is the fit's linearized posterior
//   theta ~ N(theta_hat, Sigma),  Sigma_ij = theta_sd_i theta_sd_j corr_ij,
// over the parameters with a finite theta_sd (the identifiable ones). A parameter the data did
// not determine has no finite sd: it is not drawn (it keeps the value of the tuning run's
// parameter set) and is listed in unsampled_names() so that results can say so.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace frlq {

struct IdentifiedParameter {
  std::string name;
  double value = 0.0;       ///< fitted value, in the parameter's unit
  bool log_scale = true;    ///< theta = ln p (else theta = p)
  double theta_sd = 0.0;    ///< standard deviation in theta; NaN when not identifiable
  bool sampled = false;     ///< finite theta_sd: drawn from the covariance
};

struct IdentifiedUncertainty {
  std::string file;  ///< the fit.json it came from
  std::vector<IdentifiedParameter> parameters;  ///< every fitted parameter, in the fit's order
  /// Indices (into parameters) of the sampled ones, and their theta covariance and a factor L
  /// with L L' = covariance (symmetric square root: valid for a semi-definite covariance).
  std::vector<int> sampled;
  Eigen::MatrixXd theta_covariance;
  Eigen::MatrixXd theta_factor;

  /// Names of the fitted parameters that are not drawn (not identifiable).
  std::vector<std::string> unsampled_names() const;
  /// `count` draws (name -> value of every sampled parameter), from std::mt19937_64(seed): the
  /// same seed gives the same draws. count >= 0.
  std::vector<std::map<std::string, double>> Draw(int count, std::uint64_t seed) const;
};

/// Reads fit.json. Throws InputError (naming the file and the key) when it is not an
/// identification result of schema version 1, a parameter lacks name/value/scale, a theta_sd is
/// negative, the correlation matrix has the wrong shape or entries outside [-1, 1], the
/// covariance is not positive semi-definite, or no parameter is identifiable. `referrer` and
/// `key` name the config entry that pointed at the file (for messages).
IdentifiedUncertainty LoadIdentifiedUncertainty(const std::string& path,
                                                const std::string& referrer,
                                                const std::string& key);

}  // namespace frlq
