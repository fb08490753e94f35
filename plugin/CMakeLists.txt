# plugin/: the Qt5 host viewer `surfeltex-viewer` and its tool plugins.
#  surfeltex::viewer      shared library: surfel scene, camera, splat renderer, view widget,
#                         main window, plugin manager (the host side every plugin links)
#  surfeltex-viewer       the program (host/main.cpp)
#  surfeltex_texturemap   MODULE plugin: texture mapping through levelset::texturemap
# Plugins are loaded at start-up from <exe dir>/plugins (the build tree),
# <exe dir>/../lib/surfeltex/plugins (an installed tree) and from --plugin-dir.
# Installed: bin/surfeltex-viewer, its shared libraries in lib/surfeltex, plugins below it.
find_package(Qt5 5.15 REQUIRED COMPONENTS Core Gui Widgets OpenGL)
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)

# Where plugins are written in the build tree (and looked for next to the executable).
set(SURFELTEX_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/bin/plugins)

# The static levelset and sfl libraries end up in shared objects here.
foreach(target levelset_base levelset_surfels levelset_numerics levelset_surfelgraph levelset_spheremap
               levelset_texturemap sfl)
  set_property(TARGET ${target} PROPERTY POSITION_INDEPENDENT_CODE ON)
endforeach()

file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host/*.cpp)
list(REMOVE_ITEM viewer_sources ${CMAKE_CURRENT_SOURCE_DIR}/host/main.cpp)
add_library(surfeltex_viewer SHARED ${viewer_sources} ${CMAKE_CURRENT_SOURCE_DIR}/toolplugin.h)
add_library(surfeltex::viewer ALIAS surfeltex_viewer)
target_compile_features(surfeltex_viewer PUBLIC cxx_std_20)
target_include_directories(surfeltex_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                   ${CMAKE_CURRENT_SOURCE_DIR}/host)
target_link_libraries(surfeltex_viewer PUBLIC Qt5::Widgets Qt5::Gui Qt5::OpenGL sfl::sfl levelset::surfels
                                              levelset::texturemap
                                       PRIVATE surfeltex_warnings)
set_target_properties(surfeltex_viewer PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_executable(surfeltex-viewer host/main.cpp)
target_link_libraries(surfeltex-viewer PRIVATE surfeltex::viewer surfeltex_warnings)
set_target_properties(surfeltex-viewer PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  BUILD_RPATH "$ORIGIN"
  INSTALL_RPATH "$ORIGIN/../lib/surfeltex")
set_target_properties(surfeltex_viewer PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS surfeltex-viewer RUNTIME DESTINATION bin)
install(TARGETS surfeltex_viewer LIBRARY DESTINATION lib/surfeltex)

add_subdirectory(texturemap)
