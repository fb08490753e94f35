# surfeltex: the headless batch converter. Every subcommand is one cmd_<name>.cpp file.
find_package(CLI11 REQUIRED)
file(GLOB surfeltex_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp
                                               ${CMAKE_CURRENT_SOURCE_DIR}/support_*.cpp)
add_executable(surfeltex main.cpp ${surfeltex_commands})
target_link_libraries(surfeltex PRIVATE CLI11::CLI11 sfl::sfl levelset::numerics surfeltex_warnings)
include(SurfeltexOpenImageIO)
target_link_libraries(surfeltex PRIVATE surfeltex::openimageio)
if(TARGET levelset::mapping)
  target_link_libraries(surfeltex PRIVATE levelset::mapping)
endif()
find_package(nlohmann_json REQUIRED)
find_package(assimp REQUIRED)
target_link_libraries(surfeltex PRIVATE assimp::assimp)
target_link_libraries(surfeltex PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(surfeltex PRIVATE
  SURFELTEX_DATA_DIR="${SURFELTEX_DATA_DIR}")
install(TARGETS surfeltex RUNTIME DESTINATION bin)
