robotd_library(robotd_drivers DEPS robotd_core ${OpenCV_LIBS} PkgConfig::SERIALPORT PkgConfig::DC1394
               PkgConfig::V4L2 PCH VISION)
target_include_directories(robotd_drivers SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

