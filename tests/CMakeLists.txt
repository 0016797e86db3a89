include(GoogleTest)

# One test program per area: every tests/<area>/*_test.cc is compiled into robotd_<area>_tests.
# Each test is labelled with its area. Two aggregate targets let the sanitizer presets build only
# what their tests run: `robotd_tests` (every area; the asan preset) and `robotd_threaded_tests`
# (the areas marked THREADED, with concurrency; the tsan preset, whose test filter selects the
# same areas by label: keep CMakePresets.json's tsan label regex in step with the THREADED marks).
add_custom_target(robotd_tests)
add_custom_target(robotd_threaded_tests)
function(robotd_test_area area)
  cmake_parse_arguments(ARG "THREADED" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*_test.cc)
  if(NOT sources)
    return()
  endif()
  # Shared test support (tests/support: ErrorOf, clocks, temporary folders, processes) is headers
  # only, so every area may include it; an area's own fakes live in tests/<area>/support.
  file(GLOB support CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/support/*.cc)
  set(target robotd_${area}_tests)
  add_executable(${target} ${sources} ${support})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  if(area STREQUAL "core")
    robotd_precompile(${target} BASE GTEST)
  else()
    robotd_precompile(${target} VISION GTEST)
  endif()
  target_compile_definitions(${target} PRIVATE
    ROBOTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROBOTD_BINARY_DIR="${PROJECT_BINARY_DIR}"
    ROBOTD_OPENCV_DATA_DIR="${ROBOTD_OPENCV_DATA_DIR}")
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${area} TIMEOUT 300)
  robotd_unity(${target})
  add_dependencies(robotd_tests ${target})
  if(ARG_THREADED)
    add_dependencies(robotd_threaded_tests ${target})
  endif()
endfunction()

robotd_test_area(core THREADED DEPS robotd_core)
robotd_test_area(drivers THREADED DEPS robotd_drivers)
robotd_test_area(perception DEPS robotd_perception)
robotd_test_area(navigation DEPS robotd_navigation)
robotd_test_area(daemon THREADED DEPS robotd_daemon_lib)
robotd_test_area(integration THREADED DEPS robotd_daemon_lib robotd_soak_verdict)
if(TARGET robotd_integration_tests)
  add_dependencies(robotd_integration_tests robotd robotctl robotd-device-sim)
endif()
# Recognition end to end: the sequence generator of tools/make_sequence, the evaluation harness and
# the recognizers on rendered sequences, and the object database tool. Single-threaded, so not
# under ThreadSanitizer (the tsan build does not compile it).
robotd_test_area(recognition DEPS robotd_perception robotd_sequence_generator nlohmann_json::nlohmann_json)
if(TARGET robotd_recognition_tests)
  add_dependencies(robotd_recognition_tests robotd-objects)
endif()

# The dashboard in a real headless browser (tests/browser: Debian's chromium driven by
# playwright-core, installed by `npm ci` on first run) against the daemon on the simulated world.
# Not in the sanitizer builds: it runs a whole daemon and a browser, and the HTTP layer's own
# tests (tests/daemon/dashboard_server_test.cc) run under ASan and TSan there.
if(NOT ROBOTD_SANITIZE)
  add_test(NAME dashboard_browser
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_dashboard_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(dashboard_browser PROPERTIES LABELS "browser" TIMEOUT 180)
  add_dependencies(robotd_tests robotd robotd-build-map)
endif()

# The soak run (issue 17): the daemon's full pipeline on the simulated world, about 2 minutes (a
# minute of warm-up: models, map, a goto; a minute measured); its memory and latency must stay flat
# (tools/soak, docs/reliability.md; the 30-minute run is not in CI). Over one minute a 0.5 MiB step
# of the allocator reads as 8 MiB per 10 min, so the CI run only looks for gross leaks (32 MiB per
# 10 min, ~55 KiB/s), and its fifths of 12 s make a p99 of one descheduled request, hence 100 ms
# of latency slack (the 30-minute run keeps 25). Not in the sanitizer builds: it measures the
# optimized daemon's memory and latency over time.
if(NOT ROBOTD_SANITIZE)
  add_test(NAME soak
           COMMAND robotd-soak --robotd $<TARGET_FILE:robotd> --world ${PROJECT_SOURCE_DIR}/config/worlds/multi_room.toml
                   --minutes 1 --sample 4 --max-rss-slope 32 --latency-slack 100)
  set_tests_properties(soak PROPERTIES LABELS "soak" TIMEOUT 420)
  add_dependencies(robotd_tests robotd robotd-soak)
endif()

# The shipped unit file must pass systemd's own checks.
find_program(SYSTEMD_ANALYZE systemd-analyze)
if(SYSTEMD_ANALYZE)
  add_test(NAME systemd_unit_verify
           COMMAND ${CMAKE_COMMAND} -DANALYZE=${SYSTEMD_ANALYZE} -DUNIT=${PROJECT_SOURCE_DIR}/systemd/robotd.service
                   -DROBOTD=$<TARGET_FILE:robotd> -P ${CMAKE_CURRENT_SOURCE_DIR}/verify_unit.cmake)
  set_tests_properties(systemd_unit_verify PROPERTIES LABELS "systemd")
  add_dependencies(robotd_tests robotd)
endif()
