# One folder per program. sfl2text needs libsfl only; surfeltex needs the level-set libraries.
add_subdirectory(sfl2text)
if(TARGET levelset::texturemap)
  add_subdirectory(surfeltex)
endif()
