# End-to-end tests of the surfeltex executable, one gtest program per <name>_test.cpp
# (exit codes, outputs, batch behaviour). Each gets the executable's path as SURFELTEX_EXE.
find_package(nlohmann_json REQUIRED)
file(GLOB surfeltex_cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(test_source ${surfeltex_cli_tests})
  get_filename_component(name ${test_source} NAME_WE)
  set(target surfeltex_${name})
  if(name STREQUAL "surfeltex_cli_test")
    set(target surfeltex_cli_test)
  endif()
  add_executable(${target} ${test_source})
  target_link_libraries(${target} PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json sfl::sfl
                                          levelset::numerics surfeltex_warnings)
  target_compile_features(${target} PRIVATE cxx_std_20)
  target_compile_definitions(${target} PRIVATE
    SURFELTEX_EXE="$<TARGET_FILE:surfeltex>"
    SURFELTEX_TEST_DATA_DIR="${SURFELTEX_TEST_DATA_DIR}"
    SURFELTEX_DATA_DIR="${SURFELTEX_DATA_DIR}")
  add_dependencies(${target} surfeltex)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tools)
endforeach()
# The 2D mode's numerics, tested as a library.
target_link_libraries(surfeltex_evolution2d_test PRIVATE surfeltex_evolve2d)
# The hostile corpus runs sfl2text and text2sfl too.
target_compile_definitions(surfeltex_hostile_test PRIVATE
  SFL2TEXT_EXE="$<TARGET_FILE:sfl2text>" TEXT2SFL_EXE="$<TARGET_FILE:text2sfl>")
add_dependencies(surfeltex_hostile_test sfl2text text2sfl)
# The refusal tests generate their models with the test support's samplings.
target_link_libraries(surfeltex_refusals_test PRIVATE surfeltex_test_support)
