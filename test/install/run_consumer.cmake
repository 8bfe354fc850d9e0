# ctest -P script: install the build tree into a scratch prefix, configure and build the
# consumer project against it, and run it on the hallway example.
set(prefix "${WORK}/prefix")
# A sanitizer build's libraries need the sanitizer's runtime in the consumer too.
set(flags "")
if(SANITIZE)
  set(flags ";-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${SANITIZE}")
endif()
file(REMOVE_RECURSE "${WORK}")
foreach(step
    "${CMAKE_COMMAND};--install;${BUILD};--prefix;${prefix}"
    "${CMAKE_COMMAND};-S;${SRC}/test/install;-B;${WORK}/consumer;-DCMAKE_PREFIX_PATH=${prefix};-DCMAKE_BUILD_TYPE=Release${flags}"
    "${CMAKE_COMMAND};--build;${WORK}/consumer"
    "${WORK}/consumer/consumer;${SRC}/examples/hallway/site.geojson")
  execute_process(COMMAND ${step} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${step}\n${out}\n${err}")
  endif()
endforeach()
message(STATUS "consumer: ${out}")
