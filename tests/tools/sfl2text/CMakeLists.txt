# CLI tests of sfl2text and text2sfl: run the built programs, check outputs and exit codes.
find_package(nlohmann_json 3.11 REQUIRED)
add_executable(sfl2text_cli_test sfl2text_cli_test.cpp)
target_link_libraries(sfl2text_cli_test PRIVATE sfl::sfl GTest::gtest_main nlohmann_json::nlohmann_json
                      surfeltex_warnings)
target_include_directories(sfl2text_cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/libsfl)  # test_util.h
target_compile_definitions(sfl2text_cli_test PRIVATE
  SURFELTEX_TEST_DATA_DIR="${SURFELTEX_TEST_DATA_DIR}"
  SFL2TEXT_EXE="$<TARGET_FILE:sfl2text>"
  TEXT2SFL_EXE="$<TARGET_FILE:text2sfl>")
add_dependencies(sfl2text_cli_test sfl2text text2sfl)
gtest_discover_tests(sfl2text_cli_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS tools)
