# The Python module's tests (pytest), run by ctest against the module of this build and the
# surfeltex / sfl2text executables it is compared with.
set(python_test_env
  "PYTHONPATH=${SURFELTEX_PYTHON_MODULE_DIR}"
  "PYTHONDONTWRITEBYTECODE=1"
  "SURFELTEX_EXE=$<TARGET_FILE:surfeltex>"
  "SFL2TEXT_EXE=$<TARGET_FILE:sfl2text>"
  "SURFELTEX_DATA_DIR=${SURFELTEX_DATA_DIR}"
  "SURFELTEX_TEST_DATA_DIR=${SURFELTEX_TEST_DATA_DIR}")
if(SURFELTEX_SANITIZE)
  # The interpreter is not instrumented: the sanitizer runtimes are loaded first; Python's own
  # allocations at exit are not the module's leaks.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan_runtime
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE ubsan_runtime
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND python_test_env "LD_PRELOAD=${asan_runtime}:${ubsan_runtime}" "ASAN_OPTIONS=detect_leaks=0")
endif()
add_test(NAME python_module
         COMMAND ${SURFELTEX_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python_module PROPERTIES ENVIRONMENT "${python_test_env}" LABELS python TIMEOUT 600)
