/// @file scene.h
/// @brief In-memory SFL scene with value semantics: Scene -> SurfelSet -> Resolution.
///
/// Surfel data is stored column by column (struct of arrays): the positions of a
/// resolution are one contiguous std::vector<Vec3f>, and so on for every property.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "sfl/properties.h"

namespace sfl {

namespace detail {
struct ResolutionAccess;
}

struct Vec2f {
  float x = 0, y = 0;
  friend bool operator==(const Vec2f&, const Vec2f&) = default;
};
struct Vec3f {
  float x = 0, y = 0, z = 0;
  friend bool operator==(const Vec3f&, const Vec3f&) = default;
};
struct Vec2u16 {
  std::uint16_t x = 0, y = 0;
  friend bool operator==(const Vec2u16&, const Vec2u16&) = default;
};
/// A colour as four bytes. The channels hold the stored colour model's bytes in
/// stored order, without conversion: RGB(A) -> r g b (a); YUV(A) -> Y U V (A) in r g b (a);
/// L(A) -> L copied to r, g and b (A). Alpha is 255 when the model has none.
/// On write, L models store r.
struct Rgba8 {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  friend bool operator==(const Rgba8&, const Rgba8&) = default;
};
/// TANGENT_AXES: two splat axes.
struct TangentAxes {
  Vec3f one, two;
  friend bool operator==(const TangentAxes&, const TangentAxes&) = default;
};
/// Row-major 4x4 matrix: element r*4+c is row r, column c; translation in 3, 7, 11.
using Mat4f = std::array<float, 16>;
inline constexpr Mat4f kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

/// BOUNDING_BOX: x1 y1 z1 x2 y2 z2.
struct BoundingBox {
  Vec3f min, max;
  friend bool operator==(const BoundingBox&, const BoundingBox&) = default;
};

/// A directory entry libsfl does not interpret, kept so that it survives a
/// read -> write round trip byte for byte.
struct UnknownEntry {
  std::uint16_t tag = 0;
  std::uint16_t type = 0;   ///< GFF value type code
  std::uint32_t count = 0;  ///< element count as stored
  /// True if the value field held an offset to `data`; false if `data` is the
  /// 4 inline value bytes (types that fit, 2OFFSET, and unknown type codes).
  bool out_of_line = false;
  std::vector<std::uint8_t> data;  ///< the value bytes as stored (big-endian)
  friend bool operator==(const UnknownEntry&, const UnknownEntry&) = default;
};

/// Order of the entries of a directory as read from a file (tag ids; unknown
/// entries appear as their tag and are matched to the unknown list in order).
/// Writers reproduce this order; fields that are not listed follow in the
/// library's default order. Empty for scenes built in memory.
struct EntryOrder {
  std::vector<std::uint16_t> tags;
  std::vector<UnknownEntry> unknown;
  friend bool operator==(const EntryOrder&, const EntryOrder&) = default;
};

/// Main header (root directory). Absent optional = tag not in the file.
struct Header {
  std::optional<std::string> title, author, application, description;
  std::optional<std::uint32_t> version;
  std::optional<std::string> date;
  std::optional<Vec3f> right_vector;  ///< default 1 0 0
  std::optional<Vec3f> up_vector;     ///< default 0 1 0
  std::optional<Vec3f> back_vector;   ///< default 0 0 1
  std::optional<float> default_units; ///< default 1
  std::optional<Mat4f> scene_camera_transform;  ///< default identity
  std::optional<BoundingBox> bounding_box;      ///< world coordinates
  EntryOrder entries;       ///< root directory order + unknown entries
  EntryOrder list_entries;  ///< surfel-set list directory order + unknown entries

