# libsfl: standalone reader/writer for Pointshop3D SFL files (std only).
file(GLOB sfl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sfl ${sfl_sources})
add_library(sfl::sfl ALIAS sfl)
target_compile_features(sfl PUBLIC cxx_std_20)
target_include_directories(sfl PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sfl PRIVATE $<BUILD_INTERFACE:surfeltex_warnings>)
set_target_properties(sfl PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION}
  EXPORT_NAME sfl)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS sfl EXPORT sflTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/sfl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(sfl_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/sfl)
install(EXPORT sflTargets NAMESPACE sfl:: DESTINATION ${sfl_cmake_dir})
configure_package_config_file(cmake/sflConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sflConfig.cmake INSTALL_DESTINATION ${sfl_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sflConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sflConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/sflConfigVersion.cmake DESTINATION ${sfl_cmake_dir})
configure_file(cmake/sfl.pc.in ${CMAKE_CURRENT_BINARY_DIR}/sfl.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sfl.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
