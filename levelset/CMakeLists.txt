# levelset: one library per module, each with its public headers under
# <module>/include/levelset/<module>/ and its private code in <module>/src/. Data flows one way:
#  levelset::base        shared vocabulary: vectors, parallel_for, progress and cancellation
#  levelset::surfels     surfel sets and their neighbour queries
#  levelset::numerics    grids, signed distance from surfels, schemes, evolution, tracking
#  levelset::mapping     spherical parameterization, anchors, texture mapping, quality, rendering
find_package(glm REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nanoflann REQUIRED)

# levelset_add_module(NAME SOURCES... ) -> target levelset_NAME, alias levelset::NAME.
function(levelset_add_module name)
  add_library(levelset_${name} ${ARGN})
  add_library(levelset::${name} ALIAS levelset_${name})
  target_compile_features(levelset_${name} PUBLIC cxx_std_20)
  target_include_directories(levelset_${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(levelset_${name} PRIVATE surfeltex_warnings)
endfunction()

add_subdirectory(base)
add_subdirectory(surfels)
add_subdirectory(numerics)

file(GLOB levelset_mapping_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/mapping/*.cpp)
include(SurfeltexOpenImageIO)
find_package(nlohmann_json REQUIRED)
find_package(Qhull REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(levelset_mapping ${levelset_mapping_sources})
add_library(levelset::mapping ALIAS levelset_mapping)
target_compile_features(levelset_mapping PUBLIC cxx_std_20)
target_include_directories(levelset_mapping PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(levelset_mapping
  PUBLIC levelset::numerics sfl::sfl
  PRIVATE surfeltex::openimageio nlohmann_json::nlohmann_json Qhull::qhull_r Eigen3::Eigen
          nanoflann::nanoflann surfeltex_warnings)
