# The Python module `surfeltex` (pybind11) over the level-set libraries: docs/python.md.
# Debian's interpreter (which has python3-numpy and python3-pytest, scripts/install-deps.sh)
# before any other one on the PATH; pybind11 builds for the Python3 found here.
if(NOT DEFINED Python3_ROOT_DIR AND EXISTS /usr/bin/python3)
  set(Python3_ROOT_DIR /usr)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)
pybind11_add_module(surfeltex_python MODULE surfeltex_module.cpp)
set_target_properties(surfeltex_python PROPERTIES OUTPUT_NAME surfeltex
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(surfeltex_python PRIVATE levelset::texturemap levelset::spheremap levelset::surfels
                                               nlohmann_json::nlohmann_json surfeltex_warnings)
# Where the tests (tests/python) find the module, and the interpreter it is built for.
set(SURFELTEX_PYTHON_MODULE_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "folder of the built surfeltex module")
set(SURFELTEX_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "the interpreter of the surfeltex module")
# `cmake --install` puts it where the Debian interpreter looks (PREFIX/lib/python3.X/dist-packages).
install(TARGETS surfeltex_python
        LIBRARY DESTINATION lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
