# robotd_library(NAME DIR [DEPS ...]): a static library of every .cc directly in DIR and in DIR's
# sub-folders (one concept per folder; internal/ folders included), so that adding a source file
# needs no edit of a shared list.
# Precompiled headers: the heavy third-party headers (spdlog/fmt, nlohmann-json, toml++, OpenCV,
# GoogleTest) are parsed once per target instead of once per source file; about a third of the
# build time otherwise (CI builds three configurations). ROBOTD_PRECOMPILE_HEADERS=OFF builds
# without, which also checks that every file includes what it uses.
option(ROBOTD_PRECOMPILE_HEADERS "Precompile the heavy third-party headers" ON)
set(ROBOTD_PCH_BASE <algorithm> <chrono> <filesystem> <functional> <map> <memory> <mutex> <optional>
    <string> <vector> <spdlog/spdlog.h> <nlohmann/json.hpp> <toml++/toml.h>)
set(ROBOTD_PCH_VISION ${ROBOTD_PCH_BASE} <opencv2/core.hpp> <opencv2/imgproc.hpp>)

# robotd_precompile(TARGET BASE|VISION [GTEST]): BASE for targets that see only robotd_core's
# dependencies, VISION for those that also see OpenCV; GTEST adds GoogleTest and GoogleMock.
function(robotd_precompile target set)
  if(NOT ROBOTD_PRECOMPILE_HEADERS)
    return()
  endif()
  set(headers ${ROBOTD_PCH_${set}})
  if("GTEST" IN_LIST ARGN)
    list(APPEND headers <gtest/gtest.h> <gmock/gmock.h>)
  endif()
  target_precompile_headers(${target} PRIVATE ${headers})
endfunction()

# Unity builds: each library and test program compiles its sources in batches of 16 per
# translation unit, which roughly halves the build (CI builds three configurations). No two files
# of a target may therefore define the same file-local name (anonymous namespace, static): put
# file-local helpers in a namespace named after the file (`namespace sweep_plan_cc { ... }`).
# ROBOTD_UNITY_BUILD=OFF builds file by file.
option(ROBOTD_UNITY_BUILD "Compile sources in batches (unity build)" ON)
function(robotd_unity target)
  if(ROBOTD_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 16)
  endif()
endfunction()

function(robotd_library name)
  cmake_parse_arguments(ARG "" "" "DEPS;EXCLUDE;PCH" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  list(FILTER sources EXCLUDE REGEX "/main\\.cc$")
  foreach(pattern IN LISTS ARG_EXCLUDE)
    list(FILTER sources EXCLUDE REGEX "${pattern}")
  endforeach()
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARG_DEPS})
    robotd_precompile(${name} ${ARG_PCH})
    robotd_unity(${name})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
  endif()
endfunction()
