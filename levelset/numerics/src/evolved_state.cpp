#include "levelset/numerics/evolved_state.h"
#include "levelset/base/error.h"

#include "levelset/base/atomic_file.h"

#include <array>
#include <bit>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <system_error>

namespace levelset::numerics {

namespace {

constexpr char kMagic[8] = {'S', 'L', 'T', 'X', 'E', 'V', 'S', 'T'};
constexpr std::size_t kHeaderSize = 56;
constexpr std::size_t kRecordSize = 9 * 8 + 3 * 4;

// Explicit little-endian encoding, independent of the host.
template <typename T> void put(std::vector<std::uint8_t>& out, T value) {
  using U = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
  const U bits = std::bit_cast<U>(value);
  for (std::size_t i = 0; i < sizeof(U); ++i) out.push_back(std::uint8_t(bits >> (8 * i)));
}

class Reader {
public:
  explicit Reader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  template <typename T> T get(const char* what) {
    using U = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
    if (bytes_.size() - offset_ < sizeof(U))
      throw StateFormatError("evolved state: unexpected end of data at byte " + std::to_string(offset_) +
                             " reading " + what);
    U bits = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i) bits |= U(bytes_[offset_ + i]) << (8 * i);
    offset_ += sizeof(U);
    return std::bit_cast<T>(bits);
  }
  [[nodiscard]] std::size_t offset() const { return offset_; }
  void skip(std::size_t n) { offset_ += n; }

private:
  std::span<const std::uint8_t> bytes_;
  std::size_t offset_ = 0;
};

} // namespace

std::uint64_t input_fingerprint(std::span<const Vec3> positions) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (const Vec3& p : positions)
    for (int a = 0; a < 3; ++a) {
      const auto bits = std::bit_cast<std::uint64_t>(p[a]);
      for (int i = 0; i < 8; ++i) {
        hash ^= (bits >> (8 * i)) & 0xffu;
        hash *= 0x100000001b3ull;
      }
    }
  return hash;
}

EvolvedState state_from_result(const EvolveResult& result, std::uint64_t fingerprint) {
  if (!result.level_set) throw usage_error("evolved state: the result has no level set");
  EvolvedState state;
  state.level_set.emplace(*result.level_set);
  state.surfels = result.surfels;
  state.steps = result.stats.steps;
  state.time = result.stats.time;
  state.input_fingerprint = fingerprint;
  return state;
}

std::vector<std::uint8_t> write_state_memory(const EvolvedState& state) {
  if (!state.level_set) throw usage_error("evolved state: no level set to write");
  std::ostringstream ls_stream(std::ios::binary);
  state.level_set->save(ls_stream);
  const std::string ls_bytes = std::move(ls_stream).str();

  std::vector<std::uint8_t> out;
  out.reserve(kHeaderSize + ls_bytes.size() + kRecordSize * state.surfels.size());
  for (char c : kMagic) out.push_back(std::uint8_t(c));
  put<std::uint32_t>(out, kEvolvedStateVersion);
  put<std::uint32_t>(out, 0);
  put<std::uint64_t>(out, state.surfels.size());
  put<std::int64_t>(out, state.steps);
  put<double>(out, state.time);
  put<std::uint64_t>(out, state.input_fingerprint);
  put<std::uint64_t>(out, ls_bytes.size());
  for (char c : ls_bytes) out.push_back(std::uint8_t(c));
  for (const TrackedSurfel& s : state.surfels) {
    for (const Vec3* v : {&s.original, &s.position, &s.normal})
      for (int a = 0; a < 3; ++a) put<double>(out, (*v)[a]);
    for (int a = 0; a < 3; ++a) put<std::int32_t>(out, s.cell[a]);
  }
  return out;
}

