#include "identify/frequency_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/input_error.h"

namespace frlq {
namespace {

// Round-trip tolerance for numbers printed with 12 significant digits in the test texts.
constexpr double kParseTolerance = 1e-9;
constexpr double kPi = std::numbers::pi;

// Expects ParseFrequencyData to throw an InputError whose line is `line` and whose message
// contains `fragment`.
void ExpectInputError(const std::string& text, int line, const std::string& fragment,
                      const FrequencyDataFormat& format = {}) {
  try {
    ParseFrequencyData(text, "data.csv", format);
    ADD_FAILURE() << "no InputError for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "data.csv");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
        << "message '" << e.what() << "' lacks '" << fragment << "'";
  }
}

TEST(FrequencyDataTest, ReadsHertzDecibelDegrees) {
  const FrequencyData data = ParseFrequencyData(
      "# comment line\nfrequency_hz,magnitude_db,phase_deg\n1,20,-90\n2,0,-180\n", "a.csv");
  ASSERT_EQ(data.size(), 2u);
  EXPECT_NEAR(data.omega_rad_s[0], 2 * kPi, kParseTolerance);
  EXPECT_NEAR(data.omega_rad_s[1], 4 * kPi, kParseTolerance);
  // 20 dB at -90 degrees is -10j.
  EXPECT_NEAR(data.response[0].real(), 0.0, kParseTolerance);
  EXPECT_NEAR(data.response[0].imag(), -10.0, kParseTolerance);
  EXPECT_NEAR(data.response[1].real(), -1.0, kParseTolerance);
  EXPECT_EQ(data.weights, (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(data.source_file, "a.csv");
}

FrequencyDataFormat OnePointFormat() {
  FrequencyDataFormat format;
  format.minimum_points = 1;
  return format;
}

TEST(FrequencyDataTest, ReadsRadiansPerSecondAbsoluteRadians) {
  const FrequencyData data = ParseFrequencyData(
      "omega_rad_s,magnitude,phase_rad,weight\n3,2,0.5,4\n", "b.csv", OnePointFormat());
  EXPECT_NEAR(data.omega_rad_s[0], 3.0, kParseTolerance);
  EXPECT_NEAR(std::abs(data.response[0]), 2.0, kParseTolerance);
  EXPECT_NEAR(std::arg(data.response[0]), 0.5, kParseTolerance);
  EXPECT_EQ(data.weights[0], 4.0);
}

TEST(FrequencyDataTest, BothFormsPresentNeedTheConfigToSayWhich) {
  // The dB column is deliberately inconsistent with real/imag: which one is meant must be said.
  const std::string text =
      "frequency_hz,omega_rad_s,magnitude_db,phase_deg,real,imag\n1,6.283185307,20,0,3,4\n2,"
      "12.56637061,20,0,1,1\n";
  ExpectInputError(text, 1, "both real/imag and magnitude/phase");
  FrequencyDataFormat complex;
  complex.response_form = ResponseForm::kComplex;
  const FrequencyData data = ParseFrequencyData(text, "c.csv", complex);
  EXPECT_NEAR(data.response[0].real(), 3.0, kParseTolerance);
  EXPECT_NEAR(data.response[0].imag(), 4.0, kParseTolerance);
  FrequencyDataFormat polar;
  polar.response_form = ResponseForm::kMagnitudePhase;
  const FrequencyData forced = ParseFrequencyData(text, "c.csv", polar);
  EXPECT_NEAR(forced.response[0].real(), 10.0, kParseTolerance);
  // Declaring the columns of one form is saying which.
  FrequencyDataFormat declared;
  declared.magnitude_column = "magnitude_db";
  declared.phase_column = "phase_deg";
  EXPECT_NEAR(ParseFrequencyData(text, "c.csv", declared).response[0].real(), 10.0,
              kParseTolerance);
}

TEST(FrequencyDataTest, CommonColumnNamesAreRecognised) {
  // What analyzers and scripts write: each header pair must parse to the same two points
  // (1 Hz: 20 dB, -90 deg; 2 Hz: 0 dB, -180 deg).
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"freq_hz,mag_db,phase_deg", "1,20,-90\n2,0,-180\n"},
      {"f_hz,gain_db,phase_deg", "1,20,-90\n2,0,-180\n"},
      {"frequency_hz,magnitude_db,phase_rad", "1,20,-1.5707963268\n2,0,-3.1415926536\n"},
      {"omega_rad_s,mag_db,phase_deg", "6.2831853072,20,-90\n12.566370614,0,-180\n"},
      {"frequency_hz,re,im", "1,0,-10\n2,-1,0\n"},
      {"hz,mag,phase_degrees", "1,10,-90\n2,1,-180\n"},
  };
  for (const auto& [header, rows] : cases) {
    const FrequencyData data = ParseFrequencyData(header + "\n" + rows, "names.csv");
    ASSERT_EQ(data.size(), 2u) << header;
    EXPECT_NEAR(data.omega_rad_s[0], 2.0 * std::numbers::pi, 1e-8) << header;
    EXPECT_NEAR(std::abs(data.response[0]), 10.0, 1e-8) << header;
    EXPECT_NEAR(data.phase_unwrapped_rad[0], -std::numbers::pi / 2, 1e-8) << header;
    EXPECT_NEAR(std::abs(data.response[1]), 1.0, 1e-8) << header;
  }
}

TEST(FrequencyDataTest, PhaseOutsideTheDeclaredUnitIsAnError) {
  std::string degrees = "frequency_hz,magnitude_db,phase_deg\n";
  std::string radians = "frequency_hz,magnitude_db,phase_rad\n";
  for (int k = 1; k <= 12; ++k) {
    const double phase_deg = -91.0 - 6.0 * k;  // -97..-163 deg: < pi in radians
    degrees += std::to_string(k) + ",0," + std::to_string(phase_deg) + "\n";
    radians += std::to_string(k) + ",0," + std::to_string(phase_deg * std::numbers::pi / 180) +
               "\n";
  }
  EXPECT_NO_THROW(ParseFrequencyData(degrees, "deg.csv"));
  EXPECT_NO_THROW(ParseFrequencyData(radians, "rad.csv"));
  FrequencyDataFormat say_radians;
  say_radians.phase_unit = PhaseUnit::kRadian;
  FrequencyDataFormat say_degrees;
  say_degrees.phase_unit = PhaseUnit::kDegree;
  try {
    ParseFrequencyData(degrees, "deg.csv", say_radians);
    ADD_FAILURE() << "degrees read as radians accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("look like degrees"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("deg.csv"), std::string::npos) << e.what();
  }
  try {
    ParseFrequencyData(radians, "rad.csv", say_degrees);
    ADD_FAILURE() << "radians read as degrees accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("look like radians"), std::string::npos) << e.what();
  }
}

TEST(FrequencyDataTest, DeclaredColumnsAndUnits) {
  FrequencyDataFormat format;
  format.frequency_column = "f";
  format.frequency_unit = FrequencyUnit::kHertz;
  format.magnitude_column = "gain";
  format.magnitude_unit = MagnitudeUnit::kDecibel;
  format.phase_column = "ph";
  format.phase_unit = PhaseUnit::kDegree;
  const FrequencyData data =
      ParseFrequencyData("f,gain,ph\n0.5,40,-45\n1,34,-60\n", "d.csv", format);
  EXPECT_NEAR(data.omega_rad_s[0], kPi, kParseTolerance);
  EXPECT_NEAR(std::abs(data.response[0]), 100.0, 1e-9);
  // Without declared units, a non-standard frequency name is an error naming the header.
  format.frequency_unit = FrequencyUnit::kAuto;
  ExpectInputError("f,gain,ph\n0.5,40,-45\n1,34,-60\n", 1, "unit of frequency column", format);
}

TEST(FrequencyDataTest, UnwrapsWrappedPhase) {
  // A phase descending through -180 degrees, written wrapped into (-180, 180].
  const FrequencyData data = ParseFrequencyData(
      "frequency_hz,magnitude_db,phase_deg\n1,0,-170\n2,0,175\n3,0,160\n4,0,-10\n", "e.csv");
  const std::vector<double> expected_deg = {-170, -185, -200, -370};
  for (std::size_t k = 0; k < expected_deg.size(); ++k) {
    EXPECT_NEAR(data.phase_unwrapped_rad[k] * 180 / kPi, expected_deg[k], 1e-9) << k;
  }
  // An already unwrapped column stays as it is.
  const FrequencyData unwrapped = ParseFrequencyData(
      "frequency_hz,magnitude_db,phase_deg\n1,0,-170\n2,0,-185\n3,0,-200\n", "e.csv");
  EXPECT_NEAR(unwrapped.phase_unwrapped_rad[2] * 180 / kPi, -200.0, 1e-9);
}

TEST(FrequencyDataTest, CoherenceBecomesWeight) {
  const FrequencyData data = ParseFrequencyData(
      "frequency_hz,real,imag,coherence\n1,1,0,0.5\n2,1,0,0.8\n3,1,0,1.0\n", "f.csv");
  EXPECT_NEAR(data.weights[0], 1.0, 1e-12);    // sqrt(0.5/0.5)
  EXPECT_NEAR(data.weights[1], 2.0, 1e-12);    // sqrt(0.8/0.2)
  EXPECT_NEAR(data.weights[2], 100.0, 1e-12);  // capped
  ExpectInputError("frequency_hz,real,imag,coherence\n1,1,0,0.5\n2,1,0,1.2\n", 3,
                   "coherence in (0, 1]");
}

TEST(FrequencyDataTest, RejectsBadRowsWithFileAndLine) {
  const std::string header = "frequency_hz,magnitude_db,phase_deg\n";
  ExpectInputError(header + "1,0,0\nnan,0,0\n", 3, "finite number");
  ExpectInputError(header + "1,0,0\n2,abc,0\n", 3, "a number");
  ExpectInputError(header + "1,0,0\n2,0\n", 3, "3 comma-separated fields");
  ExpectInputError(header + "0,0,0\n2,0,0\n", 2, "positive frequency");
  ExpectInputError(header + "-1,0,0\n2,0,0\n", 2, "positive frequency");
  ExpectInputError(header + "1,0,0\n1,0,0\n", 3, "duplicate");
  ExpectInputError(header + "2,0,0\n1,0,0\n", 3, "increasing order");
  ExpectInputError(header + "1,0,0\n", -1, "at least 2 data rows");
  ExpectInputError("frequency_hz,magnitude_db\n1,0\n2,0\n", 1, "response columns");
  ExpectInputError("magnitude_db,phase_deg\n1,0\n2,0\n", 1, "frequency column");
  ExpectInputError("frequency_hz,magnitude,phase_deg\n1,0,0\n2,1,0\n", 2, "positive magnitude");
  ExpectInputError("# only a comment\n", -1, "header line");
}

TEST(FrequencyDataTest, MissingFileIsInputError) {
  EXPECT_THROW(ReadFrequencyData("/nonexistent/none.csv"), InputError);
}

TEST(FrequencyDataTest, RestrictToBandKeepsFieldsInStep) {
  const FrequencyData data = MakeFrequencyData({1, 2, 3, 4}, {1.0, 2.0, 3.0, 4.0}, {1, 2, 3, 4});
  const FrequencyData band = RestrictToBand(data, 1.5, 3.5);
  ASSERT_EQ(band.size(), 2u);
  EXPECT_EQ(band.omega_rad_s[0], 2.0);
  EXPECT_EQ(band.weights[1], 3.0);
  EXPECT_EQ(band.response[1], std::complex<double>(3.0));
  EXPECT_THROW(MakeFrequencyData({1, 1}, {1.0, 1.0}), InputError);
}

}  // namespace
}  // namespace frlq
