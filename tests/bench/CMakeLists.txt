# Google Benchmark programs, one per file, named after the library they measure:
#   sfl_*_bench.cpp       -> links sfl::sfl
#   levelset_*_bench.cpp  -> links levelset::numerics (and OpenVDB when found, HAVE_OPENVDB=1)
#   mapping_*_bench.cpp   -> links levelset::texturemap
# Run them by hand (they are not tests): build/tests/bench/<name> [--benchmark_...].
find_package(benchmark REQUIRED)

function(surfeltex_add_bench source)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARGN} surfeltex_warnings)
  target_compile_definitions(${name} PRIVATE
    SURFELTEX_TEST_DATA_DIR="${SURFELTEX_TEST_DATA_DIR}" SURFELTEX_DATA_DIR="${SURFELTEX_DATA_DIR}")
endfunction()

file(GLOB sfl_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sfl_*_bench.cpp)
foreach(source ${sfl_benches})
  surfeltex_add_bench(${source} sfl::sfl)
endforeach()

if(TARGET levelset::numerics)
  # OpenVDB is optional and only ever linked here, for the comparison figures
  # (scripts/install-deps.sh --bench installs it; configure with -DSURFELTEX_BENCH_OPENVDB=ON).
  option(SURFELTEX_BENCH_OPENVDB "Compare against OpenVDB in the level-set benchmarks" OFF)
  if(SURFELTEX_BENCH_OPENVDB)
    list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
    find_package(OpenVDB REQUIRED)
  endif()
  file(GLOB levelset_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/levelset_*_bench.cpp)
  foreach(source ${levelset_benches})
    surfeltex_add_bench(${source} levelset::numerics surfeltex_test_support)
    get_filename_component(name ${source} NAME_WE)
    if(OpenVDB_FOUND)
      target_link_libraries(${name} PRIVATE OpenVDB::openvdb)
      target_compile_definitions(${name} PRIVATE HAVE_OPENVDB=1)
    endif()
  endforeach()
endif()

if(TARGET levelset::texturemap)
  file(GLOB mapping_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mapping_*_bench.cpp)
  foreach(source ${mapping_benches})
    surfeltex_add_bench(${source} levelset::texturemap surfeltex_test_support)
  endforeach()
endif()
