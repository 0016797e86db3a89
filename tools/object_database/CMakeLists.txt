# robotd-objects: builds and edits the SIFT object database (thesis ch. 5) the recognizer loads.
add_executable(robotd-objects main.cc)
target_link_libraries(robotd-objects PRIVATE robotd_perception robotd_core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(robotd-objects PRIVATE ${PROJECT_SOURCE_DIR})
install(TARGETS robotd-objects RUNTIME DESTINATION bin)
