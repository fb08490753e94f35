levelset_add_module(surfels src/neighbor_query.cpp)
target_link_libraries(levelset_surfels PUBLIC levelset::base PRIVATE nanoflann::nanoflann)
