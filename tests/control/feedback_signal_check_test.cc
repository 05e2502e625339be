#include "control/feedback_signal_check.h"

#include <gtest/gtest.h>

namespace frlq {
namespace {

StateSpace PlantWithOutputs(std::vector<std::string> names) {
  StateSpace plant;
  const Eigen::Index n = static_cast<Eigen::Index>(names.size());
  plant.A = -Eigen::MatrixXd::Identity(1, 1);
  plant.B = Eigen::MatrixXd::Ones(1, 1);
  plant.C = Eigen::MatrixXd::Ones(n, 1);
  plant.D = Eigen::MatrixXd::Zero(n, 1);
  plant.output_names = std::move(names);
  return plant;
}

TEST(FindUnknownFeedbackSignalTest, NamesTheFirstUnknownSignalAndTheKnownOutputs) {
  const StateSpace plant = PlantWithOutputs({"x_m", "v_m_s"});
  FeedbackSignals signals;
  signals.position_output = "x_m";
  signals.velocity_output = "v_m_s";
  EXPECT_FALSE(FindUnknownFeedbackSignal(signals, plant).has_value());

  signals.performance_output = "tip_m";
  const auto unknown = FindUnknownFeedbackSignal(signals, plant);
  ASSERT_TRUE(unknown.has_value());
  EXPECT_EQ(unknown->key, "performance_output");
  EXPECT_EQ(unknown->name, "tip_m");
  EXPECT_EQ(unknown->known_names, "x_m, v_m_s");

  // Position is checked first; empty names (the default output index) are never reported.
  signals.position_output = "nope";
  signals.velocity_output.clear();
  EXPECT_EQ(FindUnknownFeedbackSignal(signals, plant)->key, "position_output");
}

}  // namespace
}  // namespace frlq
