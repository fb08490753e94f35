# What the tests and benchmarks share: analytic shapes (SdfSource), test grids, surfel inputs.
# Included as "support/<file>.h".
add_library(surfeltex_test_support STATIC analytic_shapes.cpp)
target_include_directories(surfeltex_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(surfeltex_test_support PUBLIC levelset::numerics levelset::surfels PRIVATE surfeltex_warnings)
target_compile_definitions(surfeltex_test_support PUBLIC
  SURFELTEX_TEST_DATA_DIR="${SURFELTEX_TEST_DATA_DIR}"
  SURFELTEX_DATA_DIR="${SURFELTEX_DATA_DIR}")
