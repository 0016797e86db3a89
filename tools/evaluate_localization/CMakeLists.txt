# evaluate_localization: the thesis ch. 3.3 protocol on the simulated worlds (map node per room,
# query panoramas every 20 cm along lines away from it) and on folders of real images; prints the
# tables of docs/localization.md. The panorama rendering and cache are a library that
# bench/localization.cc reuses.
add_library(robotd_localization_evaluation STATIC sim_panoramas.cc image_folders.cc localization_report.cc)
target_link_libraries(robotd_localization_evaluation PUBLIC robotd_navigation robotd_drivers robotd_perception robotd_core)
target_include_directories(robotd_localization_evaluation PUBLIC ${PROJECT_SOURCE_DIR})
add_executable(evaluate_localization main.cc)
target_link_libraries(evaluate_localization PRIVATE robotd_localization_evaluation CLI11::CLI11)
install(TARGETS evaluate_localization RUNTIME DESTINATION bin)
