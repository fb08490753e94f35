levelset_add_module(numerics
  src/curvature_extension.cpp
  src/diagnostics.cpp
  src/evolution.cpp
  src/evolve_pipeline.cpp
  src/evolved_state.cpp
  src/grid_bounds.cpp
  src/level_set.cpp
  src/reinitialize.cpp
  src/surfel_sdf.cpp
  src/surfel_tracker.cpp
  src/topology.cpp)
target_link_libraries(levelset_numerics PUBLIC levelset::surfels)
