// Acceptance tolerances of the Riccati solvers, shared by the full solver (riccati.cc) and the
// small-CARE fast path (small_riccati.cc): the fast path must never accept what the full solver
// refuses, so both read these from one place. An implementation detail of frlq::control.
#pragma once

namespace frlq::riccati_tolerances {

// Q and R must be symmetric up to rounding of whatever produced them (e.g. C'C, products of
// weights): asymmetry above 1e-10 relative is a modelling error, not rounding.
inline constexpr double kSymmetryTolerance = 1e-10;
// Q_r = Q - N R^-1 N' is often exactly singular by construction (the FRLQ weight makes it rank
// deficient), so rounding leaves eigenvalues of order eps·||Q||; 1e-10 relative leaves a margin
// of about 1e5 over that and still catches a genuinely indefinite Q_r. The same relative
// tolerance judges X >= 0.
inline constexpr double kPsdTolerance = 1e-10;
// See RiccatiSolution::gain_error_estimate: the floor of the gain scale relative to
// ||(R [+ B'XB])^-1 B'|| ||X||.
inline constexpr double kGainScaleFloor = 1e-3;
// A Hamiltonian eigenvalue whose real part is below this multiple of eps·||H~||_1 cannot be
// told from the imaginary axis by a backward-stable eigensolver, whatever the relative tolerance.
inline constexpr double kAxisRoundoffFactor = 100.0;

}  // namespace frlq::riccati_tolerances