  Vec3f right() const { return right_vector.value_or(Vec3f{1, 0, 0}); }
  Vec3f up() const { return up_vector.value_or(Vec3f{0, 1, 0}); }
  Vec3f back() const { return back_vector.value_or(Vec3f{0, 0, 1}); }
  float units() const { return default_units.value_or(1.0f); }
  Mat4f camera() const { return scene_camera_transform.value_or(kIdentity); }
  friend bool operator==(const Header&, const Header&) = default;
};

/// A marker: surfel index plus (u, v).
struct Marker {
  std::uint32_t surfel = 0;
  float u = 0, v = 0;
  friend bool operator==(const Marker&, const Marker&) = default;
};
/// An experimental feature relation (from, to) between surfel indices.
struct FeatureRelation {
  std::uint32_t from = 0, to = 0;
  friend bool operator==(const FeatureRelation&, const FeatureRelation&) = default;
};

/// Type-erased read-only view of one property column (generic accessor).
struct ColumnView {
  Property property{};
  ScalarType type = ScalarType::Float32;
  std::size_t components = 0;  ///< scalars per surfel
  std::size_t size = 0;        ///< surfels
  const void* data = nullptr;  ///< size * components scalars of `type`, contiguous
  /// Component c of surfel i converted to double.
  double get(std::size_t i, std::size_t c) const;
};

/// One resolution (level of detail) of a surfel set: N surfels, one column per
/// stored property. Default values of new surfels: 0 for numbers, alpha 255.
class Resolution {
 public:
  Resolution() = default;
  /// Columns for every property `props` stores, `n` surfels with default values.
  explicit Resolution(const PropertySet& props, std::size_t n = 0);

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// Resizes every column (new surfels get default values).
  void resize(std::size_t n);
  /// True if the resolution has a column for p.
  bool has(Property p) const;
  /// Adds a column for p with default values (no-op if present).
  void add_column(Property p);
  void remove_column(Property p);
  /// The properties this resolution has columns for.
  std::vector<Property> columns() const;

  // Typed accessors. Read-only ones return an empty span when the column is absent;
  // mutable ones throw sfl::Error when it is absent.
  std::span<const Vec3f> positions() const;
  std::span<Vec3f> mutable_positions();
  /// Decoded normals (float xyz, whatever the stored compression).
  std::span<const Vec3f> normals() const;
  /// Mutable normals; compressed files are re-encoded from these on write.
  std::span<Vec3f> mutable_normals();
  std::span<const float> radii() const;
  std::span<float> mutable_radii();
  std::span<const Rgba8> diffuse_colors() const;
  std::span<Rgba8> mutable_diffuse_colors();
  std::span<const Rgba8> ambient_colors() const;
  std::span<Rgba8> mutable_ambient_colors();
  std::span<const Rgba8> specular_colors() const;
  std::span<Rgba8> mutable_specular_colors();
  std::span<const Vec2f> texture_uvs() const;
  std::span<Vec2f> mutable_texture_uvs();
  std::span<const std::uint32_t> flags() const;
  std::span<std::uint32_t> mutable_flags();
  std::span<const TangentAxes> tangent_axes() const;
  std::span<TangentAxes> mutable_tangent_axes();
  std::span<const Vec2u16> camera_xy() const;
  std::span<Vec2u16> mutable_camera_xy();

  /// Generic typed access for any property whose API type is T:
  /// float (Radius, Weight, Isovalue, CameraDepth), Vec2f (TextureUv, NormalInfoThetaPhi),
  /// Vec3f (Position, Normal, SamplingDensity, rays), Rgba8 (colours),
  /// std::uint8_t (coefficients, Shininess, CameraId), std::uint32_t (Flags, OriginCell),
  /// TangentAxes, Vec2u16 (CameraXy). Throws sfl::Error on a type mismatch.
  template <class T>
  std::span<const T> column(Property p) const;
  template <class T>
  std::span<T> mutable_column(Property p);

  /// Type-erased view (empty view with size 0 if absent).
  ColumnView view(Property p) const;
  /// Component c of surfel i as double; the property's default if the column is absent.
  double value(Property p, std::size_t i, std::size_t c = 0) const;
  /// Sets component c of surfel i (converted/clamped to the stored type). Throws if absent.
  void set_value(Property p, std::size_t i, std::size_t c, double v);

  /// Raw records as read, kept only when the record has bytes no known property
  /// covers (padding, unknown properties), so they survive a round trip. Empty otherwise.
  const std::vector<std::uint8_t>& raw_records() const { return raw_; }
  /// Stored normal codes of a compressed-normal column as read (cleared by mutable_normals()).
  const std::vector<std::uint32_t>& normal_codes() const { return normal_codes_; }
  /// Sets compressed normal codes directly (one per surfel, see encode_normal()); the
  /// float normals become their decoded values. Written as given when the set's normal
  /// compression is c. Throws if there is no normal column or the size is wrong.
  void set_normal_codes(NormalCompression c, std::vector<std::uint32_t> codes);

