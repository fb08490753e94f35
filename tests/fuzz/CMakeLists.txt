# libFuzzer target over the SFL reader (from memory). Needs clang: configure with
# -DCMAKE_CXX_COMPILER=clang++ -DSURFELTEX_BUILD_FUZZ=ON (scripts/test.sh does).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "SURFELTEX_BUILD_FUZZ needs clang (libFuzzer); sfl_read_fuzzer is not built")
  return()
endif()

set(fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
               -fno-omit-frame-pointer -g)
# libsfl compiled again with coverage instrumentation for the fuzzer.
file(GLOB sfl_fuzz_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/libsfl/src/*.cpp)
add_library(sfl_fuzz_lib STATIC ${sfl_fuzz_sources})
target_include_directories(sfl_fuzz_lib PUBLIC ${PROJECT_SOURCE_DIR}/libsfl/include)
target_compile_features(sfl_fuzz_lib PUBLIC cxx_std_20)
target_compile_options(sfl_fuzz_lib PRIVATE ${fuzz_flags})
target_link_libraries(sfl_fuzz_lib PRIVATE surfeltex_warnings)

add_executable(sfl_read_fuzzer sfl_read_fuzzer.cpp)
target_compile_options(sfl_read_fuzzer PRIVATE ${fuzz_flags})
target_link_options(sfl_read_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(sfl_read_fuzzer PRIVATE sfl_fuzz_lib surfeltex_warnings)
