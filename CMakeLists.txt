cmake_minimum_required(VERSION 3.25)
project(robotd VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(ROBOTD_BUILD_TESTS "Build the test suite" ON)
option(ROBOTD_BUILD_BENCH "Build the benchmark programs" ON)
set(ROBOTD_SANITIZE "" CACHE STRING "Sanitizers: '', 'address,undefined' or 'thread'")
# libFuzzer targets of every parser of outside bytes (fuzz/, the `fuzz` preset, scripts/fuzz.sh);
# needs clang. Every library is then compiled with coverage instrumentation, ASan and UBSan.
option(ROBOTD_FUZZ "Build the libFuzzer targets (clang)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(ROBOTD_SANITIZE)
  add_compile_options(-fsanitize=${ROBOTD_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${ROBOTD_SANITIZE})
endif()

if(ROBOTD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RobotdDependencies)
include(RobotdTargets)

# Where tests and tools find shipped data without ../shared (a fresh clone has only this tree).
set(ROBOTD_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(ROBOTD_OPENCV_DATA_DIR /usr/share/doc/opencv-doc/examples/data CACHE PATH
    "Folder of real photographs shipped by Debian's opencv-doc package")

# Dependencies point downwards only: daemon -> navigation -> perception; daemon -> drivers -> core.
add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(perception)
add_subdirectory(navigation)
add_subdirectory(daemon)
add_subdirectory(tools)
if(ROBOTD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ROBOTD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(ROBOTD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
