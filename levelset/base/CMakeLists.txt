levelset_add_module(base src/parallel.cpp)
target_link_libraries(levelset_base PUBLIC glm::glm OpenMP::OpenMP_CXX)
target_compile_definitions(levelset_base PUBLIC GLM_FORCE_XYZW_ONLY)
