// Fuzz target: a logged time series (frf::ParseTimeLog), the log CSV `frlq frf` reads, with the
// columns the shipped FRF config asks for. A log that loads must hold finite numbers, equally
// long columns.
#include <cmath>

#include "frf/time_log.h"
#include "fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string label = "fuzz/log.csv";
  static const std::vector<std::string> columns = {"time_s", "excitation", "command",
                                                   "motor_position_m"};
  frlq::fuzz::ExpectLoadOrInputError(label, [&] {
    const frlq::frf::TimeLog log = frlq::frf::ParseTimeLog(
        frlq::fuzz::AsText(data, size), label, columns, "fuzz/frf_config.yaml", "columns");
    for (const auto& [name, values] : log.columns) {
      if (values.size() != log.samples()) frlq::fuzz::Finding("column " + name + " differs in length");
      if (!values.allFinite()) frlq::fuzz::Finding("column " + name + " holds a non-finite value");
    }
  });
  return 0;
}
