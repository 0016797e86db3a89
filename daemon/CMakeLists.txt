robotd_library(robotd_daemon_lib DEPS robotd_navigation robotd_perception robotd_drivers robotd_core
               nlohmann_json::nlohmann_json PkgConfig::SYSTEMD)
add_executable(robotd main.cc)
target_link_libraries(robotd PRIVATE robotd_daemon_lib CLI11::CLI11)
target_compile_definitions(robotd PRIVATE ROBOTD_VERSION="${PROJECT_VERSION}")
