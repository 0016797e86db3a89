robotd_library(robotd_core DEPS spdlog::spdlog tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
               PkgConfig::SYSTEMD Threads::Threads PCH BASE)
