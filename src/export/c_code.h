// C99 source for a sampled controller (export/controller_realization.h), for a servo card.
//
// The generated pair <name>.h / <name>.c has no dynamic memory and no global state: the state
// lives in a struct the caller owns; <name>_init sets the default command limit and anti-windup
// choice and zeroes the state, <name>_reset zeroes the state only, <name>_step takes the
// controller's inputs (reference, position, velocity in the controller's units) and returns the
// limited command. Floating point in double or float; a fixed-point variant (integer signals
// with stated binary points, W-bit coefficients, 64-bit accumulators, symmetric rounding,
// saturating 32-bit states) comes from QuantizeController + GenerateFixedPointCCode.
// The header documents the realisation, the command limit and the anti-windup law.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

#include "control/anti_windup.h"
#include "export/controller_realization.h"

namespace frlq {

enum class CScalar { kDouble, kFloat };

struct CCodeOptions {
  /// C identifier prefix of every generated name, and the file stem. [a-z_][a-z0-9_]*.
  std::string name = "frlq_controller";
  CScalar scalar = CScalar::kDouble;
  /// Default |u| limit in command units (the spec's command limit); > 0, +inf = none.
  double command_limit = std::numeric_limits<double>::infinity();
  AntiWindup anti_windup = AntiWindup::kNone;
  /// Free text copied into the header comment (source result folder, design, version).
  std::string provenance;
  bool IsValid(std::string* error) const;
};

struct GeneratedFile {
  std::string name;      ///< file name, e.g. "frlq_controller.h"
  std::string contents;
};

/// Header and source; throws ContractError on invalid options, a realisation with
/// kBackCalculation but no back-calculation gain, or a controller that is not discrete.
std::vector<GeneratedFile> GenerateCCode(const ControllerRealization& realization,
                                         const CCodeOptions& options);

struct FixedPointOptions {
  /// Word length of every coefficient, bits (sign included). [8, 24]: products with the 32-bit
  /// signals then fit a 64-bit accumulator with 8 bits to spare. Default 16 (a 16-bit DSP).
  int coefficient_bits = 16;
  /// Binary point of the reference and position inputs: LSB = 2^-bits m. Default 24 (60 nm,
  /// range ±128 m).
  int position_fraction_bits = 24;
  /// Binary point of the velocity input: LSB = 2^-bits m/s. Default 20 (1 µm/s, ±2048 m/s).
  int velocity_fraction_bits = 20;
  /// Range of the unclipped command, command units; the command's binary point is chosen so
  /// that this fits in 31 bits. > 0, finite. Default 64 (a 10 V limit with 6x headroom).
  double command_range = 64.0;
  /// Range of each state |xc_i| (same length as the states, each > 0, finite): its binary point
  /// puts the range at 2^30 (one bit of headroom). The exporter takes 8x the peak of a linear
  /// step on the truth model.
  Eigen::VectorXd state_ranges;
  bool IsValid(Eigen::Index num_states, std::string* error) const;
};

/// Integer coefficients and binary points of the fixed-point controller. Each row of each
/// matrix has its own coefficient binary point (row maximum at full word length).
struct FixedPointController {
  FixedPointOptions options;
  std::vector<int> state_fraction_bits, input_fraction_bits;
  int command_fraction_bits = 0;
  /// Integer coefficients (fit in options.coefficient_bits, sign included).
  Eigen::Matrix<long long, Eigen::Dynamic, Eigen::Dynamic> A, B, C, D, L;
  /// Per-row shifts (coefficient binary points) of A, B, L (one per state), C and D (one).
  std::vector<int> a_shift, b_shift, l_shift;
  int c_shift = 0, d_shift = 0;
  /// The quantized coefficients as a controller in the original units (double arithmetic):
  /// what the coefficient quantization alone does (signal rounding not included).
  StateSpace quantized;
  Eigen::VectorXd quantized_back_calculation_gain;
};

/// Throws ContractError on invalid options.
FixedPointController QuantizeController(const ControllerRealization& realization,
                                        const FixedPointOptions& options);

/// Header and source of the fixed-point variant (int32 signals, see FixedPointOptions);
/// options.scalar is ignored.
std::vector<GeneratedFile> GenerateFixedPointCCode(const ControllerRealization& realization,
                                                   const FixedPointController& fixed,
                                                   const CCodeOptions& options);

}  // namespace frlq
