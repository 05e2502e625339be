#include "tune/optimizer.h"

#include "core/input_error.h"
#include "tune/ipopt_optimizer.h"
#include "tune/nlopt_optimizer.h"

namespace frlq {

std::unique_ptr<Optimizer> MakeOptimizer(const std::string& backend,
                                         const OptimizerOptions& options,
                                         const NLoptOptions& nlopt_options,
                                         const IpoptOptions& ipopt_options) {
  if (backend == "nlopt") return std::make_unique<NLoptOptimizer>(options, nlopt_options);
  if (backend == "ipopt") return std::make_unique<IpoptOptimizer>(options, ipopt_options);
  throw InputError("", "optimizer.backend", backend, "one of: nlopt, ipopt");
}

}  // namespace frlq
