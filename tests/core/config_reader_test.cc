#include "core/config_reader.h"

#include <gtest/gtest.h>

namespace robotd {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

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

TEST(ConfigReader, WrongTypeNamesKeyAndLine) {
  auto doc = ConfigDocument::Parse("[camera]\n\nrate_hz = \"fast\"\n", "robotd.toml");
  ConfigSection camera = doc.Root().Section("camera");
  const std::string error = ErrorOf([&] { camera.Number("rate_hz", 30, 1, 240); });
  EXPECT_NE(error.find("robotd.toml:3:"), std::string::npos) << error;
  EXPECT_NE(error.find("camera.rate_hz"), std::string::npos) << error;
  EXPECT_NE(error.find("must be a number, got a string"), std::string::npos) << error;
}

TEST(ConfigReader, OutOfRangeNamesBounds) {
  auto doc = ConfigDocument::Parse("[camera]\nrate_hz = 500\n", "robotd.toml");
  ConfigSection camera = doc.Root().Section("camera");
  const std::string error = ErrorOf([&] { camera.Number("rate_hz", 30, 1, 240); });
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

}  // namespace
}  // namespace robotd
