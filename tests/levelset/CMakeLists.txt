# One test executable per source file: tests/levelset/<concept>_test.cpp.
# Files under mapping/ link levelset::mapping too.
file(GLOB levelset_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(test_source ${levelset_tests})
  get_filename_component(name ${test_source} NAME_WE)
  add_executable(levelset_${name} ${test_source})
  target_link_libraries(levelset_${name} PRIVATE levelset::levelset GTest::gtest_main surfeltex_warnings)
  target_compile_definitions(levelset_${name} PRIVATE
    SURFELTEX_TEST_DATA_DIR="${SURFELTEX_TEST_DATA_DIR}"
    SURFELTEX_DATA_DIR="${SURFELTEX_DATA_DIR}")
  gtest_discover_tests(levelset_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS levelset)
endforeach()

if(TARGET levelset::mapping)
  file(GLOB mapping_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mapping/*_test.cpp)
  foreach(test_source ${mapping_tests})
    get_filename_component(name ${test_source} NAME_WE)
    add_executable(mapping_${name} ${test_source})
    target_link_libraries(mapping_${name} PRIVATE levelset::mapping GTest::gtest_main surfeltex_warnings)
    target_compile_definitions(mapping_${name} PRIVATE
      SURFELTEX_TEST_DATA_DIR="${SURFELTEX_TEST_DATA_DIR}"
      SURFELTEX_DATA_DIR="${SURFELTEX_DATA_DIR}")
    gtest_discover_tests(mapping_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS mapping)
  endforeach()
  # Tests of the mapping code's private parts (its progressive mesh).
  target_include_directories(mapping_hierarchical_embedding_test PRIVATE ${PROJECT_SOURCE_DIR}/levelset/src/mapping)
endif()
