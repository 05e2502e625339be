#include "core/yaml_view.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "core/input_file.h"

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

// Strict loading (issue 15): duplicate keys and keys that are not plain names are errors naming
// the line; a byte-order mark and CRLF line ends are accepted and do not move line numbers.
TEST(YamlViewTest, DuplicateKeyIsAnErrorNamingBothLines) {
  try {
    YamlView::LoadString("a: 1\nb:\n  c: 2\n  d: 3\n  c: 4\n", "dup.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "dup.yaml");
    EXPECT_EQ(e.location(), "c");
    EXPECT_EQ(e.line(), 5);
    EXPECT_NE(std::string(e.what()).find("first given on line 3"), std::string::npos) << e.what();
  }
  // The same key in different mappings is fine.
  EXPECT_NO_THROW(YamlView::LoadString("a: {x: 1}\nb: {x: 2}\nc: [{x: 1}, {x: 2}]\n", "ok.yaml"));
}

TEST(YamlViewTest, DuplicateKeysAreFoundAtAnyDepthInRandomDocuments) {
  // Property over seeded random nested documents: one duplicated key anywhere is always found,
  // and the same documents without the duplicate load.
  std::uint32_t state = 12345;
  const auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return state >> 8;
  };
  for (int draw = 0; draw < 20; ++draw) {
    const int depth = 1 + static_cast<int>(next() % 5);
    std::string prefix, text;
    for (int level = 0; level < depth; ++level) {
      text += prefix + "k" + std::to_string(level) + ":\n";
      prefix += "  ";
    }
    const int keys = 2 + static_cast<int>(next() % 6);
    for (int k = 0; k < keys; ++k) text += prefix + "key" + std::to_string(k) + ": " + "1\n";
    EXPECT_NO_THROW(YamlView::LoadString(text, "r.yaml")) << text;
    const int duplicated = static_cast<int>(next() % keys);
    const std::string with_duplicate = text + prefix + "key" + std::to_string(duplicated) + ": 2\n";
    try {
      YamlView::LoadString(with_duplicate, "r.yaml");
      ADD_FAILURE() << "duplicate not found in\n" << with_duplicate;
    } catch (const InputError& e) {
      EXPECT_EQ(e.location(), "key" + std::to_string(duplicated));
      EXPECT_EQ(e.line(), depth + keys + 1);
    }
  }
}

TEST(YamlViewTest, KeysThatAreSequencesOrMappingsAreInputErrors) {
  EXPECT_THROW(YamlView::LoadString("[a, b]: 1\n", "k.yaml"), InputError);
  EXPECT_THROW(YamlView::LoadString("? {a: 1}\n: 2\n", "k.yaml"), InputError);
}

TEST(YamlViewTest, ByteOrderMarkAndCrlfAreAcceptedWithTheSameLines) {
  const std::string plain = "a: 1\nb: two\n";
  const YamlView root = YamlView::LoadString("\xEF\xBB\xBF" "a: 1\r\nb: two\r\n", "bom.yaml");
  EXPECT_DOUBLE_EQ(root.Required("a").AsDouble(), 1.0);
  EXPECT_EQ(root.Required("b").AsString(), "two");
  try {
    root.CheckKeys({"a"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "b");
    EXPECT_EQ(e.line(), 2);
  }
  EXPECT_EQ(YamlView::LoadString(plain, "p.yaml").Required("b").line(), 2);
}

TEST(YamlViewTest, OversizedTextAndExponentialAliasesAreRefused) {
  EXPECT_THROW(YamlView::LoadString(std::string(kMaxConfigFileBytes + 1, '#'), "big.yaml"),
               InputError);
  std::string laughs = "a: &a [x, x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'i'; ++c) {
    const char p = static_cast<char>(c - 1);
    laughs += std::string(1, c) + ": &" + c + " [";
    for (int k = 0; k < 10; ++k) laughs += std::string(k ? ", " : "") + "*" + p;
    laughs += "]\n";
  }
  EXPECT_THROW(YamlView::LoadString(laughs, "laughs.yaml"), InputError);
}

}  // namespace
}  // namespace frlq
