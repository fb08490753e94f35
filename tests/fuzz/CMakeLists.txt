# libFuzzer targets over the readers: SFL from memory, PLY, images, anchor / project JSON. Needs
# clang: configure with -DCMAKE_CXX_COMPILER=clang++ -DSURFELTEX_BUILD_FUZZ=ON (scripts/test.sh
# does), which compiles every library of the build with coverage instrumentation (the top-level
# CMakeLists.txt), so the fuzzers link the real libraries.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "SURFELTEX_BUILD_FUZZ needs clang (libFuzzer); the fuzzers are not built")
  return()
endif()

function(surfeltex_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN} surfeltex_warnings)
endfunction()

surfeltex_add_fuzzer(sfl_read_fuzzer sfl::sfl)
if(TARGET levelset::texturemap)
  surfeltex_add_fuzzer(ply_read_fuzzer levelset::surfels)
  # The PLY fuzzer drives the readers' own parts (count check, Assimp import) directly.
  target_include_directories(ply_read_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/levelset/surfels/src)
  surfeltex_add_fuzzer(image_read_fuzzer levelset::texturemap)
  surfeltex_add_fuzzer(anchors_read_fuzzer levelset::texturemap)
endif()
