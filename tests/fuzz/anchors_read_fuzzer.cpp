// libFuzzer target: the anchor JSON reader (levelset::texturemap::parse_anchors), and for a
// file it accepts, writing it back and reading that again, which must give the same anchors.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "levelset/base/error.h"
#include "levelset/texturemap/anchors.h"

namespace tx = levelset::texturemap;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  tx::AnchorSet anchors;
  try {
    anchors = tx::parse_anchors(text, "fuzz.json");
  } catch (const levelset::Error&) {
    return 0;
  }
  const tx::AnchorSet again = tx::parse_anchors(tx::anchors_to_json(anchors), "rewritten.json");
  if (again.anchors.size() != anchors.anchors.size()) __builtin_trap();
  for (std::size_t i = 0; i < anchors.anchors.size(); ++i) {
    const tx::Anchor &a = anchors.anchors[i], &b = again.anchors[i];
    if (a.surfel != b.surfel || a.position != b.position || a.texture != b.texture || a.uv != b.uv) __builtin_trap();
  }
  return 0;
}
