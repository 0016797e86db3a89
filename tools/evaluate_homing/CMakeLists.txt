# evaluate_homing: ALV home vectors on grids of panoramas (rendered in a world, or read from a BoB
# ImageDatabase / CSV), the thesis' Table 4.4 statistics and a Fig. 4.5 picture of the field.
add_executable(evaluate_homing main.cc field_plot.cc grid_source.cc)
target_link_libraries(evaluate_homing PRIVATE robotd_navigation robotd_drivers robotd_core CLI11::CLI11)
target_include_directories(evaluate_homing PRIVATE ${PROJECT_SOURCE_DIR})
install(TARGETS evaluate_homing RUNTIME DESTINATION bin)
