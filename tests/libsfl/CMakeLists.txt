# One gtest executable per file: tests/libsfl/<concept>_test.cpp.
file(GLOB sfl_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(test_source ${sfl_tests})
  get_filename_component(name ${test_source} NAME_WE)
  add_executable(sfl_${name} ${test_source})
  target_link_libraries(sfl_${name} PRIVATE sfl::sfl GTest::gtest_main surfeltex_warnings)
  target_include_directories(sfl_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(sfl_${name} PRIVATE
    SURFELTEX_TEST_DATA_DIR="${SURFELTEX_TEST_DATA_DIR}"
    SURFELTEX_DATA_DIR="${SURFELTEX_DATA_DIR}")
  gtest_discover_tests(sfl_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS libsfl)
endforeach()

# The example program of docs/examples/libsfl_consumer, built against the *installed*
# package (cmake --install into a temporary prefix, then find_package(sfl CONFIG REQUIRED)).
add_test(NAME sfl_install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/docs/examples/libsfl_consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
    -DSAMPLE=${SURFELTEX_TEST_DATA_DIR}/sfl/ps3d_typical.sfl
    -DCXX=${CMAKE_CXX_COMPILER}
    -DGENERATOR=${CMAKE_GENERATOR}
    -DSANITIZE=${SURFELTEX_SANITIZE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer_test.cmake)
set_tests_properties(sfl_install_consumer PROPERTIES LABELS libsfl)
