#include "core/options_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/config_reader.h"
#include "support/error_of.h"

namespace robotd {
namespace options_check_test {

using test_support::ErrorOf;
using ::testing::HasSubstr;

struct ExampleOptions {
  double fraction = 0.5;
  int count = 3;
  std::string name = "x";
  void Check() const {
    OptionsCheck("ExampleOptions")
        .InRange("fraction", fraction, 0, 0.9)
        .AtLeast("count", count, 1)
        .NotEmpty("name", name)
        .That(count < 100 || fraction < 0.5, "count", "at most 99 with a fraction of 0.5 or more");
  }
};

TEST(OptionsCheckTest, NamesTheStructAndTheFieldAndTheValue) {
  EXPECT_NO_THROW(ExampleOptions{}.Check());
  ExampleOptions options;
  options.fraction = 1.2;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] { options.Check(); }),
            "ExampleOptions.fraction: must be in [0, 0.9], got 1.2");
  options.fraction = std::nan("");
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] { options.Check(); }), HasSubstr("ExampleOptions.fraction"));
  options = ExampleOptions{};
  options.count = 0;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] { options.Check(); }),
            "ExampleOptions.count: must be >= 1, got 0");
  options = ExampleOptions{};
  options.name.clear();
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] { options.Check(); }),
            "ExampleOptions.name: must not be empty");
  options = ExampleOptions{};
  options.count = 200;
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] { options.Check(); }),
              HasSubstr("ExampleOptions.count: at most"));
}

TEST(OptionsCheckTest, TheConfigReaderReportsAFailedCheckAtItsSection) {
  auto doc = ConfigDocument::Parse("[example]\nname = \"\"\n", "robotd.toml");
  ConfigSection section = doc.Root().Section("example");
  ExampleOptions options;
  options.name = section.String("name", options.name);
  const std::string error = ErrorOf<ConfigError>([&] { CheckedOptions(section, options); });
  EXPECT_THAT(error, HasSubstr("robotd.toml:1"));
  EXPECT_THAT(error, HasSubstr("example: ExampleOptions.name: must not be empty"));
}

}  // namespace options_check_test
}  // namespace robotd
