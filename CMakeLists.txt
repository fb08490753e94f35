cmake_minimum_required(VERSION 3.20)
project(surfeltex VERSION 0.1.0 LANGUAGES CXX C
        DESCRIPTION "Texture mapping of closed point-based (surfel) models via level sets")

set(SURFELTEX_TOPLEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(SURFELTEX_TOPLEVEL ON)
endif()

# Components. libsfl is always built; everything else can be switched off so a
# part of the tree builds on its own (e.g. a machine without Qt).
option(SURFELTEX_BUILD_LEVELSET "Build the level-set / parameterization library" ON)
option(SURFELTEX_BUILD_TOOLS    "Build the command-line tools (sfl2text, surfeltex)" ON)
option(SURFELTEX_BUILD_PLUGIN   "Build the Qt5 viewer and its plugins" ON)
# The Python module (pybind11): on by default and then required, so a build that cannot make
# it fails instead of skipping its tests.
option(SURFELTEX_BUILD_PYTHON   "Build the Python module surfeltex (needs pybind11, Python 3 headers)" ON)
option(SURFELTEX_BUILD_TESTS    "Build the test suite" ${SURFELTEX_TOPLEVEL})
option(SURFELTEX_BUILD_BENCH    "Build the benchmarks" ${SURFELTEX_TOPLEVEL})
option(SURFELTEX_BUILD_FUZZ     "Build libFuzzer targets (clang only)" OFF)
option(SURFELTEX_SANITIZE       "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SURFELTEX_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)
if(SURFELTEX_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON) # the static libraries go into the module
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(SurfeltexWarnings)
include(SurfeltexSanitizers)
if(SURFELTEX_BUILD_FUZZ)
  # Coverage instrumentation and the sanitizers for every library, so the fuzzers in tests/fuzz
  # run the code the programs run.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# What the tests read (golden SFL files, small models, textures; tests/data/README.md) and
# what the demo reads (data/README.md): both inside the repository.
set(SURFELTEX_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/tests/data")
set(SURFELTEX_DATA_DIR "${PROJECT_SOURCE_DIR}/data")

add_subdirectory(libsfl)
if(SURFELTEX_BUILD_LEVELSET)
  add_subdirectory(levelset)
endif()
if(SURFELTEX_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(SURFELTEX_BUILD_PLUGIN AND SURFELTEX_BUILD_LEVELSET)
  add_subdirectory(plugin)
endif()
if(SURFELTEX_BUILD_TESTS OR SURFELTEX_BUILD_BENCH OR SURFELTEX_BUILD_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()
