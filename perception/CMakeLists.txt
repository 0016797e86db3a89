robotd_library(robotd_perception DEPS robotd_core ${OpenCV_LIBS} Eigen3::Eigen robotd_vlfeat PCH VISION)
target_include_directories(robotd_perception SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
