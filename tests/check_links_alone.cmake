# Fails when BINARY (the controller's test executable) links Simbody or Lua: the control
# layer must stay free of both (CMakeLists.txt, the layers).
execute_process(COMMAND ldd ${BINARY} OUTPUT_VARIABLE libs RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ldd ${BINARY} failed (${rc})")
endif()
foreach(forbidden SimTK lua)
  string(TOLOWER "${libs}" lower)
  string(TOLOWER "${forbidden}" f)
  if(lower MATCHES "lib${f}")
    message(FATAL_ERROR "${BINARY} links ${forbidden}:\n${libs}")
  endif()
endforeach()
message(STATUS "${BINARY} links neither Simbody nor Lua")
