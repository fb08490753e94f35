// Internal: normal codecs and per-set record decode/encode plans.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "sfl/properties.h"
#include "sfl/scene.h"

namespace sfl::detail {

/// Cubic normal codes (format doc 4.4). bits = 16 or 32.
std::uint32_t encode_cubic(double x, double y, double z, int bits);
/// Decodes a cubic code; returns false for face 7 (decoder error).
bool decode_cubic(std::uint32_t code, int bits, double out[3]);

/// Access to Resolution internals for the reader and writer.
struct ResolutionAccess {
  static std::array<Resolution::Column, 36>& columns(Resolution& r) { return r.columns_; }
  static const std::array<Resolution::Column, 36>& columns(const Resolution& r) {
    return r.columns_;
  }
  static std::vector<std::uint8_t>& raw(Resolution& r) { return r.raw_; }
  static std::vector<std::uint32_t>& normal_codes(Resolution& r) { return r.normal_codes_; }
  static void set_size(Resolution& r, std::size_t n) { r.size_ = n; }
};

/// A compiled record layout: what to decode/encode at which offset.
class RecordPlan {
 public:
  /// `props` and `layout` of a set; fields with unknown bits, unset bits or no data
  /// are skipped. `keep_raw` tells whether some record bytes are not covered.
  RecordPlan(const PropertySet& props, const RecordLayout& layout);

  /// The same plan restricted to `only` (properties it does not decode are ignored);
  /// records are not kept raw.
  RecordPlan subset(std::span<const Property> only) const;

  std::uint32_t record_size() const { return size_; }
  bool keep_raw() const { return keep_raw_; }
  /// The properties decoded (one column each).
  const std::vector<Property>& properties() const { return props_; }
  /// The field end (offset + size) beyond the record size, if any (0 if none).
  struct Overflow {
    Property property;
    std::uint32_t offset;
    std::size_t size;
  };
  const std::vector<Overflow>& overflows() const { return overflows_; }

  /// Prepares `out` (columns for the plan's properties, size n).
  void prepare(Resolution& out, std::size_t n) const;
  /// Decodes n records from `src` into surfels [first, first+n) of `out`. A cubic
  /// normal code that cannot be decoded repeats the normal before it, as the original
  /// library does: surfel first - 1 of `out`, or `before` for surfel 0 of `out` (the
  /// last decodable normal of the records before `src`, see last_normal()).
  void decode(const std::uint8_t* src, std::size_t n, Resolution& out, std::size_t first,
              const Vec3f& before = {}) const;
  /// The last decodable cubic normal among n records at `src`, if the plan decodes
  /// cubic normals and one of them is decodable.
  std::optional<Vec3f> last_normal(const std::uint8_t* src, std::size_t n) const;
  /// True if the plan decodes cubic normals to floats (where decode() may repeat one).
  bool has_cubic_normals() const;
  /// The same plan, but cubic normals only keep their codes (normal_codes()); the float
  /// normal column is left as it is. For the dump, which decodes the codes itself in
  /// double precision.
  RecordPlan codes_only() const;
  /// Encodes surfels [first, first+n) of `in` into `dst` (n * record_size bytes).
  void encode(const Resolution& in, std::size_t first, std::size_t n, std::uint8_t* dst) const;

 private:
  enum class Op : std::uint8_t {
    F32x1, F32x2, F32x3, F32x6, U8, U16x2, U32, Color, NormalIco8, NormalC16, NormalC32
  };
  struct Field {
    Op op;
    Property property;
    std::uint32_t offset;
    std::uint8_t color_bytes;  // Color: 1..4
    ColorModel model;
  };
  std::vector<Field> fields_;
  std::vector<Property> props_;
  std::vector<Overflow> overflows_;
  std::uint32_t size_ = 0;
  bool keep_raw_ = false;
  bool normal_floats_ = true;  ///< cubic normals decoded to floats, not only kept as codes
};

}  // namespace sfl::detail
