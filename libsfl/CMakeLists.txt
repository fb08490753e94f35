# Placeholder until libsfl lands: an empty interface target so the tree configures.
add_library(sfl INTERFACE)
add_library(sfl::sfl ALIAS sfl)
target_include_directories(sfl INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
