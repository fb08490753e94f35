# libFuzzer targets over the readers (SFL from memory; PLY, images). Needs clang: configure with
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

# The levelset readers: their sources compiled again with coverage instrumentation (the
# fuzz build configures no levelset library), linked with the system's Assimp and OIIO.
find_package(glm REQUIRED)
find_package(nanoflann REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(assimp REQUIRED)
include(SurfeltexOpenImageIO)
set(levelset_dir ${PROJECT_SOURCE_DIR}/levelset)
add_library(levelset_readers_fuzz_lib STATIC
  ${levelset_dir}/base/src/atomic_file.cpp
  ${levelset_dir}/base/src/error.cpp
  ${levelset_dir}/surfels/src/assimp_mesh.cpp
  ${levelset_dir}/surfels/src/file_gate.cpp
  ${levelset_dir}/surfels/src/neighbor_query.cpp
  ${levelset_dir}/surfels/src/ply_counts.cpp
  ${levelset_dir}/texturemap/src/textures.cpp)
# The anchors reader now parses the parameterization options of a project file (the spheremap
# module's enum tables), which this library of a few sources cannot link: its fuzzer waits for
# a fuzz build over the real libraries.
target_include_directories(levelset_readers_fuzz_lib PUBLIC
  ${levelset_dir}/base/include ${levelset_dir}/surfels/include ${levelset_dir}/surfels/src
  ${levelset_dir}/texturemap/include)
target_compile_features(levelset_readers_fuzz_lib PUBLIC cxx_std_20)
target_compile_definitions(levelset_readers_fuzz_lib PUBLIC GLM_FORCE_XYZW_ONLY)
target_compile_options(levelset_readers_fuzz_lib PRIVATE ${fuzz_flags})
target_link_libraries(levelset_readers_fuzz_lib
  PUBLIC glm::glm nlohmann_json::nlohmann_json
  PRIVATE sfl_fuzz_lib nanoflann::nanoflann assimp::assimp surfeltex::openimageio surfeltex_warnings)

foreach(name ply_read_fuzzer image_read_fuzzer)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${fuzz_flags})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE levelset_readers_fuzz_lib surfeltex_warnings)
endforeach()
