#pragma once
// A fixture for tests of the daemon's configuration reader: writes a robotd.toml in a fresh
// folder (after `prefix_`, lines every file of the test starts with) and returns the error a load
// stops with.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "daemon/daemon_config.h"
#include "support/temp_dir.h"

namespace robotd::test_support {

class ConfigFileTest : public ::testing::Test {
 protected:
  std::filesystem::path Write(const std::string& text) {
    const auto path = dir_ / "robotd.toml";
    std::ofstream(path) << prefix_ << text;
    return path;
  }
  // The ConfigError's text ("" when the file loads). With `construct_drivers_`, LoadConfig (the
  // drivers are built, a world file is read), else CheckConfig.
  std::string ErrorOf(const std::string& text) {
    try {
      if (construct_drivers_) {
        LoadConfig(Write(text), {});
      } else {
        CheckConfig(Write(text), {});
      }
    } catch (const ConfigError& error) {
      return error.what();
    }
    return "";
  }
  TempDir dir_;
  std::string prefix_;
  bool construct_drivers_ = true;
};

}  // namespace robotd::test_support
