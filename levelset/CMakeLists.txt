# levelset: one library per module, each with its public headers under
# <module>/include/levelset/<module>/ and its private code in <module>/src/. Data flows one way:
#  levelset::base         vectors, parallel_for, progress and cancellation, errors, atomic files
#  levelset::surfels      the surfel cloud, SFL bridge, xyzn, meshes, neighbour queries
#  levelset::numerics     grids, signed distance from surfels, schemes, evolution, tracking
#  levelset::surfelgraph  surface fans and the planar surfel graph
#  levelset::spheremap    the parameter sphere: frame, projections, repair, quality, pipeline
#  levelset::texturemap   anchors, textures, the map stage, rendering
find_package(glm REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nanoflann REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(Qhull REQUIRED)
include(SurfeltexOpenImageIO)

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
add_subdirectory(surfelgraph)
add_subdirectory(spheremap)
add_subdirectory(texturemap)
