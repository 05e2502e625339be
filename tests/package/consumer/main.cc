// Uses one installed frlq component; exits 0 when its answer is right.
#include <cmath>
#include <cstdio>

#if defined(FRLQ_CONSUMER_CONTROL) || defined(FRLQ_CONSUMER_ALL)
#include "frlq/control/riccati.h"  // the prefixed spelling
#endif
#if defined(FRLQ_CONSUMER_IDENTIFY) || defined(FRLQ_CONSUMER_ALL)
#include "identify/frequency_data.h"  // the spelling the sources use
#endif
#if defined(FRLQ_CONSUMER_TUNE) || defined(FRLQ_CONSUMER_ALL)
#include "frlq/tune/design_space.h"
#endif
#if defined(FRLQ_CONSUMER_BATCH) || defined(FRLQ_CONSUMER_ALL)
#include "frlq/batch/batch_spec.h"
#endif
#if defined(FRLQ_CONSUMER_LINEAR)
#include "frlq/linear/state_space.h"
#endif

int main() {
  int failures = 0;
#if defined(FRLQ_CONSUMER_CONTROL) || defined(FRLQ_CONSUMER_ALL)
  {
    // Scalar CARE: x' = u, q = 4, r = 1 -> X = 2, K = 2 (analytic).
    Eigen::MatrixXd A(1, 1), B(1, 1), Q(1, 1), R(1, 1);
    A << 0.0;
    B << 1.0;
    Q << 4.0;
    R << 1.0;
    const frlq::RiccatiSolution s = frlq::SolveContinuousRiccati(A, B, Q, R);
    if (std::abs(s.K(0, 0) - 2.0) > 1e-12) ++failures;
    std::printf("control: K = %.15g (expected 2)\n", s.K(0, 0));
  }
#endif
#if defined(FRLQ_CONSUMER_IDENTIFY) || defined(FRLQ_CONSUMER_ALL)
  {
    const frlq::FrequencyData data =
        frlq::ParseFrequencyData("frequency_hz,magnitude_db,phase_deg\n1,0,-90\n2,-6,-95\n",
                                 "consumer.csv");
    if (data.size() != 2) ++failures;
    std::printf("identify: %zu points\n", data.size());
  }
#endif
#if defined(FRLQ_CONSUMER_TUNE) || defined(FRLQ_CONSUMER_ALL)
  std::printf("tune: %s\n", frlq::ToString(frlq::ControllerKind::kFrlq));
#endif
#if defined(FRLQ_CONSUMER_BATCH) || defined(FRLQ_CONSUMER_ALL)
  std::printf("batch: %s\n", frlq::batch::JobKindName(frlq::batch::JobKind::kTune).c_str());
#endif
#if defined(FRLQ_CONSUMER_LINEAR)
  {
    Eigen::MatrixXd A(1, 1), B(1, 1), C(1, 1), D(1, 1);
    A << -1.0;
    B << 1.0;
    C << 1.0;
    D << 0.0;
    if (!frlq::IsStable(frlq::MakeStateSpace(A, B, C, D))) ++failures;
    std::printf("linear: stable first-order system recognised\n");
  }
#endif
  return failures == 0 ? 0 : 1;
}
