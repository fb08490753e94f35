# Installs libsfl (component-wise: the sfl target's files) into a temporary prefix,
# builds docs/examples/libsfl_consumer against it with find_package(sfl CONFIG REQUIRED),
# and runs it on a golden file. Also checks the pkg-config file.
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR}/libsfl --prefix ${prefix}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
file(GLOB_RECURSE pc ${prefix}/*/sfl.pc)
if(NOT pc)
  message(FATAL_ERROR "sfl.pc not installed")
endif()
set(extra)
if(SANITIZE)  # the installed library was built with ASan + UBSan: the consumer must link them too
  list(APPEND extra "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined"
                    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${EXAMPLE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
                -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX}
                -DCMAKE_BUILD_TYPE=Release ${extra} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer failed (${rc})")
endif()
execute_process(COMMAND ${WORK_DIR}/build/libsfl_consumer ${SAMPLE} ${WORK_DIR}/out.sfl
                OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer failed (${rc}): ${out}")
endif()
if(NOT out MATCHES "sets: 1" OR NOT out MATCHES "surfels: 10")
  message(FATAL_ERROR "unexpected consumer output: ${out}")
endif()
message(STATUS "consumer output: ${out}")
