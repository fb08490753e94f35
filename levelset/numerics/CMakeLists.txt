levelset_add_module(numerics
  src/close_pairs.cpp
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
# No errno from sqrt and no floating-point traps (neither is used): otherwise the compiler
# keeps branches in the stencil loops and they do not vectorise. Results do not change.
target_compile_options(levelset_numerics PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -fno-trapping-math>)
