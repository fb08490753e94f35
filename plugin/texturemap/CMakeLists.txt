# The texture-mapping plug-in: levelset::texturemap, the library `surfeltex` uses.
#  surfeltex_texturemap_core  shared library: model, undo commands, widgets (tests link it)
#  surfeltex_texturemap       MODULE: the plug-in object, written to bin/plugins
find_package(Qt5 5.15 REQUIRED COMPONENTS Concurrent)

add_library(surfeltex_texturemap_core SHARED
  texturemapmodel.cpp anchorcommands.cpp anchortablemodel.cpp
  textureview.cpp texturemapdock.cpp texturepreview.cpp optionspanel.cpp)
target_include_directories(surfeltex_texturemap_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(surfeltex_texturemap_core
  PUBLIC surfeltex::viewer levelset::texturemap sfl::sfl Qt5::Widgets Qt5::Concurrent
  PRIVATE surfeltex_warnings)
set_target_properties(surfeltex_texturemap_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  INSTALL_RPATH "$ORIGIN")

add_library(surfeltex_texturemap MODULE texturemapplugin.cpp texturemap.json)
target_link_libraries(surfeltex_texturemap PRIVATE surfeltex_texturemap_core surfeltex_warnings)
set_target_properties(surfeltex_texturemap PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${SURFELTEX_PLUGIN_OUTPUT_DIR}
  PREFIX "lib"
  INSTALL_RPATH "$ORIGIN/..")
install(TARGETS surfeltex_texturemap_core LIBRARY DESTINATION lib/surfeltex)
install(TARGETS surfeltex_texturemap LIBRARY DESTINATION lib/surfeltex/plugins)
add_dependencies(surfeltex-viewer surfeltex_texturemap)
