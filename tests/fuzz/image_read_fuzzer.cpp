// libFuzzer target: a texture image as TextureSet::load reads it -- the input gate, the
// header's size against the texel budget, the whole image decoded, then a lookup -- from a
// temporary file holding the bytes (OpenImageIO picks the format from the contents). The
// budget is small so a header declaring a large image is refused, as it must be, before
// any pixel is read; a crash or a sanitizer report is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "levelset/base/error.h"
#include "levelset/texturemap/textures.h"

namespace tx = levelset::texturemap;

namespace {

const std::string& scratch_file() {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("surfeltex_image_fuzz_" + std::to_string(::getpid()) + ".img"))
          .string();
  return path;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = scratch_file();
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    const bool written = std::fwrite(data, 1, size, f) == size;
    if (std::fclose(f) != 0 || !written) return 0;
  } else {
    return 0;
  }
  tx::TextureOptions options;
  options.max_texels = std::uint64_t(1) << 20;
  tx::TextureSet textures(options);
  try {
    textures.load(0, path);
    (void)textures.sample(0, {0.25, 0.75}, {0.01, 0.01});
  } catch (const levelset::Error&) {
  }
  return 0;
}
