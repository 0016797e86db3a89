# evaluate_recognition: runs a recognizer over an annotated sequence and prints the ch. 5 tables.
add_executable(evaluate_recognition main.cc)
target_link_libraries(evaluate_recognition PRIVATE robotd_perception robotd_core CLI11::CLI11)
target_include_directories(evaluate_recognition PRIVATE ${PROJECT_SOURCE_DIR})
install(TARGETS evaluate_recognition RUNTIME DESTINATION bin)
