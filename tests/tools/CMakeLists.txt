# CLI tests, one folder per program (tests/tools/sfl2text, tests/tools/surfeltex).
foreach(tool sfl2text surfeltex)
  if(TARGET ${tool} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
