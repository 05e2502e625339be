#include "core/yaml_view.h"

#include <gtest/gtest.h>

namespace frlq {
namespace {

const char* kText = R"(spec:
  travel_m: 0.5588
  overshoot_fraction: -0.05
  name: iibm
  count: 3.5
list: [1, 2, 3]
)";

TEST(YamlViewTest, ReadsValidatedValues) {
  const YamlView root = YamlView::LoadString(kText, "spec.yaml");
  EXPECT_DOUBLE_EQ(root.Required("spec").Required("travel_m").AsPositiveDouble(), 0.5588);
  EXPECT_EQ(root.Required("list").AsDoubleVector().size(), 3u);
  EXPECT_DOUBLE_EQ(root.Required("spec").GetDouble("absent", 7.0), 7.0);
}

TEST(YamlViewTest, NegativeWherePositiveExpectedNamesKeyValueAndLine) {
  const YamlView root = YamlView::LoadString(kText, "spec.yaml");
  try {
    root.Required("spec").Required("overshoot_fraction").AsPositiveDouble();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "spec.yaml");
    EXPECT_EQ(e.location(), "spec.overshoot_fraction");
    EXPECT_EQ(e.value(), "-0.05");
    EXPECT_EQ(e.line(), 3);
  }
}

TEST(YamlViewTest, NonIntegerAndNonNumberAreErrors) {
  const YamlView spec = YamlView::LoadString(kText, "spec.yaml").Required("spec");
  EXPECT_THROW(spec.Required("count").AsInt(), InputError);
  EXPECT_THROW(spec.Required("name").AsDouble(), InputError);
  EXPECT_THROW(spec.Required("missing"), InputError);
}

TEST(YamlViewTest, UnknownKeyIsAnError) {
  const YamlView spec = YamlView::LoadString(kText, "spec.yaml").Required("spec");
  EXPECT_NO_THROW(spec.CheckKeys({"travel_m", "overshoot_fraction", "name", "count"}));
  try {
    spec.CheckKeys({"travel_m", "overshoot_fraction", "count"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "spec.name");
    EXPECT_EQ(e.line(), 4);
  }
}

TEST(YamlViewTest, BadYamlAndMissingFileAreInputErrors) {
  EXPECT_THROW(YamlView::LoadString("a: [1, 2", "bad.yaml"), InputError);
  EXPECT_THROW(YamlView::LoadFile("/nonexistent/frlq.yaml"), InputError);
}

}  // namespace
}  // namespace frlq
