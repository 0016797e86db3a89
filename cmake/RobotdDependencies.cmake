# Finds every dependency and, when one is missing, names the Debian 12 package that provides it.
# scripts/install-deps.sh installs all of them.
find_package(PkgConfig REQUIRED)

macro(robotd_missing what debian_package)
  message(FATAL_ERROR "robotd: ${what} not found. Install it with:\n"
                      "  apt-get install ${debian_package}\n"
                      "or run scripts/install-deps.sh, which installs every dependency.")
endmacro()

find_package(OpenCV 4.6 QUIET COMPONENTS core imgproc imgcodecs features2d flann calib3d videoio)
if(NOT OpenCV_FOUND)
  robotd_missing("OpenCV >= 4.6" libopencv-dev)
endif()

find_package(Eigen3 3.3 QUIET NO_MODULE)
if(NOT TARGET Eigen3::Eigen)
  robotd_missing("Eigen 3" libeigen3-dev)
endif()

find_package(spdlog QUIET)
if(NOT spdlog_FOUND)
  robotd_missing("spdlog" libspdlog-dev)
endif()

find_package(tomlplusplus QUIET)
if(NOT tomlplusplus_FOUND)
  robotd_missing("toml++" libtomlplusplus-dev)
endif()

find_package(nlohmann_json 3 QUIET)
if(NOT nlohmann_json_FOUND)
  robotd_missing("nlohmann-json" nlohmann-json3-dev)
endif()

find_package(CLI11 QUIET)
if(NOT CLI11_FOUND)
  robotd_missing("CLI11" libcli11-dev)
endif()

macro(robotd_pkg target module debian_package)
  pkg_check_modules(${target} QUIET IMPORTED_TARGET ${module})
  if(NOT ${target}_FOUND)
    robotd_missing("${module} (pkg-config)" ${debian_package})
  endif()
endmacro()
robotd_pkg(SERIALPORT libserialport libserialport-dev)
robotd_pkg(DC1394 libdc1394-2 libdc1394-dev)
robotd_pkg(V4L2 libv4l2 libv4l-dev)
robotd_pkg(SYSTEMD libsystemd libsystemd-dev)
robotd_pkg(HTTPLIB cpp-httplib libcpp-httplib-dev)

# VLFeat ships no pkg-config or CMake file on Debian.
find_path(VLFEAT_INCLUDE_DIR vl/covdet.h)
find_library(VLFEAT_LIBRARY NAMES vl)
if(NOT VLFEAT_INCLUDE_DIR OR NOT VLFEAT_LIBRARY)
  robotd_missing("VLFeat" libvlfeat-dev)
endif()
add_library(robotd_vlfeat INTERFACE)
target_include_directories(robotd_vlfeat SYSTEM INTERFACE ${VLFEAT_INCLUDE_DIR})
target_link_libraries(robotd_vlfeat INTERFACE ${VLFEAT_LIBRARY})

# zlib: the CRC-32 of the binary containers (core/binary_format.cc), about 3x our own slicing-by-8.
find_package(ZLIB QUIET)
if(NOT ZLIB_FOUND)
  robotd_missing("zlib" zlib1g-dev)
endif()

find_package(Threads REQUIRED)

if(ROBOTD_BUILD_TESTS)
  find_package(GTest QUIET)
  if(NOT GTest_FOUND)
    robotd_missing("GoogleTest" "libgtest-dev libgmock-dev")
  endif()
endif()
if(ROBOTD_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    robotd_missing("Google Benchmark" libbenchmark-dev)
  endif()
endif()
