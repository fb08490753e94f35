# surfeltex_warnings: INTERFACE target carrying the project's warning flags.
# Link it PRIVATE into every project target; it never leaks to consumers.
add_library(surfeltex_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(surfeltex_warnings INTERFACE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic>)
  # GCC 12 reports -Wrestrict false positives inside libstdc++'s string operator+
  # at -O2 (GCC bug 105651); they are not in our code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(surfeltex_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Wno-restrict>)
  endif()
  if(SURFELTEX_WARNINGS_AS_ERRORS)
    target_compile_options(surfeltex_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
  endif()
endif()
