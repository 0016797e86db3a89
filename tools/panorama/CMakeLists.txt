# robotd-panorama: a panorama in a simulated world, written as PNG, optionally added to a map.
add_executable(robotd-panorama ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
target_link_libraries(robotd-panorama PRIVATE robotd_navigation robotd_drivers CLI11::CLI11)
target_include_directories(robotd-panorama PRIVATE ${PROJECT_SOURCE_DIR})
