levelset_add_module(spheremap
  src/automatic_frame.cpp
  src/harmonic_projection.cpp
  src/hierarchical_embedding.cpp
  src/parameterization.cpp
  src/pipeline.cpp
  src/progressive_mesh.cpp
  src/quality.cpp
  src/repair.cpp
  src/tutte_embedding.cpp)
target_link_libraries(levelset_spheremap PUBLIC levelset::numerics levelset::surfelgraph PRIVATE Eigen3::Eigen)
