# robotd-soak: the daemon's full pipeline on the simulated world for N minutes; memory and latency
# must stay flat (issue 17). A 2-minute run is the `soak` test of the release build
# (tests/CMakeLists.txt); the 30-minute run is documented in docs/reliability.md.
add_executable(robotd-soak main.cc soak_verdict.cc)
target_link_libraries(robotd-soak PRIVATE robotd_protocol robotd_core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(robotd-soak PRIVATE ${PROJECT_SOURCE_DIR})
