robotd_library(robotd_perception DEPS robotd_core ${OpenCV_LIBS} Eigen3::Eigen robotd_vlfeat PCH VISION)
target_include_directories(robotd_perception SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
robotd_no_unity(vocabulary_tree/vocabulary_database.cc vocabulary_tree/vocabulary_recognizer_training.cc
                vocabulary_tree/vocabulary_tree_frame_recognizer.cc)
