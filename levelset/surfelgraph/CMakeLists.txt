levelset_add_module(surfelgraph src/edge_flips.cpp src/fans.cpp src/surface_check.cpp src/surfel_graph.cpp)
target_link_libraries(levelset_surfelgraph PUBLIC levelset::surfels PRIVATE Eigen3::Eigen)
