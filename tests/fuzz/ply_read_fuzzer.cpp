// libFuzzer target: the PLY import path from memory as surfels::import_cloud takes it -- the
// header's counts checked against the size (check_ply_counts), then, for bytes that pass,
// Assimp's PLY reader and the faces' indices (read_assimp_mesh). A crash, an abort, a
// sanitizer report or an allocation beyond libFuzzer's -rss_limit_mb is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "assimp_mesh.h"
#include "levelset/base/error.h"
#include "ply_counts.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    levelset::surfels::check_ply_counts(bytes, "fuzz.ply");
    (void)levelset::surfels::read_assimp_mesh(bytes, ".ply", "fuzz.ply");
  } catch (const levelset::Error&) {
  }
  return 0;
}
