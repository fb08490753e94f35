// libFuzzer target: the SFL reader from memory (strict and tolerant/dump paths with
// their warnings, the streaming reader with all and with chosen columns), and write ->
// read of whatever reads. A crash, a sanitizer report, a round trip that does not
// reproduce its bytes or a streamed dump that differs from the scene's is a finding.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "sfl/sfl.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::span<const std::uint8_t> bytes(data, size);
  const std::string dumped = sfl::dump_bytes(bytes);
  std::size_t warned = 0;
  const sfl::ReadOptions options{[&](const sfl::Warning& w) { warned += w.text().size(); }};
  try {
    sfl::Scene scene = sfl::read_memory(bytes, "fuzz", options);
    // A file the strict reader takes dumps alike from its bytes (streamed) and its scene.
    if (sfl::dump(scene) != dumped) __builtin_trap();
    std::vector<std::uint8_t> written = sfl::write_memory(scene);
    sfl::Scene again = sfl::read_memory(written, "rewritten");
    if (sfl::write_memory(again) != written) __builtin_trap();
    (void)sfl::dump(again);
  } catch (const sfl::Error&) {
  }
  try {
    sfl::StreamReader reader(bytes, "fuzz", options);
    sfl::Resolution chunk;
    const sfl::Scene& s = reader.structure();
    const sfl::Property some[] = {sfl::Property::Position, sfl::Property::Normal};
    for (std::size_t i = 0; i < s.sets.size(); ++i)
      for (std::size_t r = 0; r < s.sets[i].resolutions().size(); ++r)
        for (std::size_t first = 0; first < reader.num_surfels(i, r); first += 61) {
          reader.read(i, r, first, 61, chunk);
          reader.read(i, r, first, 37, chunk, some);
        }
  } catch (const sfl::Error&) {
  }
  return 0;
}