EvolvedState read_state_memory(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kHeaderSize)
    throw StateFormatError("evolved state: " + std::to_string(bytes.size()) + " bytes, shorter than the " +
                           std::to_string(kHeaderSize) + "-byte header");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw StateFormatError("evolved state: bad magic at byte 0 (expected SLTXEVST)");
  Reader in(bytes);
  in.skip(8);
  const auto version = in.get<std::uint32_t>("version");
  if (version != kEvolvedStateVersion)
    throw StateFormatError("evolved state: unsupported version " + std::to_string(version) + " at byte 8");
  (void)in.get<std::uint32_t>("reserved");
  EvolvedState state;
  const auto count = in.get<std::uint64_t>("surfel count");
  state.steps = in.get<std::int64_t>("steps");
  state.time = in.get<double>("time");
  state.input_fingerprint = in.get<std::uint64_t>("fingerprint");
  const auto ls_size = in.get<std::uint64_t>("level-set length");
  // Sizes against the buffer before any allocation (no overflow: each bound divides first).
  const std::size_t body = bytes.size() - kHeaderSize;
  if (ls_size > body) throw StateFormatError("evolved state: level-set length " + std::to_string(ls_size) +
                                             " exceeds the file (byte 48)");
  if (count > (body - ls_size) / kRecordSize || body - ls_size != count * kRecordSize)
    throw StateFormatError("evolved state: " + std::to_string(count) + " surfels and a level set of " +
                           std::to_string(ls_size) + " bytes need " +
                           std::to_string(kHeaderSize) + " + " + std::to_string(ls_size) + " + 84 x " +
                           std::to_string(count) + " bytes, the file has " + std::to_string(bytes.size()));
  if (state.steps < 0 || !std::isfinite(state.time) || state.time < 0.0)
    throw StateFormatError("evolved state: negative step count or bad time (bytes 24-39)");

  {
    const auto* first = reinterpret_cast<const char*>(bytes.data() + kHeaderSize);
    std::istringstream ls_stream(std::string(first, std::size_t(ls_size)), std::ios::binary);
    try {
      state.level_set.emplace(LevelSet::load(ls_stream));
    } catch (const LevelSetFormatError& e) {
      throw StateFormatError(std::string("evolved state: level-set section at byte 56: ") + e.what());
    }
    if (ls_stream.tellg() != std::streampos(std::streamoff(ls_size)))
      throw StateFormatError("evolved state: level-set section at byte 56 is shorter than its length");
  }
  in.skip(std::size_t(ls_size));
  state.surfels.resize(std::size_t(count));
  for (TrackedSurfel& s : state.surfels) {
    for (Vec3* v : {&s.original, &s.position, &s.normal})
      for (int a = 0; a < 3; ++a) (*v)[a] = in.get<double>("surfel record");
    for (int a = 0; a < 3; ++a) s.cell[a] = in.get<std::int32_t>("surfel record");
    for (const Vec3* v : {&s.original, &s.position, &s.normal})
      if (!std::isfinite(v->x) || !std::isfinite(v->y) || !std::isfinite(v->z))
        throw StateFormatError("evolved state: non-finite surfel value before byte " + std::to_string(in.offset()));
  }
  return state;
}

void save_state(const std::filesystem::path& path, const EvolvedState& state) {
  const std::vector<std::uint8_t> bytes = write_state_memory(state);
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

EvolvedState load_state(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw bad_input("cannot open", {.file = path.string()});
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw bad_input("read error", {.file = path.string()});
  try {
    return read_state_memory(bytes);
  } catch (const StateFormatError& e) {
    throw StateFormatError(path.string() + ": " + e.what());
  }
}

void write_tracked_text(std::ostream& out, const std::vector<TrackedSurfel>& surfels,
                        std::span<const double> curvatures) {
  const bool with_k = curvatures.size() == surfels.size() && !surfels.empty();
  out << "# index x y z nx ny nz x0 y0 z0" << (with_k ? " curvature" : "") << "\n";
  char line[512];
  for (std::size_t i = 0; i < surfels.size(); ++i) {
    const TrackedSurfel& s = surfels[i];
    int n = std::snprintf(line, sizeof line, "%zu %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g", i, s.position.x,
                          s.position.y, s.position.z, s.normal.x, s.normal.y, s.normal.z, s.original.x,
                          s.original.y, s.original.z);
    if (with_k && n > 0 && std::size_t(n) < sizeof line)
      n += std::snprintf(line + n, sizeof line - std::size_t(n), " %.9g", curvatures[i]);
    out << line << "\n";
  }
}

} // namespace levelset::numerics
