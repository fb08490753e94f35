# OpenImageIO through pkg-config: Debian bookworm's OpenImageIOConfig.cmake lists
# /usr/include/opencv4 as an include path without depending on OpenCV, which breaks
# the generate step. The pkg-config file is correct. Provides surfeltex::openimageio.
if(NOT TARGET surfeltex::openimageio)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(SURFELTEX_OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
  add_library(surfeltex_openimageio INTERFACE)
  target_link_libraries(surfeltex_openimageio INTERFACE PkgConfig::SURFELTEX_OIIO)
  add_library(surfeltex::openimageio ALIAS surfeltex_openimageio)
endif()
