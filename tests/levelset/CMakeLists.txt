# One test executable per source file, mirroring the library: tests/levelset/<module>/<file>_test.cpp
# tests levelset/<module>/include/levelset/<module>/<file>.h and links levelset::<module>.
function(levelset_module_tests module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  foreach(test_source ${sources})
    get_filename_component(name ${test_source} NAME_WE)
    add_executable(${module}_${name} ${test_source})
    target_link_libraries(${module}_${name} PRIVATE levelset::${module} surfeltex_test_support
                                                    GTest::gtest_main surfeltex_warnings)
    gtest_discover_tests(${module}_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
  endforeach()
endfunction()

foreach(module base surfels numerics surfelgraph spheremap texturemap)
  levelset_module_tests(${module})
endforeach()
# Tests of the hierarchical embedding's private progressive mesh.
target_include_directories(spheremap_hierarchical_embedding_test PRIVATE ${PROJECT_SOURCE_DIR}/levelset/spheremap/src)
