levelset_add_module(texturemap src/anchors.cpp src/anchors_project.cpp src/map.cpp src/patch_map.cpp src/render.cpp src/stats_json.cpp src/texture_distortion.cpp src/texture_jacobian.cpp src/texture_mapper.cpp src/textures.cpp src/upsample.cpp)
target_link_libraries(levelset_texturemap PUBLIC levelset::spheremap nlohmann_json::nlohmann_json
  PRIVATE surfeltex::openimageio Qhull::qhull_r Eigen3::Eigen)
