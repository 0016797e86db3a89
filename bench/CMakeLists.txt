# Every bench/<name>.cc is a benchmark program bench_<name> (Google Benchmark or a table printer).
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(source IN LISTS bench_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(bench_${name} ${source})
  target_link_libraries(bench_${name} PRIVATE robotd_navigation robotd_perception robotd_drivers robotd_core
                        benchmark::benchmark)
  target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(bench_${name} PRIVATE ROBOTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ROBOTD_OPENCV_DATA_DIR="${ROBOTD_OPENCV_DATA_DIR}")
endforeach()
# The localization benchmark reads the signatures evaluate_localization caches.
if(TARGET bench_localization)
  target_link_libraries(bench_localization PRIVATE robotd_localization_evaluation)
endif()
# The real-pair benchmark's photometric reference uses OpenCV's ECC (video module), only there.
if(TARGET bench_sift_real_pairs)
  find_package(OpenCV 4.6 REQUIRED COMPONENTS video)
  target_link_libraries(bench_sift_real_pairs PRIVATE opencv_video)
endif()
# The recognition scheduler benchmark runs the daemon's scheduler and workers.
if(TARGET bench_recognition_scheduler)
  target_link_libraries(bench_recognition_scheduler PRIVATE robotd_daemon_lib)
endif()