  EntryOrder entries;  ///< resolution directory order + unknown entries

  friend bool operator==(const Resolution&, const Resolution&) = default;

  /// Column storage (one alternative per API element type).
  using Column = std::variant<std::monostate, std::vector<float>, std::vector<Vec2f>,
                              std::vector<Vec3f>, std::vector<Rgba8>, std::vector<std::uint8_t>,
                              std::vector<std::uint32_t>, std::vector<TangentAxes>,
                              std::vector<Vec2u16>>;

 private:
  friend struct detail::ResolutionAccess;
  std::size_t size_ = 0;
  std::array<Column, 36> columns_{};
  std::vector<std::uint8_t> raw_;
  std::vector<std::uint32_t> normal_codes_;
};

/// A surfel set: identifier, transform, property set and resolutions.
class SurfelSet {
 public:
  SurfelSet() = default;
  /// A set storing `props`, with one resolution of `n` surfels (default values).
  explicit SurfelSet(const PropertySet& props, std::size_t n = 0);

  std::optional<std::string> identifier;  ///< absent: reads as "surfelSet%02d"
  std::optional<Mat4f> transform;         ///< object->world, row-major; default identity
  std::optional<float> units;             ///< SURFEL_SET_UNITS (ignored by the original reader)
  std::optional<BoundingBox> bounding_box;  ///< object coordinates
  std::optional<std::uint32_t> res0_index;  ///< default: num resolutions - 1
  std::uint32_t format_version = 1;
  std::vector<Marker> markers;
  std::vector<FeatureRelation> feature_relations;
  EntryOrder entries;  ///< set directory order + unknown entries

  /// Identifier or "surfelSet%02d" of the given set index.
  std::string identifier_or_default(std::size_t index) const;
  Mat4f transform_or_identity() const { return transform.value_or(kIdentity); }
  /// RES0 index or its default (num resolutions - 1, 0 when there are none).
  std::uint32_t res0() const;

  const PropertySet& properties() const { return properties_; }
  /// Changes normal compression / colour model / unknown bits. Columns follow
  /// (added with default values / removed). Invalidates a stored record layout.
  void set_properties(const PropertySet& props);
  /// Adds a property to the set and a default-filled column to every resolution.
  /// Adding a colour when the colour model is None selects RGBA.
  void add_property(Property p);
  void remove_property(Property p);

  const std::vector<Resolution>& resolutions() const { return resolutions_; }
  std::vector<Resolution>& mutable_resolutions() { return resolutions_; }
  const Resolution& resolution(std::size_t i) const;
  Resolution& mutable_resolution(std::size_t i);
  /// The default resolution (res0()); throws if the set has no resolution.
  const Resolution& default_resolution() const;
  Resolution& mutable_default_resolution();
  /// Appends a resolution with columns for the set's properties.
  Resolution& add_resolution(std::size_t n = 0);

  /// The record layout as read from the file (reused on write while the
  /// properties are unchanged), or std::nullopt (libsfl computes it).
  const std::optional<RecordLayout>& stored_layout() const { return layout_; }
  void set_stored_layout(std::optional<RecordLayout> layout) { layout_ = std::move(layout); }
  /// The layout a write uses: the stored one if valid for the properties, else compute_layout().
  RecordLayout write_layout() const;

  friend bool operator==(const SurfelSet&, const SurfelSet&) = default;

 private:
  PropertySet properties_;
  std::vector<Resolution> resolutions_;
  std::optional<RecordLayout> layout_;
};

/// A whole SFL file.
struct Scene {
  Header header;
  std::vector<SurfelSet> sets;
  /// Total surfels of the default resolutions of all sets.
  std::size_t total_surfels() const;
  friend bool operator==(const Scene&, const Scene&) = default;
};

/// Builds a scene from scratch: one set with `props`, `n` surfels, default values.
/// Example: `auto s = make_scene({Property::Position, Property::Normal}, 100);`
Scene make_scene(const PropertySet& props, std::size_t n);

}  // namespace sfl
