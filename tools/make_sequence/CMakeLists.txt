# make_sequence: annotated recognition test sequences rendered from the simulated world.
# The generator is a library so that tests/integration can use it together with the harness.
add_library(robotd_sequence_generator STATIC sequence_generator.cc)
target_link_libraries(robotd_sequence_generator PUBLIC robotd_perception robotd_drivers robotd_core)
target_include_directories(robotd_sequence_generator PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(make_sequence main.cc)
target_link_libraries(make_sequence PRIVATE robotd_sequence_generator CLI11::CLI11)
install(TARGETS make_sequence RUNTIME DESTINATION bin)
