#include "core/config_reader.h"

#include <gtest/gtest.h>

#include "support/error_of.h"

namespace robotd {
namespace config_reader_test {

std::string ErrorOf(const std::function<void()>& f) { return test_support::ErrorOf<ConfigError>(f); }

TEST(ConfigReader, ReadsTypedValuesWithDefaults) {
  auto doc = ConfigDocument::Parse("[camera]\nrate_hz = 15\nname = \"x\"\nflip = true\n", "t.toml");
  ConfigSection camera = doc.Root().Section("camera");
  EXPECT_DOUBLE_EQ(camera.Number("rate_hz", 30, 1, 240), 15);
  EXPECT_EQ(camera.String("name", ""), "x");
  EXPECT_TRUE(camera.Bool("flip", false));
  EXPECT_EQ(camera.Integer("width_px", 640, 1, 4096), 640);
  EXPECT_NO_THROW(doc.RejectUnknownKeys());
}

TEST(ConfigReader, SyntaxErrorNamesFileAndLine) {
  const std::string error = ErrorOf([] { ConfigDocument::Parse("[camera]\nrate_hz = = 3\n", "robotd.toml"); });
  EXPECT_NE(error.find("robotd.toml:2:"), std::string::npos) << error;
}

// The error of reading camera.rate_hz (a number in [1, 240]) from `toml`.
std::string RateError(const std::string& toml) {
  auto doc = ConfigDocument::Parse(toml, "robotd.toml");
  ConfigSection camera = doc.Root().Section("camera");
  return ErrorOf([&] { camera.Number("rate_hz", 30, 1, 240); });
}

TEST(ConfigReader, WrongTypeNamesKeyAndLine) {
  const std::string error = RateError("[camera]\n\nrate_hz = \"fast\"\n");
  EXPECT_NE(error.find("robotd.toml:3:"), std::string::npos) << error;
  EXPECT_NE(error.find("camera.rate_hz"), std::string::npos) << error;
  EXPECT_NE(error.find("must be a number, got a string"), std::string::npos) << error;
}

TEST(ConfigReader, OutOfRangeNamesBounds) {
  const std::string error = RateError("[camera]\nrate_hz = 500\n");
  EXPECT_NE(error.find("must be in [1, 240], got 500"), std::string::npos) << error;
}

TEST(ConfigReader, UnknownKeyIsRejectedWithKnownKeys) {
  auto doc = ConfigDocument::Parse("[camera]\nrate_hz = 5\nrat_hz = 5\n", "robotd.toml");
  ConfigSection camera = doc.Root().Section("camera");
  camera.Number("rate_hz", 30, 1, 240);
  const std::string error = ErrorOf([&] { doc.RejectUnknownKeys(); });
  EXPECT_NE(error.find("robotd.toml:3:10: camera.rat_hz: unknown key (known here: rate_hz)"), std::string::npos)
      << error;
}

TEST(ConfigReader, UnknownSectionIsRejected) {
  auto doc = ConfigDocument::Parse("[camrea]\nrate_hz = 5\n", "robotd.toml");
  doc.Root().Section("camera");
  EXPECT_NE(ErrorOf([&] { doc.RejectUnknownKeys(); }).find("camrea: unknown key"), std::string::npos);
}

TEST(ConfigReader, ChoiceListsAllowedValues) {
  auto doc = ConfigDocument::Parse("driver = \"simm\"\n", "robotd.toml");
  const std::string error = ErrorOf([&] { doc.Root().Choice("driver", "sim", {"sim", "iidc"}); });
  EXPECT_NE(error.find("must be one of \"sim\", \"iidc\", got \"simm\""), std::string::npos) << error;
}

TEST(ConfigReader, IgnoredSectionIsNotUnknown) {
  auto doc = ConfigDocument::Parse("[camera.iidc]\nguid = \"x\"\n[camera.v4l2]\ndevice = \"/dev/video0\"\n", "t");
  ConfigSection camera = doc.Root().Section("camera");
  camera.Ignore("iidc");
  EXPECT_NE(ErrorOf([&] { doc.RejectUnknownKeys(); }).find("camera.v4l2"), std::string::npos);
  camera.Ignore("v4l2");
  EXPECT_NO_THROW(doc.RejectUnknownKeys());
}

TEST(ConfigReader, SectionThatIsNotATable) {
  auto doc = ConfigDocument::Parse("camera = 3\n", "t");
  EXPECT_NE(ErrorOf([&] { doc.Root().Section("camera"); }).find("must be a table"), std::string::npos);
}

TEST(ConfigReader, FlattenListsLeaves) {
  auto doc = ConfigDocument::Parse("a = 1\n[b]\nc = \"x\"\n", "t");
  auto flat = doc.Flatten();
  EXPECT_EQ(flat.size(), 2u);
  EXPECT_EQ(flat["a"], "1");
  EXPECT_TRUE(flat.contains("b.c"));
}

}  // namespace config_reader_test
}  // namespace robotd
