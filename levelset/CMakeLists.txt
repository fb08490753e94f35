# levelset: two libraries.
#  levelset::levelset  grids, signed distance from surfels, schemes, evolution, tracking
#                      (GLM, nanoflann, OpenMP; no image or Qt dependency)
#  levelset::mapping   spherical parameterization, anchors, texture mapping, quality,
#                      rendering (adds libsfl, OpenImageIO, Qhull, nlohmann-json)
# Sources are picked up per folder so each concept can live in its own file.
find_package(glm REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nanoflann REQUIRED)

file(GLOB levelset_core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp)
add_library(levelset ${levelset_core_sources})
add_library(levelset::levelset ALIAS levelset)
target_compile_features(levelset PUBLIC cxx_std_20)
target_include_directories(levelset PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(levelset PUBLIC glm::glm OpenMP::OpenMP_CXX
                               PRIVATE nanoflann::nanoflann surfeltex_warnings)
target_compile_definitions(levelset PUBLIC GLM_FORCE_XYZW_ONLY)

file(GLOB levelset_mapping_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/mapping/*.cpp)
if(levelset_mapping_sources)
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
    PUBLIC levelset::levelset sfl::sfl
    PRIVATE surfeltex::openimageio nlohmann_json::nlohmann_json Qhull::qhull_r Eigen3::Eigen
            nanoflann::nanoflann surfeltex_warnings)
endif()
