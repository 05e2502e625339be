// Step metrics of a uniformly sampled response in one batch pass: the inner loop of every design
// evaluation (1501 samples per evaluation), where feeding StepMetricsAccumulator one sample at a
// time (a dozen data-dependent branches per sample) cost about a sixth of an evaluation.
//
//   UniformStepMetrics m = ComputeUniformStepMetrics(y, u, T, target, options, envelope_from_s);
//
// Contract: y and u have the same length N >= 2; sample k is at t_k = static_cast<double>(k) * T
// (T > 0, finite); target finite and != 0; options valid (StepMetricsOptions::IsValid). The
// caller guarantees these (as for StepMetricsAccumulator; this runs on the success path and
// builds no strings); a violation throws ContractError.
//
// Result: `metrics` is what StepMetricsAccumulator(target, options) gives after
// Add(t_k, y[k], u[k]) for k = 0..N-1: bit for bit, except the interpolated times (settling,
// rise), which use the same formula on the same operands but agree only to rounding, since the
// compiler may fuse their multiply-add (FMA) differently in different translation units
// (tests/linear/uniform_step_metrics_test.cc checks both on seeded random responses, including
// non-finite samples, for which the accumulator itself is used). `envelope` = max |y_k - target| over the samples with t_k > envelope_from_s (0 when
// there are none).
//
// Why it is the same: every metric is a reduction whose value does not depend on the order of
// the samples (max, min, first or last index meeting a test), so the reductions run vectorized
// (Eigen) or as short scans from the end that decides them (the last sample outside a band is
// found scanning back from the last sample; the first crossing of a rise level scanning
// forward), and the interpolations use the same formulas on the same operands.
#pragma once

#include <Eigen/Dense>

#include "linear/step_metrics.h"

namespace frlq {

struct UniformStepMetrics {
  StepMetrics metrics;
  /// max |y_k - target| over t_k > envelope_from_s, output units; 0 when no sample qualifies.
  double envelope = 0.0;
};

UniformStepMetrics ComputeUniformStepMetrics(const Eigen::Ref<const Eigen::VectorXd>& y,
                                             const Eigen::Ref<const Eigen::VectorXd>& u,
                                             double sample_time_s, double target,
                                             const StepMetricsOptions& options,
                                             double envelope_from_s);

}  // namespace frlq
