# GUI tests of surfeltex-viewer and the texture-mapping plug-in (QTest). They need a
# display with OpenGL 3.3: CI runs ctest under xvfb-run (Mesa llvmpipe).
if(NOT TARGET surfeltex::viewer)
  return()
endif()
find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
set(CMAKE_AUTOMOC ON)

function(surfeltex_gui_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE surfeltex::viewer Qt5::Test surfeltex_warnings)
  target_compile_definitions(${name} PRIVATE
    SURFELTEX_DATA_DIR="${SURFELTEX_DATA_DIR}"
    SURFELTEX_PLUGIN_DIR="${CMAKE_BINARY_DIR}/bin/plugins"
    SURFELTEX_VIEWER_EXE="$<TARGET_FILE:surfeltex-viewer>")
  add_test(NAME plugin_${name} COMMAND ${name})
  # Mesa keeps driver allocations until exit: leak checking is off for GUI tests only.
  set_tests_properties(plugin_${name} PROPERTIES LABELS plugin TIMEOUT 300
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0;QT_LOGGING_RULES=qt.qpa.*=false")
  add_dependencies(${name} surfeltex-viewer)
endfunction()

surfeltex_gui_test(viewer_test viewer_test.cpp)
surfeltex_gui_test(splat_test splat_test.cpp)
add_dependencies(viewer_test surfeltex_texturemap)
surfeltex_gui_test(texturemap_test texturemap_test.cpp)
# The test writes TIFF, EXR and WebP images with OpenImageIO.
target_link_libraries(texturemap_test PRIVATE surfeltex_texturemap_core surfeltex::openimageio)
add_dependencies(texturemap_test surfeltex_texturemap)
# Compare with the CLI's output when it is built.
if(TARGET surfeltex)
  target_compile_definitions(texturemap_test PRIVATE SURFELTEX_CLI_EXE="$<TARGET_FILE:surfeltex>")
  add_dependencies(texturemap_test surfeltex)
endif()
# The viewer, the tools' model loader and the CLI's evolve / parameterize / map read a scaled,
# rotated SFL as the same surfels.
if(TARGET surfeltex)
  find_package(nlohmann_json REQUIRED)
  surfeltex_gui_test(entry_points_test entry_points_test.cpp)
  target_link_libraries(entry_points_test PRIVATE surfeltex_texturemap_core levelset::numerics surfeltex_test_support
                                                  nlohmann_json::nlohmann_json)
  target_compile_definitions(entry_points_test PRIVATE SURFELTEX_CLI_EXE="$<TARGET_FILE:surfeltex>")
  add_dependencies(entry_points_test surfeltex)
endif()
