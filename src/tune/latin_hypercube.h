// A seeded Latin-hypercube sample of the unit cube [0, 1)^d: the space-filling sample that
// `frlq tune --verify N` scans the design space with (tune/global_verification.h).
//
// Each coordinate axis is cut into N equal strata and every stratum holds exactly one of the N
// points (so each one-dimensional projection is evenly covered, whatever d), the strata of the
// axes are paired by independent random permutations, and each point lies at a uniformly random
// position inside its cell. Reproducible across platforms and standard libraries: the generator
// is std::mt19937_64 (its output sequence is fixed by the standard), and the permutations and
// uniform numbers are derived from its raw output here, not by the library's distributions
// (whose algorithms are implementation defined).
#pragma once

#include <Eigen/Dense>
#include <cstdint>

namespace frlq {

/// d x N matrix: column k is point k in [0, 1)^d; for every row, floor(N * value) over the N
/// columns is a permutation of 0..N-1. Same (dimension, count, seed) -> identical matrix.
/// Throws ContractError for dimension < 1 or count outside [1, 2^20].
Eigen::MatrixXd LatinHypercubeSample(int dimension, int count, std::uint64_t seed);

}  // namespace frlq
