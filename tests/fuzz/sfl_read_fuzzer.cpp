// libFuzzer target: the SFL reader from memory (strict and tolerant/dump paths, the
// streaming reader), and write -> read of whatever reads. A crash, a sanitizer report
// or a round trip that does not reproduce its bytes is a finding.
#include <cstddef>
#include <cstdint>
#include <span>

#include "sfl/sfl.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::span<const std::uint8_t> bytes(data, size);
  (void)sfl::dump_bytes(bytes);
  try {
    sfl::Scene scene = sfl::read_memory(bytes, "fuzz");
    std::vector<std::uint8_t> written = sfl::write_memory(scene);
    sfl::Scene again = sfl::read_memory(written, "rewritten");
    if (sfl::write_memory(again) != written) __builtin_trap();
    (void)sfl::dump(again);
  } catch (const sfl::Error&) {
  }
  try {
    sfl::StreamReader reader(bytes, "fuzz");
    sfl::Resolution chunk;
    const sfl::Scene& s = reader.structure();
    for (std::size_t i = 0; i < s.sets.size(); ++i)
      for (std::size_t r = 0; r < s.sets[i].resolutions().size(); ++r)
        for (std::size_t first = 0; first < reader.num_surfels(i, r); first += 61)
          reader.read(i, r, first, 61, chunk);
  } catch (const sfl::Error&) {
  }
  return 0;
}
