# sfl2text (SFL -> text: columns, info, canonical dump, JSON) and text2sfl (xyzn text -> SFL).
include(GNUInstallDirs)
find_package(CLI11 REQUIRED)

add_library(sfl2text_support STATIC text_output.cpp)
target_link_libraries(sfl2text_support PUBLIC sfl::sfl PRIVATE surfeltex_warnings)

add_executable(sfl2text sfl2text.cpp json_output.cpp)
target_link_libraries(sfl2text PRIVATE sfl2text_support sfl::sfl CLI11::CLI11 surfeltex_warnings)

add_executable(text2sfl text2sfl.cpp)
target_link_libraries(text2sfl PRIVATE sfl2text_support sfl::sfl CLI11::CLI11 surfeltex_warnings)

install(TARGETS sfl2text text2sfl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
