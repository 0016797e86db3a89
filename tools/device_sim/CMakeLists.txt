# robotd-device-sim: a simulated PTU-46 or Pioneer P2OS robot on a pseudo-terminal, so the daemon's
# real serial drivers can run (by a person, or by the integration tests) without the hardware.
add_executable(robotd-device-sim ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
target_link_libraries(robotd-device-sim PRIVATE robotd_drivers CLI11::CLI11)
target_include_directories(robotd-device-sim PRIVATE ${PROJECT_SOURCE_DIR})
