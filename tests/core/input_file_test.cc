#include "core/input_file.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/checked_conversion.h"
#include "core/input_error.h"

namespace frlq {
namespace {
namespace fs = std::filesystem;

class InputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("frlq_input_file_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& content) {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << content;
    return path;
  }
  static std::string Message(const fs::path& path, InputFileKind kind) {
    try {
      ReadInputFile(path, kind);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(InputFileTest, ReadsTextAndRemovesAByteOrderMarkOnly) {
  EXPECT_EQ(ReadInputFile(Write("a.yaml", "a: 1\r\n"), InputFileKind::kConfig), "a: 1\r\n");
  EXPECT_EQ(ReadInputFile(Write("b.csv", "\xEF\xBB\xBFx,y\n1,2\n"), InputFileKind::kCsv),
            "x,y\n1,2\n");
  EXPECT_EQ(ReadInputFile(Write("e.yaml", ""), InputFileKind::kConfig), "");
}

TEST_F(InputFileTest, DirectoryMissingBinaryAndOversizedFilesAreNamedErrors) {
  const fs::path folder = dir_ / "folder.yaml";
  fs::create_directories(folder);
  EXPECT_NE(Message(folder, InputFileKind::kConfig).find("directory"), std::string::npos);
  EXPECT_NE(Message(folder, InputFileKind::kConfig).find(folder.string()), std::string::npos);
  EXPECT_NE(Message(dir_ / "none.yaml", InputFileKind::kConfig).find("no such file"),
            std::string::npos);
  EXPECT_NE(Message(Write("bin.csv", std::string("a\0b", 3)), InputFileKind::kCsv).find("NUL"),
            std::string::npos);
  // Exactly at the limit is accepted, one byte more is not.
  const fs::path at_limit = Write("limit.yaml", std::string(kMaxConfigFileBytes, '#'));
  EXPECT_EQ(ReadInputFile(at_limit, InputFileKind::kConfig).size(), kMaxConfigFileBytes);
  const fs::path over = Write("over.yaml", std::string(kMaxConfigFileBytes + 1, '#'));
  EXPECT_NE(Message(over, InputFileKind::kConfig).find("at most 1 MiB"), std::string::npos);
  // The CSV limit is larger than the config limit.
  EXPECT_EQ(ReadInputFile(over, InputFileKind::kCsv).size(), kMaxConfigFileBytes + 1);
}

TEST(QuoteExcerptTest, LongValuesAreCutAndControlBytesShown) {
  const std::string cut = QuoteExcerpt(std::string(1000, 'x'));
  EXPECT_EQ(cut, std::string(kMaxQuotedCharacters, 'x') + "\u2026");
  EXPECT_EQ(QuoteExcerpt("\xEF\xBB\xBF" "freq\r"), "<BOM>freq\\r");
  // Multi-byte characters are counted, not cut in half.
  std::string greek;
  for (int k = 0; k < 100; ++k) greek += "\u03b1";
  EXPECT_EQ(QuoteExcerpt(greek, 3), "\u03b1\u03b1\u03b1\u2026");
  const InputError error("f.yaml", "k", std::string(100000, 'v'), "short");
  EXPECT_LT(std::string(error.what()).size(), 200u);
}

TEST(IntegerInRangeTest, RefusesWhatACastCannotHold) {
  EXPECT_EQ(IntegerInRange(1500.0, 0, 10), std::nullopt);
  EXPECT_EQ(IntegerInRange(7.0, 0, 10), 7);
  EXPECT_EQ(IntegerInRange(7.5, 0, 10), std::nullopt);
  EXPECT_EQ(IntegerInRange(1e308, 0, INT64_MAX), std::nullopt);
  EXPECT_EQ(IntegerInRange(-1e308, INT64_MIN, 0), std::nullopt);
  EXPECT_EQ(IntegerInRange(std::nan(""), 0, 10), std::nullopt);
  EXPECT_EQ(IntegerInRange(INFINITY, 0, INT64_MAX), std::nullopt);
  EXPECT_EQ(IntegerInRange(9.2233720368547758e18, 0, INT64_MAX), std::nullopt);  // 2^63
  EXPECT_EQ(IntegerInRange(-5.0, -10, 10), -5);
  // Property: every integral double in a random range converts exactly.
  std::uint64_t state = 99;
  for (int draw = 0; draw < 20; ++draw) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const auto value = static_cast<std::int64_t>(state >> 12) - (std::int64_t{1} << 51);
    EXPECT_EQ(IntegerInRange(static_cast<double>(value), INT64_MIN, INT64_MAX), value);
  }
}

}  // namespace
}  // namespace frlq
