#include "sfl/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "detail.h"
#include "sfl/error.h"

namespace sfl {
namespace {

[[noreturn]] void api_error(const std::string& what) { throw Error("<api>", Error::kNoOffset, what); }

/// Index of the Column alternative used for a property.
std::size_t column_kind(Property p) {
  switch (p) {
    case Property::Radius: case Property::Weight: case Property::Isovalue:
    case Property::CameraDepth: return 1;
    case Property::TextureUv: case Property::NormalInfoThetaPhi: return 2;
    case Property::Position: case Property::Normal: case Property::SamplingDensity:
    case Property::NormalInfoRayOne: case Property::NormalInfoRayTwo: return 3;
    case Property::AmbientColor: case Property::DiffuseColor: case Property::SpecularColor:
      return 4;
    case Property::AmbientCoeff: case Property::DiffuseCoeff: case Property::SpecularCoeff:
    case Property::Shininess: case Property::CameraId: return 5;
    case Property::Flags: case Property::OriginCell: return 6;
    case Property::TangentAxes: return 7;
    case Property::CameraXy: return 8;
  }
  api_error("invalid property");
}

template <class T>
constexpr std::size_t kind_of() {
  if constexpr (std::is_same_v<T, float>) return 1;
  else if constexpr (std::is_same_v<T, Vec2f>) return 2;
  else if constexpr (std::is_same_v<T, Vec3f>) return 3;
  else if constexpr (std::is_same_v<T, Rgba8>) return 4;
  else if constexpr (std::is_same_v<T, std::uint8_t>) return 5;
  else if constexpr (std::is_same_v<T, std::uint32_t>) return 6;
  else if constexpr (std::is_same_v<T, TangentAxes>) return 7;
  else return 8;
}

Resolution::Column make_column(Property p, std::size_t n) {
  switch (column_kind(p)) {
    case 1: return std::vector<float>(n);
    case 2: return std::vector<Vec2f>(n);
    case 3: return std::vector<Vec3f>(n);
    case 4: return std::vector<Rgba8>(n);
    case 5: return std::vector<std::uint8_t>(n);
    case 6: return std::vector<std::uint32_t>(n);
    case 7: return std::vector<TangentAxes>(n);
    default: return std::vector<Vec2u16>(n);
  }
}

std::string property_label(Property p) { return std::string(property_name(p)); }

}  // namespace

double ColumnView::get(std::size_t i, std::size_t c) const {
  if (i >= size || c >= components) api_error("column index out of range");
  std::size_t k = i * components + c;
  switch (type) {
    case ScalarType::Float32: return static_cast<const float*>(data)[k];
    case ScalarType::UInt8: return static_cast<const std::uint8_t*>(data)[k];
    case ScalarType::UInt16: return static_cast<const std::uint16_t*>(data)[k];
    case ScalarType::UInt32: return static_cast<const std::uint32_t*>(data)[k];
  }
  return 0;
}

Resolution::Resolution(const PropertySet& props, std::size_t n) : size_(n) {
  for (Property p : kAllProperties)
    if (props.stores(p)) columns_[static_cast<unsigned>(p)] = make_column(p, n);
}

void Resolution::resize(std::size_t n) {
  for (Column& c : columns_) {
    std::visit(
        [&](auto& v) {
          if constexpr (!std::is_same_v<std::decay_t<decltype(v)>, std::monostate>) v.resize(n);
        },
        c);
  }
  if (!raw_.empty() && size_ > 0) {
    raw_.resize(raw_.size() / size_ * n);
  } else {
    raw_.clear();
  }
  normal_codes_.clear();
  size_ = n;
}

bool Resolution::has(Property p) const {
  return static_cast<unsigned>(p) < 36 && columns_[static_cast<unsigned>(p)].index() != 0;
}

void Resolution::add_column(Property p) {
  if (!has(p)) columns_[static_cast<unsigned>(p)] = make_column(p, size_);
}

void Resolution::remove_column(Property p) {
  columns_[static_cast<unsigned>(p)] = std::monostate{};
  if (p == Property::Normal) normal_codes_.clear();
}

std::vector<Property> Resolution::columns() const {
  std::vector<Property> out;
  for (Property p : kAllProperties)
    if (has(p)) out.push_back(p);
  return out;
}

template <class T>
std::span<const T> Resolution::column(Property p) const {
  if (column_kind(p) != kind_of<T>())
    api_error("wrong element type for property " + property_label(p));
  const auto* v = std::get_if<std::vector<T>>(&columns_[static_cast<unsigned>(p)]);
  if (!v) return {};
  return {v->data(), v->size()};
}

template <class T>
std::span<T> Resolution::mutable_column(Property p) {
  if (column_kind(p) != kind_of<T>())
    api_error("wrong element type for property " + property_label(p));
  auto* v = std::get_if<std::vector<T>>(&columns_[static_cast<unsigned>(p)]);
  if (!v) api_error("resolution has no " + property_label(p) + " column");
  if (p == Property::Normal) normal_codes_.clear();
  return {v->data(), v->size()};
}

#define SFL_INSTANTIATE(T)                                                  \
  template std::span<const T> Resolution::column<T>(Property) const;       \
  template std::span<T> Resolution::mutable_column<T>(Property);
SFL_INSTANTIATE(float)
SFL_INSTANTIATE(Vec2f)
SFL_INSTANTIATE(Vec3f)
SFL_INSTANTIATE(Rgba8)
SFL_INSTANTIATE(std::uint8_t)
SFL_INSTANTIATE(std::uint32_t)
SFL_INSTANTIATE(TangentAxes)
SFL_INSTANTIATE(Vec2u16)
#undef SFL_INSTANTIATE

std::span<const Vec3f> Resolution::positions() const { return column<Vec3f>(Property::Position); }
std::span<Vec3f> Resolution::mutable_positions() { return mutable_column<Vec3f>(Property::Position); }
std::span<const Vec3f> Resolution::normals() const { return column<Vec3f>(Property::Normal); }
std::span<Vec3f> Resolution::mutable_normals() { return mutable_column<Vec3f>(Property::Normal); }
std::span<const float> Resolution::radii() const { return column<float>(Property::Radius); }
std::span<float> Resolution::mutable_radii() { return mutable_column<float>(Property::Radius); }
std::span<const Rgba8> Resolution::diffuse_colors() const {
  return column<Rgba8>(Property::DiffuseColor);
}
std::span<Rgba8> Resolution::mutable_diffuse_colors() {
  return mutable_column<Rgba8>(Property::DiffuseColor);
}
std::span<const Rgba8> Resolution::ambient_colors() const {
  return column<Rgba8>(Property::AmbientColor);
}
std::span<Rgba8> Resolution::mutable_ambient_colors() {
  return mutable_column<Rgba8>(Property::AmbientColor);
}
std::span<const Rgba8> Resolution::specular_colors() const {
  return column<Rgba8>(Property::SpecularColor);
}
std::span<Rgba8> Resolution::mutable_specular_colors() {
  return mutable_column<Rgba8>(Property::SpecularColor);
}
std::span<const Vec2f> Resolution::texture_uvs() const { return column<Vec2f>(Property::TextureUv); }
std::span<Vec2f> Resolution::mutable_texture_uvs() {
  return mutable_column<Vec2f>(Property::TextureUv);
}
std::span<const std::uint32_t> Resolution::flags() const {
  return column<std::uint32_t>(Property::Flags);
}
std::span<std::uint32_t> Resolution::mutable_flags() {
  return mutable_column<std::uint32_t>(Property::Flags);
}
std::span<const TangentAxes> Resolution::tangent_axes() const {
  return column<TangentAxes>(Property::TangentAxes);
}
std::span<TangentAxes> Resolution::mutable_tangent_axes() {
  return mutable_column<TangentAxes>(Property::TangentAxes);
}
std::span<const Vec2u16> Resolution::camera_xy() const {
  return column<Vec2u16>(Property::CameraXy);
}
std::span<Vec2u16> Resolution::mutable_camera_xy() {
  return mutable_column<Vec2u16>(Property::CameraXy);
}

ColumnView Resolution::view(Property p) const {
  ColumnView v;
  v.property = p;
  v.type = property_scalar_type(p);
  v.components = property_components(p);
  if (!has(p)) return v;
  v.size = size_;
  std::visit(
      [&](const auto& col) {
        if constexpr (!std::is_same_v<std::decay_t<decltype(col)>, std::monostate>)
          v.data = col.data();
      },
      columns_[static_cast<unsigned>(p)]);
  return v;
}

double Resolution::value(Property p, std::size_t i, std::size_t c) const {
  if (c >= property_components(p)) api_error("component index out of range");
  if (!has(p)) {
    bool color = column_kind(p) == 4;
    return color && c == 3 ? 255.0 : 0.0;
  }
  return view(p).get(i, c);
}

void Resolution::set_value(Property p, std::size_t i, std::size_t c, double v) {
  if (!has(p)) api_error("resolution has no " + property_label(p) + " column");
  if (i >= size_ || c >= property_components(p)) api_error("index out of range");
  if (p == Property::Normal) normal_codes_.clear();
  std::size_t k = i * property_components(p) + c;
  auto to_uint = [](double x, double hi) {
    if (!(x > 0)) return 0.0;
    return std::min(std::floor(x + 0.5), hi);
  };
  std::visit(
      [&](auto& col) {
        using V = std::decay_t<decltype(col)>;
        if constexpr (!std::is_same_v<V, std::monostate>) {
          auto* base = reinterpret_cast<unsigned char*>(col.data());
          switch (property_scalar_type(p)) {
            case ScalarType::Float32: {
              float f = static_cast<float>(v);
              std::memcpy(base + k * 4, &f, 4);
              break;
            }
            case ScalarType::UInt8: base[k] = static_cast<std::uint8_t>(to_uint(v, 255)); break;
            case ScalarType::UInt16: {
              auto u = static_cast<std::uint16_t>(to_uint(v, 65535));
              std::memcpy(base + k * 2, &u, 2);
              break;
            }
            case ScalarType::UInt32: {
              auto u = static_cast<std::uint32_t>(to_uint(v, 4294967295.0));
              std::memcpy(base + k * 4, &u, 4);
              break;
            }
          }
        }
      },
      columns_[static_cast<unsigned>(p)]);
}

SurfelSet::SurfelSet(const PropertySet& props, std::size_t n) : properties_(props) {
  resolutions_.emplace_back(properties_, n);
}

std::string SurfelSet::identifier_or_default(std::size_t index) const {
  if (identifier) return *identifier;
  char buf[32];
  std::snprintf(buf, sizeof buf, "surfelSet%02zu", index);
  return buf;
}

std::uint32_t SurfelSet::res0() const {
  if (res0_index) return *res0_index;
  return resolutions_.empty() ? 0 : static_cast<std::uint32_t>(resolutions_.size() - 1);
}

void SurfelSet::set_properties(const PropertySet& props) {
  if (props == properties_) return;
  properties_ = props;
  layout_.reset();
  for (Resolution& r : resolutions_) {
    for (Property p : kAllProperties) {
      if (properties_.stores(p)) r.add_column(p);
      else r.remove_column(p);
    }
  }
}

void SurfelSet::add_property(Property p) {
  PropertySet props = properties_;
  props.add(p);
  bool color = p == Property::AmbientColor || p == Property::DiffuseColor ||
               p == Property::SpecularColor;
  if (color && (props.color_model() == ColorModel::None ||
                props.color_model() == ColorModel::Unsupported))
    props.set_color_model(ColorModel::Rgba);
  set_properties(props);
}

void SurfelSet::remove_property(Property p) {
  PropertySet props = properties_;
  props.remove(p);
  set_properties(props);
}

const Resolution& SurfelSet::resolution(std::size_t i) const {
  if (i >= resolutions_.size()) api_error("resolution index " + std::to_string(i) + " out of range");
  return resolutions_[i];
}

Resolution& SurfelSet::mutable_resolution(std::size_t i) {
  if (i >= resolutions_.size()) api_error("resolution index " + std::to_string(i) + " out of range");
  return resolutions_[i];
}

const Resolution& SurfelSet::default_resolution() const { return resolution(res0()); }
Resolution& SurfelSet::mutable_default_resolution() { return mutable_resolution(res0()); }

Resolution& SurfelSet::add_resolution(std::size_t n) {
  resolutions_.emplace_back(properties_, n);
  return resolutions_.back();
}

RecordLayout SurfelSet::write_layout() const {
  if (layout_) return *layout_;
  return compute_layout(properties_);
}

std::size_t Scene::total_surfels() const {
  std::size_t n = 0;
  for (const SurfelSet& s : sets)
    if (s.res0() < s.resolutions().size()) n += s.default_resolution().size();
  return n;
}

Scene make_scene(const PropertySet& props, std::size_t n) {
  Scene scene;
  scene.sets.emplace_back(props, n);
  return scene;
}

}  // namespace sfl
