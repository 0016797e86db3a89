# train_vocabulary: trains a vocabulary tree (thesis ch. 6) from images or descriptor files.
add_executable(train_vocabulary main.cc)
target_link_libraries(train_vocabulary PRIVATE robotd_perception robotd_core CLI11::CLI11)
target_include_directories(train_vocabulary PRIVATE ${PROJECT_SOURCE_DIR})
install(TARGETS train_vocabulary RUNTIME DESTINATION bin)
