# One folder per program. sfl2text needs libsfl only; surfeltex and the Python module need the
# level-set libraries.
add_subdirectory(sfl2text)
if(TARGET levelset::texturemap)
  add_subdirectory(surfeltex)
  if(SURFELTEX_BUILD_PYTHON)
    add_subdirectory(python)
  endif()
endif()
