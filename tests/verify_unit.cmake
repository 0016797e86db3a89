# systemd-analyze verify needs the ExecStart binary to exist at the path the unit names, so the
# unit is checked in a copy whose ExecStart points at the freshly built robotd.
file(READ ${UNIT} text)
string(REGEX REPLACE "ExecStart=[^ \n]+" "ExecStart=${ROBOTD}" text "${text}")
set(copy ${CMAKE_CURRENT_BINARY_DIR}/robotd.service)
file(WRITE ${copy} "${text}")
execute_process(COMMAND ${ANALYZE} verify ${copy} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "systemd-analyze verify failed (${rc})")
endif()
if(err MATCHES "[Uu]nknown|[Ii]nvalid|[Ff]ailed|[Ii]gnoring")
  message(FATAL_ERROR "systemd-analyze verify reported problems")
endif()
