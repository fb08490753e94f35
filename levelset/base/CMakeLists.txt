levelset_add_module(base src/atomic_file.cpp src/error.cpp src/parallel.cpp src/spherical.cpp src/view.cpp)
target_link_libraries(levelset_base PUBLIC sfl::sfl glm::glm OpenMP::OpenMP_CXX)
target_compile_definitions(levelset_base PUBLIC GLM_FORCE_XYZW_ONLY)
