# CLI tests, one folder per program (tests/tools/sfl2text, tests/tools/surfeltex).
foreach(tool sfl2text surfeltex)
  if(TARGET ${tool})
    add_subdirectory(${tool})
  endif()
endforeach()
