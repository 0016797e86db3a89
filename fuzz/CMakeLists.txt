# One libFuzzer program per parser of outside bytes: fuzz/<name>_fuzzer.cc defines
# LLVMFuzzerTestOneInput; fuzz/corpus/<name>/ is its seed corpus (fuzz/make_corpus writes the
# valid examples with the project's own writers). scripts/fuzz.sh builds the `fuzz` preset and
# runs each for a bounded time. Each links the smallest robotd library that holds its parser.
add_custom_target(robotd_fuzzers)
function(robotd_fuzzer name)
  add_executable(${name}_fuzzer ${name}_fuzzer.cc)
  target_link_libraries(${name}_fuzzer PRIVATE ${ARGN})
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name}_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name}_fuzzer PRIVATE ROBOTD_FUZZ_DATA_DIR="${PROJECT_SOURCE_DIR}/fuzz/data"
                             ROBOTD_FUZZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(robotd_fuzzers ${name}_fuzzer)
endfunction()

robotd_fuzzer(line_framer robotd_protocol)
robotd_fuzzer(request robotd_protocol)
target_sources(request_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/daemon/command_registry.cc)
robotd_fuzzer(config robotd_daemon_lib)
robotd_fuzzer(device_commands robotd_daemon_lib)
robotd_fuzzer(ptu_reply robotd_drivers)
robotd_fuzzer(p2os_packet robotd_drivers)
robotd_fuzzer(world_file robotd_drivers)
robotd_fuzzer(map robotd_navigation)
robotd_fuzzer(object_database robotd_perception)
robotd_fuzzer(vocabulary_tree robotd_perception)
robotd_fuzzer(vocabulary_database robotd_perception)
robotd_fuzzer(selector_table robotd_perception)
robotd_fuzzer(annotated_sequence robotd_perception)

# Writes the valid seeds of fuzz/corpus/ and fuzz/data/tree.bin (run by hand after a format
# change: build/fuzz/fuzz/robotd-make-corpus <source dir>/fuzz).
add_executable(robotd-make-corpus make_corpus.cc)
target_link_libraries(robotd-make-corpus PRIVATE robotd_navigation robotd_perception robotd_drivers)
target_include_directories(robotd-make-corpus PRIVATE ${PROJECT_SOURCE_DIR})
