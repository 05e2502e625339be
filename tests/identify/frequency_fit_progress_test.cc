// FrequencyFitOptions::progress (issue 13 item 6): the callback sees the fit's stages and Ceres
// iterations, does not change the fit, and an exception it throws leaves FitFrequencyResponse
// (it never crosses Ceres).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "identify/analytic_models.h"
#include "identify/frequency_fit.h"
#include "testing/synthetic_frequency_data.h"

namespace frlq {
namespace {

constexpr int kDraws = 20;

struct Draw {
  FrequencyData data;
  std::vector<FitParameter> specs;
  FrequencyFitOptions options;
};

// A random integrator-with-pole case: truth, start, noise, starts and global search drawn.
Draw MakeDraw(std::uint64_t seed) {
  std::mt19937_64 generator(seed);
  std::uniform_real_distribution<double> log_factor(-1.0, 1.0);
  const double gain = 9.0 * std::exp(log_factor(generator));
  const double pole = 25.0 * std::exp(log_factor(generator));
  const TemplatedFrequencyResponseModel<IntegratorWithPoleModel> model{{}};
  Draw draw;
  draw.data = testing::MakeSyntheticData(model, {gain, pole}, testing::LogSpacedOmega(0.1, 6, 40),
                                         0.02 * std::exp(log_factor(generator)), 0, seed + 1);
  draw.specs = {{"K", gain * std::exp(0.5 * log_factor(generator)), 1e-3, 1e3, ParameterScale::kLog},
                {"a", pole * std::exp(0.5 * log_factor(generator)), 1e-2, 1e4, ParameterScale::kLog}};
  draw.options.num_starts = 1 + static_cast<int>(seed % 3);
  draw.options.seed = seed;
  draw.options.global_search = seed % 2 ? GlobalSearch::kCoordinateScan : GlobalSearch::kNone;
  return draw;
}

TEST(FrequencyFitProgressTest, ReportsStagesAndIterationsWithoutChangingTheFit) {
  const TemplatedFrequencyResponseModel<IntegratorWithPoleModel> model{{}};
  for (std::uint64_t seed = 1; seed <= kDraws; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Draw draw = MakeDraw(seed);
    const FrequencyFitResult plain = FitFrequencyResponse(model, draw.data, draw.specs, draw.options);

    std::vector<FitProgress> reports;
    draw.options.progress = [&reports](const FitProgress& p) { reports.push_back(p); };
    const FrequencyFitResult watched =
        FitFrequencyResponse(model, draw.data, draw.specs, draw.options);

    // The same fit, bit for bit.
    ASSERT_EQ(plain.parameters.size(), watched.parameters.size());
    for (std::size_t i = 0; i < plain.parameters.size(); ++i) {
      EXPECT_EQ(plain.parameters[i].value, watched.parameters[i].value);
      EXPECT_EQ(plain.parameters[i].theta_sd, watched.parameters[i].theta_sd);
    }
    EXPECT_EQ(plain.summary.final_cost, watched.summary.final_cost);
    EXPECT_EQ(plain.summary.num_iterations, watched.summary.num_iterations);
    EXPECT_EQ(plain.status, watched.status);

    // Every start is announced in order, then the identifiability stage; counts never go back.
    ASSERT_FALSE(reports.empty());
    int next_start = 0;
    bool analysis_seen = false;
    for (std::size_t k = 0; k < reports.size(); ++k) {
      const FitProgress& p = reports[k];
      EXPECT_EQ(p.num_starts, draw.options.num_starts);
      if (k > 0) {
        EXPECT_GE(p.iterations, reports[k - 1].iterations);
        EXPECT_GE(p.elapsed_s, reports[k - 1].elapsed_s);
        EXPECT_LE(p.best_cost, reports[k - 1].best_cost);
      }
      if (p.stage == FitProgress::Stage::kSearch) {
        EXPECT_FALSE(analysis_seen) << "a search report after the analysis began";
        if (p.start == next_start) ++next_start;
        EXPECT_LT(p.start, next_start);
      } else {
        analysis_seen = true;
      }
      EXPECT_FALSE(FormatFitProgress(p).empty());
    }
    EXPECT_EQ(next_start, draw.options.num_starts);
    EXPECT_TRUE(analysis_seen);
    // At least the best start's iterations were counted.
    EXPECT_GE(reports.back().iterations, watched.summary.num_iterations);
    EXPECT_TRUE(std::isfinite(reports.back().best_cost));
  }
}

TEST(FrequencyFitProgressTest, AnExceptionOfTheCallbackLeavesTheFit) {
  const TemplatedFrequencyResponseModel<IntegratorWithPoleModel> model{{}};
  // Thrown at the first report (a stage change, outside Ceres) and later (inside a Ceres
  // iteration callback): either way it comes out of FitFrequencyResponse unchanged.
  for (int throw_at : {1, 3, 6}) {
    SCOPED_TRACE("throw at report " + std::to_string(throw_at));
    Draw draw = MakeDraw(4);
    int calls = 0;
    draw.options.progress = [&calls, throw_at](const FitProgress&) {
      if (++calls == throw_at) throw std::runtime_error("stop the fit");
    };
    try {
      (void)FitFrequencyResponse(model, draw.data, draw.specs, draw.options);
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "stop the fit");
    }
    EXPECT_EQ(calls, throw_at) << "reports after the exception";
  }
}

}  // namespace
}  // namespace frlq
