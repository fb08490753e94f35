/// @file properties.h
/// @brief Surfel property bits, normal compression, colour models, record layout.
///
/// Bit numbers and storage types follow docs `sfl-format.md`, section 4.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

namespace sfl {

/// A surfel property: the bit number of SURFEL_SET_PROPERTIES.
enum class Property : std::uint8_t {
  Position = 0,             ///< 3 x f32, Vec3f
  Normal = 1,               ///< Vec3f, stored per NormalCompression
  Radius = 4,               ///< f32
  Weight = 5,               ///< f32
  SamplingDensity = 6,      ///< 3 x f32, Vec3f
  TextureUv = 7,            ///< 2 x f32, Vec2f
  AmbientColor = 8,         ///< colour model bytes, Rgba8
  AmbientCoeff = 9,         ///< u8
  DiffuseColor = 10,        ///< colour model bytes, Rgba8
  DiffuseCoeff = 11,        ///< u8
  SpecularColor = 12,       ///< colour model bytes, Rgba8
  SpecularCoeff = 13,       ///< u8
  Shininess = 14,           ///< u8
  TangentAxes = 24,         ///< 6 x f32, TangentAxes
  Flags = 27,               ///< u32
  Isovalue = 28,            ///< f32
  OriginCell = 29,          ///< u32
  CameraDepth = 30,         ///< f32
  CameraId = 31,            ///< u8
  CameraXy = 32,            ///< 2 x u16, Vec2u16
  NormalInfoRayOne = 33,    ///< 3 x f32, Vec3f (never laid out by the original library)
  NormalInfoRayTwo = 34,    ///< 3 x f32, Vec3f (never laid out by the original library)
  NormalInfoThetaPhi = 35,  ///< 2 x f32, Vec2f
};

/// All properties with data, in bit order.
inline constexpr std::array<Property, 23> kAllProperties = {
    Property::Position,      Property::Normal,         Property::Radius,
    Property::Weight,        Property::SamplingDensity, Property::TextureUv,
    Property::AmbientColor,  Property::AmbientCoeff,   Property::DiffuseColor,
    Property::DiffuseCoeff,  Property::SpecularColor,  Property::SpecularCoeff,
    Property::Shininess,     Property::TangentAxes,    Property::Flags,
    Property::Isovalue,      Property::OriginCell,     Property::CameraDepth,
    Property::CameraId,      Property::CameraXy,       Property::NormalInfoRayOne,
    Property::NormalInfoRayTwo, Property::NormalInfoThetaPhi};

/// Normal compression code (bits 2-3 of property word 0).
enum class NormalCompression : std::uint8_t { None = 0, Icosahedral8 = 1, Cubic16 = 2, Cubic32 = 3 };

/// Colour model (bits 16-20 of property word 0); Unsupported = any other code.
enum class ColorModel : std::uint8_t { None, L, LA, Rgb, Rgba, Yuv, Yuva, Unsupported };

/// Element type of a property column, for the generic accessor.
enum class ScalarType : std::uint8_t { Float32, UInt8, UInt16, UInt32 };

/// Upper-case name as in the format doc ("POSITION", "DIFFUSE_COLOR", ...).
std::string_view property_name(Property p);
/// Lower-case name ("position", "diffuse_color", ...), as sfl2text --columns uses.
std::string_view property_key(Property p);
/// Parses a lower- or upper-case name; std::nullopt if unknown.
std::optional<Property> property_from_name(std::string_view name);
/// Number of scalar components of a property in the API (Position: 3, Radius: 1, colours: 4 ...).
std::size_t property_components(Property p);
/// Scalar type of a property's components in the API.
ScalarType property_scalar_type(Property p);

std::string_view normal_compression_name(NormalCompression c);  ///< "NONE", "CUBIC_16", ...
std::string_view color_model_name(ColorModel m);                ///< "NONE", "L", "RGB", ...
/// Number of stored bytes per colour of a model (L: 1, RGBA: 4, None/Unsupported: 0).
std::size_t color_model_bytes(ColorModel m);

/// The property bit vector of a surfel set (SURFEL_SET_PROPERTIES), including the
/// normal-compression and colour-model codes and any unknown bits (kept verbatim).
class PropertySet {
 public:
  PropertySet() = default;
  /// From the stored words (word 0 = bits 0-31, ...).
  explicit PropertySet(std::vector<std::uint32_t> words);
  /// Convenience: the given properties, normal compression and colour model.
  PropertySet(std::initializer_list<Property> props,
              NormalCompression normal = NormalCompression::None,
              ColorModel colors = ColorModel::None);

  /// True if the bit is set (for colours: regardless of the colour model).
  bool has(Property p) const;
  /// True if the bit is set and the property has data in a record (colours need a
  /// supported colour model; Normal with any compression).
  bool stores(Property p) const;
  void add(Property p);
  void remove(Property p);

  NormalCompression normal_compression() const;
  void set_normal_compression(NormalCompression c);
  ColorModel color_model() const;
  /// Sets a supported colour model (not Unsupported).
  void set_color_model(ColorModel m);

  /// Raw words; at least one word. Trailing words are kept as stored.
  const std::vector<std::uint32_t>& words() const { return words_; }
  bool test_bit(unsigned bit) const;
  void set_bit(unsigned bit, bool on);

  /// Stored size in bytes of one property field under this set (0 if not stored).
  std::size_t field_size(Property p) const;

  friend bool operator==(const PropertySet&, const PropertySet&) = default;

 private:
  std::vector<std::uint32_t> words_{0};
};

/// Encodes a normal with a compression (format doc 4.4), in double precision like
/// the original library. Cubic16 codes use the low 16 bits; Icosahedral8 is not
/// implemented by the format's only encoder and gives 0xFF; None throws.
std::uint32_t encode_normal(NormalCompression c, double x, double y, double z);
/// Decodes a normal code in double precision. Cubic face 7 (invalid) and
/// Icosahedral8 give std::nullopt; the zero code gives (0, 0, 0).
std::optional<std::array<double, 3>> decode_normal(NormalCompression c, std::uint32_t code);

/// One field of a record: property bit and byte offset inside the record.
struct FieldLayout {
  unsigned bit = 0;          ///< property bit number (may be unknown to libsfl)
  std::uint32_t offset = 0;  ///< byte offset inside the record
  friend bool operator==(const FieldLayout&, const FieldLayout&) = default;
};

/// Byte layout of one surfel record: SURFEL_SIZE, PROP_INDICES, PROP_OFFSETS.
struct RecordLayout {
  std::uint32_t surfel_size = 0;
  std::vector<FieldLayout> fields;  ///< ascending bit order, as PROP_INDICES
  /// False when the file had no PROP_INDICES/PROP_OFFSETS (layout was computed).
  bool explicit_offsets = true;
  friend bool operator==(const RecordLayout&, const RecordLayout&) = default;
};

/// The layout the original writer computes (format doc 4.3): class 8, 4, 2, 1 order.
/// With `original_ray_defect` the NORMAL_INFO_RAY fields get offset 0 and no size,
/// as the original library does (used when a file has no PROP_INDICES); otherwise
/// they are laid out as normal 12-byte class-4 fields (what libsfl writes).
RecordLayout compute_layout(const PropertySet& props, bool original_ray_defect = false);

}  // namespace sfl
