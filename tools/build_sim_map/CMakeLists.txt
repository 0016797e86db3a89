# robotd-build-map: the topological map of a simulated world's named spots.
add_executable(robotd-build-map ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
target_link_libraries(robotd-build-map PRIVATE robotd_navigation robotd_drivers CLI11::CLI11)
target_include_directories(robotd-build-map PRIVATE ${PROJECT_SOURCE_DIR})
