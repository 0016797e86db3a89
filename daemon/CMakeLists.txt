# The wire protocol and its client: all robotctl needs (it does not link the daemon).
set(ROBOTD_PROTOCOL_SOURCES protocol.cc client.cc line_framer.cc runtime_paths.cc)
add_library(robotd_protocol STATIC ${ROBOTD_PROTOCOL_SOURCES})
target_include_directories(robotd_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(robotd_protocol PUBLIC nlohmann_json::nlohmann_json)
robotd_unity(robotd_protocol)

robotd_library(robotd_daemon_lib DEPS robotd_protocol robotd_navigation robotd_perception robotd_drivers robotd_core
               nlohmann_json::nlohmann_json PkgConfig::SYSTEMD PCH VISION
               EXCLUDE "/protocol\\.cc$" "/client\\.cc$" "/line_framer\\.cc$" "/runtime_paths\\.cc$")
add_executable(robotd main.cc)
target_link_libraries(robotd PRIVATE robotd_daemon_lib CLI11::CLI11)
install(TARGETS robotd RUNTIME DESTINATION bin)
install(FILES ${PROJECT_SOURCE_DIR}/config/robotd.toml DESTINATION /etc/robotd)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/robotd.service DESTINATION /etc/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION share/doc/robotd)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION share/doc/robotd/docs)
