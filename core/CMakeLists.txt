robotd_library(robotd_core DEPS spdlog::spdlog tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
               PkgConfig::SYSTEMD ZLIB::ZLIB Threads::Threads PCH BASE)
# robotd::Version() (core/version.h): the version of project(), defined once.
configure_file(version.cc.in ${CMAKE_CURRENT_BINARY_DIR}/version.cc @ONLY)
target_sources(robotd_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/version.cc)
