# surfeltex: the headless batch converter. Every subcommand is one cmd_<name>.cpp file.
find_package(CLI11 REQUIRED)
# The 2D mode of `surfeltex evolve2d`, a demonstration of the numerics (its tests link it).
add_library(surfeltex_evolve2d STATIC evolve2d/evolution2d.cpp evolve2d/grid2.cpp)
target_include_directories(surfeltex_evolve2d PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(surfeltex_evolve2d PUBLIC levelset::numerics PRIVATE surfeltex_warnings)

# Option parsing, batch runs and progress bars are the program's; every stage is a library call.
file(GLOB surfeltex_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(surfeltex main.cpp batch.cpp options.cpp progress.cpp steps.cpp ${surfeltex_commands})
target_link_libraries(surfeltex PRIVATE CLI11::CLI11 sfl::sfl levelset::texturemap surfeltex_evolve2d
                                        surfeltex_warnings)
target_compile_definitions(surfeltex PRIVATE
  SURFELTEX_DATA_DIR="${SURFELTEX_DATA_DIR}")
install(TARGETS surfeltex RUNTIME DESTINATION bin)
