#include "sfl/properties.h"

#include <algorithm>
#include <cctype>
#include <string>

#include "sfl/error.h"
#include "detail.h"

namespace sfl {
namespace {

struct Info {
  std::string_view name;
  std::string_view key;
  std::size_t components;
  ScalarType type;
  std::size_t size;   // fixed stored size (normal/colours: computed)
  std::size_t klass;  // alignment class
};

const Info* info(Property p) {
  static const Info table[36] = {
      {"POSITION", "position", 3, ScalarType::Float32, 12, 4},
      {"NORMAL", "normal", 3, ScalarType::Float32, 12, 4},
      {}, {},
      {"RADIUS", "radius", 1, ScalarType::Float32, 4, 4},
      {"WEIGHT", "weight", 1, ScalarType::Float32, 4, 4},
      {"SAMPLING_DENSITY", "sampling_density", 3, ScalarType::Float32, 12, 4},
      {"TEXTURE_UV", "texture_uv", 2, ScalarType::Float32, 8, 4},
      {"AMBIENT_COLOR", "ambient_color", 4, ScalarType::UInt8, 0, 1},
      {"AMBIENT_COEFF", "ambient_coeff", 1, ScalarType::UInt8, 1, 1},
      {"DIFFUSE_COLOR", "diffuse_color", 4, ScalarType::UInt8, 0, 1},
      {"DIFFUSE_COEFF", "diffuse_coeff", 1, ScalarType::UInt8, 1, 1},
      {"SPECULAR_COLOR", "specular_color", 4, ScalarType::UInt8, 0, 1},
      {"SPECULAR_COEFF", "specular_coeff", 1, ScalarType::UInt8, 1, 1},
      {"SHININESS", "shininess", 1, ScalarType::UInt8, 1, 1},
      {}, {}, {}, {}, {}, {}, {}, {}, {},
      {"TANGENT_AXES", "tangent_axes", 6, ScalarType::Float32, 24, 4},
      {}, {},
      {"FLAGS", "flags", 1, ScalarType::UInt32, 4, 4},
      {"ISOVALUE", "isovalue", 1, ScalarType::Float32, 4, 4},
      {"ORIGIN_CELL", "origin_cell", 1, ScalarType::UInt32, 4, 4},
      {"CAMERA_DEPTH", "camera_depth", 1, ScalarType::Float32, 4, 4},
      {"CAMERA_ID", "camera_id", 1, ScalarType::UInt8, 1, 1},
      {"CAMERA_XY", "camera_xy", 2, ScalarType::UInt16, 4, 4},
      {"NORMAL_INFO_RAY_ONE", "normal_info_ray_one", 3, ScalarType::Float32, 12, 4},
      {"NORMAL_INFO_RAY_TWO", "normal_info_ray_two", 3, ScalarType::Float32, 12, 4},
      {"NORMAL_INFO_THETA_PHI", "normal_info_theta_phi", 2, ScalarType::Float32, 8, 8},
  };
  auto bit = static_cast<unsigned>(p);
  if (bit >= 36 || table[bit].name.empty()) throw Error("<api>", Error::kNoOffset, "invalid property");
  return &table[bit];
}

bool is_color(Property p) {
  return p == Property::AmbientColor || p == Property::DiffuseColor || p == Property::SpecularColor;
}

}  // namespace

bool detail::is_known_property_bit(unsigned bit) {
  return bit < 36 && !(bit == 2 || bit == 3 || bit == 15 || (bit >= 16 && bit <= 23) ||
                       bit == 25 || bit == 26);
}

std::string_view property_name(Property p) { return info(p)->name; }
std::string_view property_key(Property p) { return info(p)->key; }
std::size_t property_components(Property p) { return info(p)->components; }
ScalarType property_scalar_type(Property p) { return info(p)->type; }

std::optional<Property> property_from_name(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (Property p : kAllProperties)
    if (property_key(p) == lower) return p;
  return std::nullopt;
}

std::string_view normal_compression_name(NormalCompression c) {
  switch (c) {
    case NormalCompression::None: return "NONE";
    case NormalCompression::Icosahedral8: return "ICOSAHEDRAL_8";
    case NormalCompression::Cubic16: return "CUBIC_16";
    case NormalCompression::Cubic32: return "CUBIC_32";
  }
  return "NONE";
}

std::string_view color_model_name(ColorModel m) {
  switch (m) {
    case ColorModel::None: return "NONE";
    case ColorModel::L: return "L";
    case ColorModel::LA: return "LA";
    case ColorModel::Rgb: return "RGB";
    case ColorModel::Rgba: return "RGBA";
    case ColorModel::Yuv: return "YUV";
    case ColorModel::Yuva: return "YUVA";
    case ColorModel::Unsupported: return "UNSUPPORTED";
  }
  return "UNSUPPORTED";
}

std::size_t color_model_bytes(ColorModel m) {
  switch (m) {
    case ColorModel::L: return 1;
    case ColorModel::LA: return 2;
    case ColorModel::Rgb: case ColorModel::Yuv: return 3;
    case ColorModel::Rgba: case ColorModel::Yuva: return 4;
    default: return 0;
  }
}

PropertySet::PropertySet(std::vector<std::uint32_t> words) : words_(std::move(words)) {
  if (words_.empty()) words_.push_back(0);
}

PropertySet::PropertySet(std::initializer_list<Property> props, NormalCompression normal,
                         ColorModel colors) {
  for (Property p : props) add(p);
  set_normal_compression(normal);
  if (colors != ColorModel::None) set_color_model(colors);
}

bool PropertySet::test_bit(unsigned bit) const {
  return bit / 32 < words_.size() && ((words_[bit / 32] >> (bit % 32)) & 1u);
}

void PropertySet::set_bit(unsigned bit, bool on) {
  if (bit / 32 >= words_.size()) {
    if (!on) return;
    words_.resize(bit / 32 + 1, 0);
  }
  std::uint32_t mask = 1u << (bit % 32);
  words_[bit / 32] = on ? (words_[bit / 32] | mask) : (words_[bit / 32] & ~mask);
}

bool PropertySet::has(Property p) const { return test_bit(static_cast<unsigned>(p)); }

bool PropertySet::stores(Property p) const { return has(p) && field_size(p) > 0; }

void PropertySet::add(Property p) {
  info(p);
  set_bit(static_cast<unsigned>(p), true);
}

void PropertySet::remove(Property p) {
  info(p);
  set_bit(static_cast<unsigned>(p), false);
}

NormalCompression PropertySet::normal_compression() const {
  return static_cast<NormalCompression>((words_[0] >> 2) & 3u);
}

void PropertySet::set_normal_compression(NormalCompression c) {
  words_[0] = (words_[0] & ~0xCu) | (static_cast<std::uint32_t>(c) << 2);
}

ColorModel PropertySet::color_model() const {
  switch ((words_[0] >> 16) & 0x1Fu) {
    case 0x00: return ColorModel::None;
    case 0x01: return ColorModel::L;
    case 0x09: return ColorModel::LA;
    case 0x07: return ColorModel::Rgb;
    case 0x0F: return ColorModel::Rgba;
    case 0x10: return ColorModel::Yuv;
    case 0x18: return ColorModel::Yuva;
    default: return ColorModel::Unsupported;
  }
}

void PropertySet::set_color_model(ColorModel m) {
  std::uint32_t code = 0;
  switch (m) {
    case ColorModel::None: code = 0x00; break;
    case ColorModel::L: code = 0x01; break;
    case ColorModel::LA: code = 0x09; break;
    case ColorModel::Rgb: code = 0x07; break;
    case ColorModel::Rgba: code = 0x0F; break;
    case ColorModel::Yuv: code = 0x10; break;
    case ColorModel::Yuva: code = 0x18; break;
    case ColorModel::Unsupported:
      throw Error("<api>", Error::kNoOffset, "cannot select an unsupported colour model");
  }
  words_[0] = (words_[0] & ~0x1F0000u) | (code << 16);
}

std::size_t PropertySet::field_size(Property p) const {
  if (!has(p)) return 0;
  if (p == Property::Normal) {
    switch (normal_compression()) {
      case NormalCompression::None: return 12;
      case NormalCompression::Icosahedral8: return 1;
      case NormalCompression::Cubic16: return 2;
      case NormalCompression::Cubic32: return 4;
    }
  }
  if (is_color(p)) return color_model_bytes(color_model());
  return info(p)->size;
}

namespace {
std::size_t field_class(const PropertySet& props, Property p) {
  if (p == Property::Normal) {
    switch (props.normal_compression()) {
      case NormalCompression::Icosahedral8: return 1;
      case NormalCompression::Cubic16: return 2;
      default: return 4;
    }
  }
  return info(p)->klass;
}
}  // namespace

RecordLayout compute_layout(const PropertySet& props, bool original_ray_defect) {
  RecordLayout layout;
  layout.explicit_offsets = true;
  std::uint32_t offset = 0;
  for (std::size_t klass : {8u, 4u, 2u, 1u}) {
    for (Property p : kAllProperties) {
      std::size_t size = props.field_size(p);
      if (size == 0) continue;
      bool ray = p == Property::NormalInfoRayOne || p == Property::NormalInfoRayTwo;
      if (ray && original_ray_defect) {
        if (klass == 8) layout.fields.push_back({static_cast<unsigned>(p), 0});
        continue;
      }
      if (field_class(props, p) != klass) continue;
      layout.fields.push_back({static_cast<unsigned>(p), offset});
      offset += static_cast<std::uint32_t>(size);
    }
  }
  layout.surfel_size = offset;
  std::sort(layout.fields.begin(), layout.fields.end(),
            [](const FieldLayout& a, const FieldLayout& b) { return a.bit < b.bit; });
  return layout;
}

}  // namespace sfl
