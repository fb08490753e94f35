find_package(assimp REQUIRED)
levelset_add_module(surfels
  src/assimp_mesh.cpp
  src/cloud.cpp
  src/file_gate.cpp
  src/import.cpp
  src/mesh.cpp
  src/model.cpp
  src/neighbor_query.cpp
  src/ply_counts.cpp
  src/ply_reader.cpp
  src/ply_writer.cpp
  src/sfl_bridge.cpp
  src/surfel_table.cpp
  src/xyzn.cpp)
target_link_libraries(levelset_surfels PUBLIC levelset::base sfl::sfl PRIVATE nanoflann::nanoflann assimp::assimp)
