# robotd-soak: the daemon's full pipeline on the simulated world for N minutes; memory and latency
# must stay flat (issue 17). A 2-minute run is the `soak` test of the release build
# (tests/CMakeLists.txt); the 30-minute run is documented in docs/reliability.md.
# The verdict is a library of its own so that its bounds are unit-tested (tests/integration).
add_library(robotd_soak_verdict STATIC soak_verdict.cc)
target_link_libraries(robotd_soak_verdict PUBLIC robotd_core)
target_include_directories(robotd_soak_verdict PUBLIC ${PROJECT_SOURCE_DIR})
add_executable(robotd-soak main.cc)
target_link_libraries(robotd-soak PRIVATE robotd_soak_verdict robotd_protocol robotd_core CLI11::CLI11
                                          nlohmann_json::nlohmann_json)
target_include_directories(robotd-soak PRIVATE ${PROJECT_SOURCE_DIR})
