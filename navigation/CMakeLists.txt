robotd_library(robotd_navigation DEPS robotd_perception robotd_drivers robotd_core ${OpenCV_LIBS} Eigen3::Eigen robotd_vlfeat PCH VISION)
target_include_directories(robotd_navigation SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
