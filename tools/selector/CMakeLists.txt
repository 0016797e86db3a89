# robotd-selector: training data, evaluation (thesis 7.4) and the table of the method selector.
# OpenCV's ml module (the k-NN and decision-tree baselines) is needed only here.
find_package(OpenCV 4.6 REQUIRED COMPONENTS ml)
add_executable(robotd-selector main.cc frame_labels.cc selector_experiments.cc)
target_link_libraries(robotd-selector PRIVATE robotd_perception robotd_core opencv_ml CLI11::CLI11
                                              nlohmann_json::nlohmann_json)
target_include_directories(robotd-selector PRIVATE ${PROJECT_SOURCE_DIR})
install(TARGETS robotd-selector RUNTIME DESTINATION bin)
