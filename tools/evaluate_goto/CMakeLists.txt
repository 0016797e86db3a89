# robotd-evaluate-goto: many `goto` runs through a real robotd on the simulated robot; success
# rate, final error, time per step (issue 14's longer evaluation, not in CI).
add_executable(robotd-evaluate-goto main.cc)
target_link_libraries(robotd-evaluate-goto PRIVATE robotd_protocol robotd_navigation robotd_drivers CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(robotd-evaluate-goto PRIVATE ${PROJECT_SOURCE_DIR})
