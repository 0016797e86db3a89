# robotd-sim-render: writes what the simulated camera sees from a given pose, for a person to look at.
add_executable(robotd-sim-render ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
target_link_libraries(robotd-sim-render PRIVATE robotd_drivers CLI11::CLI11)
target_include_directories(robotd-sim-render PRIVATE ${PROJECT_SOURCE_DIR})
