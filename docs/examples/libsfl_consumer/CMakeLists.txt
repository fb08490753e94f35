# A tiny program using the installed libsfl package.
cmake_minimum_required(VERSION 3.20)
project(libsfl_consumer LANGUAGES CXX)
find_package(sfl CONFIG REQUIRED)
add_executable(libsfl_consumer main.cpp)
target_link_libraries(libsfl_consumer PRIVATE sfl::sfl)
