// libsfl_consumer IN.sfl OUT.sfl: prints a summary, adds texture coordinates and a
// diffuse colour to every surfel set, and writes the result.
#include <sfl/sfl.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: libsfl_consumer IN.sfl OUT.sfl\n");
    return 2;
  }
  try {
    sfl::Scene scene = sfl::read_file(argv[1]);
    std::printf("sets: %zu\n", scene.sets.size());
    std::printf("surfels: %zu\n", scene.total_surfels());
    for (sfl::SurfelSet& set : scene.sets) {
      set.add_property(sfl::Property::TextureUv);
      set.add_property(sfl::Property::DiffuseColor);
      sfl::Resolution& r = set.mutable_default_resolution();
      auto uv = r.mutable_texture_uvs();
      auto color = r.mutable_diffuse_colors();
      auto pos = r.positions();
      for (std::size_t i = 0; i < r.size(); ++i) {
        uv[i] = {pos[i].x, pos[i].y};
        color[i] = {200, 100, 50, 255};
      }
    }
    sfl::write_file(argv[2], scene);
    sfl::Scene back = sfl::read_file(argv[2]);
    std::printf("texture_uv: %s\n",
                back.sets.at(0).default_resolution().has(sfl::Property::TextureUv) ? "yes" : "no");
    return 0;
  } catch (const sfl::Error& e) {
    std::fprintf(stderr, "libsfl_consumer: error: %s\n", e.what());
    return 1;
  }
}
