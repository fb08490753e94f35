// Internal helpers shared by the libsfl sources: big-endian access, tag ids, type sizes.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace sfl::detail {

inline std::uint16_t load_be16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}
inline std::uint32_t load_be32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap32(v);
  return v;
}
inline float load_bef(const std::uint8_t* p) { return std::bit_cast<float>(load_be32(p)); }
inline double load_bed(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap64(v);
  return std::bit_cast<double>(v);
}
inline void store_be16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
inline void store_be32(std::uint8_t* p, std::uint32_t v) {
  if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap32(v);
  std::memcpy(p, &v, 4);
}
inline void store_bef(std::uint8_t* p, float f) { store_be32(p, std::bit_cast<std::uint32_t>(f)); }

// GFF value types.
enum Type : std::uint16_t {
  kUInt8 = 0, kInt8 = 1, kUInt16 = 2, kInt16 = 3, kUInt32 = 4, kInt32 = 5, kFloat = 6,
  kDouble = 7, kAscii = 8, kApplication = 9, kLdb = 10, kOffset = 11, k2Offset = 12,
};
/// Element size of a type code, 0 for unknown codes.
inline std::size_t type_size(std::uint16_t t) {
  static constexpr std::uint8_t sizes[] = {1, 1, 2, 2, 4, 4, 4, 8, 1, 1, 1, 4, 8};
  return t < 13 ? sizes[t] : 0;
}

// Tag ids.
enum Tag : std::uint16_t {
  kUplink = 0, kLink = 1, kDownlink = 2, kNumChildren = 3,
  kTitle = 0x0100, kAuthor = 0x0101, kApplicationTag = 0x0102, kDescription = 0x0103,
  kVersion = 0x0104, kDate = 0x0105, kRightVec = 0x0110, kUpVec = 0x0111, kBackVec = 0x0112,
  kDefaultUnits = 0x0113, kSceneCamera = 0x0115, kBoundingBox = 0x0118, kSetListIdx = 0x0120,
  kNumSurfelSets = 0x0130,
  kNumResolutions = 0x0140, kRes0Idx = 0x0141, kFormatVersion = 0x0150, kSurfelSize = 0x0151,
  kProperties = 0x0152, kPropIndices = 0x0153, kPropOffsets = 0x0154, kSetUnits = 0x0160,
  kTransform = 0x0161, kIdentifier = 0x0162, kMarkerIdx = 0x0163, kMarkerU = 0x0164,
  kMarkerV = 0x0165, kFeatureRels = 0x0166,
  kNumSurfels = 0x0170, kRslData = 0x0171,
};

inline constexpr std::size_t kEntrySize = 12;
inline constexpr std::size_t kHeaderSize = 20;
inline constexpr std::uint32_t kMaxChildSlots = 1024;

}  // namespace sfl::detail

namespace sfl {
class Error;
class Resolution;
}

namespace sfl::detail {
/// True for bits 0-35 that name a property with data (not codes or unused bits).
bool is_known_property_bit(unsigned bit);
/// The Error for a std::bad_alloc while reading `file` of `size` bytes.
Error out_of_memory(const std::string& file, std::uint64_t size);
}  // namespace sfl::detail
