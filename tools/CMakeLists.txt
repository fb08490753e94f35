# One folder per program; each is optional while the tree grows.
foreach(tool sfl2text surfeltex)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
