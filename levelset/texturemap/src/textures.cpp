// Texture images through OpenImageIO's TextureSystem (MIP-mapped, footprint-filtered lookups).
#include "levelset/texturemap/textures.h"

#include "levelset/base/error.h"
#include "levelset/surfels/file_gate.h"

#include <glm/common.hpp>

#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>
#include <OpenImageIO/ustring.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <memory>
#include <new>
#include <vector>

namespace levelset::texturemap {
namespace {

double linear_to_srgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

double srgb_to_linear(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

struct Slot {
  std::string path;
  OIIO::ustring name;
  int channels = 0;
  int alpha_channel = -1;   ///< -1: none
  bool straight_alpha = false; ///< colour stored unassociated (PNG), else premultiplied
  int width = 0, height = 0;
  bool linear = false;
};

/// Decodes the whole image once, a band of rows at a time: OIIO's readers fill what a
/// truncated or corrupt file lacks (a JPEG: grey) and only report it as an error message.
void check_decodes(OIIO::ImageInput& in, const std::string& path) {
  const OIIO::ImageSpec& spec = in.spec();
  const int band = spec.tile_height > 0 ? spec.tile_height : 64;
  std::vector<float> rows(std::size_t(spec.width) * std::size_t(band) * std::size_t(spec.nchannels) *
                          std::size_t(std::max(spec.tile_depth, 1)));
  for (int y = spec.y; y < spec.y + spec.height; y += band) {
    const int end = std::min(y + band, spec.y + spec.height);
    const bool ok =
        spec.tile_width > 0
            ? in.read_tiles(0, 0, spec.x, spec.x + spec.width, y, end, spec.z, spec.z + std::max(spec.depth, 1), 0,
                            spec.nchannels, OIIO::TypeDesc::FLOAT, rows.data())
            : in.read_scanlines(0, 0, y, end, spec.z, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, rows.data());
    const std::string error = in.geterror();
    if (!ok || !error.empty())
      throw bad_input(path + ": cannot decode the image (rows " + std::to_string(y) + "-" +
                         std::to_string(end - 1) + "): " + (error.empty() ? "read failed" : error));
  }
}

/// The image opened for reading its header (no pixel is read yet).
std::unique_ptr<OIIO::ImageInput> open_image(const std::string& path) {
  surfels::check_input_file(path);
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw bad_input(path + ": cannot read image: " + OIIO::geterror());
  return in;
}

ImageHeader header_within_budget(const OIIO::ImageInput& in, const std::string& path, std::uint64_t max_texels) {
  const OIIO::ImageSpec& spec = in.spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth <= 0)
    throw bad_input(path + ": empty image");
  ImageHeader header{spec.width, spec.height, spec.nchannels};
  const std::uint64_t texels = header.texels() * std::uint64_t(spec.depth);
  if (texels > max_texels)
    throw bad_input(path + ": the image declares " + std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                    (spec.depth > 1 ? " x " + std::to_string(spec.depth) : std::string()) + " pixels x " +
                    std::to_string(spec.nchannels) + " channels = " + std::to_string(texels) +
                    " texels, more than the budget of " + std::to_string(max_texels) + " (surfeltex --max-texels)");
  return header;
}

void check_id(int id) {
  if (id < 0 || id > 7) throw bad_input("texture ID " + std::to_string(id) + " outside 0-7");
}

} // namespace

std::span<const EnumName<TextureWrap>> texture_wrap_names() {
  static constexpr EnumName<TextureWrap> kNames[] = {
      {TextureWrap::Repeat, "repeat", "periodic: u and v taken modulo 1"},
      {TextureWrap::Clamp, "clamp", "clamped to the edge texels"},
  };
  return kNames;
}

std::string_view to_string(TextureWrap w) { return enum_name(texture_wrap_names(), w); }
TextureWrap texture_wrap_from_string(std::string_view s) { return enum_from_name(texture_wrap_names(), s, "texture wrap"); }
std::string_view description(TextureWrap w) { return enum_description(texture_wrap_names(), w); }

std::span<const EnumName<AlphaMode>> alpha_mode_names() {
  static constexpr EnumName<AlphaMode> kNames[] = {
      {AlphaMode::Premultiplied, "premultiplied", "colour times alpha: transparent texels are black"},
      {AlphaMode::Ignore, "ignore", "the colour as stored, alpha dropped"},
      {AlphaMode::Background, "background", "composited over the background colour"},
  };
  return kNames;
}

std::string_view to_string(AlphaMode m) { return enum_name(alpha_mode_names(), m); }
AlphaMode alpha_mode_from_string(std::string_view s) { return enum_from_name(alpha_mode_names(), s, "alpha mode"); }
std::string_view description(AlphaMode m) { return enum_description(alpha_mode_names(), m); }

std::span<const EnumName<TextureFilter>> texture_filter_names() {
  static constexpr EnumName<TextureFilter> kNames[] = {
      {TextureFilter::Mipmap, "mipmap", "MIP-mapped lookups over each surfel's footprint"},
      {TextureFilter::Bilinear, "bilinear", "bilinear lookups on the full-size image"},
  };
  return kNames;
}

std::string_view to_string(TextureFilter f) { return enum_name(texture_filter_names(), f); }
TextureFilter texture_filter_from_string(std::string_view s) {
  return enum_from_name(texture_filter_names(), s, "texture filter");
}
std::string_view description(TextureFilter f) { return enum_description(texture_filter_names(), f); }

struct TextureSet::Impl {
  TextureOptions options;
  OIIO::TextureSystem* ts = nullptr;
  std::array<Slot, 8> slots;
  Impl() {
    // The process-wide shared texture system: OIIO 2.4's TextureSystem::destroy() of a
    // private one deletes through the wrong type (ASan new-delete-type-mismatch), and the
    // shared one lives until exit. Lookups are per call (TextureOpt), so sharing is safe.
    ts = OIIO::TextureSystem::create(/*shared=*/true);
    ts->attribute("automip", 1);      // MIP-map untiled files on the fly
    ts->attribute("max_memory_MB", 1024.0f);
    ts->attribute("unassociatedalpha", 1); // colour as stored: sample() applies the alpha mode
  }
  ~Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

TextureSet::TextureSet(TextureOptions options) : impl_(std::make_unique<Impl>()) { impl_->options = options; }
TextureSet::~TextureSet() = default;
TextureSet::TextureSet(TextureSet&&) noexcept = default;
TextureSet& TextureSet::operator=(TextureSet&&) noexcept = default;

ImageHeader check_texture_file(const std::string& path, std::uint64_t max_texels) {
  return header_within_budget(*open_image(path), path, max_texels);
}

void TextureSet::load(int id, const std::string& path) {
  check_id(id);
  try {
    load_checked(id, path);
  } catch (const std::bad_alloc&) {
    throw bad_input(path + ": out of memory while reading the texture image");
  }
}

void TextureSet::load_checked(int id, const std::string& path) {
  const std::unique_ptr<OIIO::ImageInput> in = open_image(path);
  header_within_budget(*in, path, impl_->options.max_texels);
  const OIIO::ImageSpec spec = in->spec();
  check_decodes(*in, path);
  in->close();
  Slot slot;
  slot.path = path;
  slot.name = OIIO::ustring(std::filesystem::absolute(path).string());
  slot.channels = spec.nchannels;
  slot.width = spec.width;
  slot.height = spec.height;
  const std::string cs = spec.get_string_attribute("oiio:ColorSpace");
  const bool is_float = spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF;
  slot.linear = cs == "Linear" || cs == "linear" || (cs.empty() && is_float);
  impl_->ts->invalidate(slot.name); // the file may have changed since another TextureSet read it
  // Touch the file through the texture system now, so errors surface here and not per lookup.
  const OIIO::ImageSpec* ts_spec = impl_->ts->imagespec(slot.name);
  if (ts_spec == nullptr) throw bad_input(path + ": texture system cannot open image: " + impl_->ts->geterror());
  slot.alpha_channel = ts_spec->alpha_channel;
  slot.straight_alpha = ts_spec->get_int_attribute("oiio:UnassociatedAlpha", 0) != 0;
  impl_->slots[std::size_t(id)] = std::move(slot);
}

bool TextureSet::has(int id) const { return id >= 0 && id < 8 && !impl_->slots[std::size_t(id)].path.empty(); }

const std::string& TextureSet::path(int id) const {
  static const std::string empty;
  return id >= 0 && id < 8 ? impl_->slots[std::size_t(id)].path : empty;
}

glm::ivec2 TextureSet::size(int id) const {
  if (!has(id)) return {0, 0};
  const Slot& s = impl_->slots[std::size_t(id)];
  return {s.width, s.height};
}

const TextureOptions& TextureSet::options() const { return impl_->options; }

glm::dvec3 TextureSet::sample(int id, const glm::dvec2& uv, const glm::dvec2& footprint) const {
  return sample(id, uv, {footprint.x, 0.0}, {0.0, footprint.y});
}

glm::dvec3 TextureSet::sample(int id, const glm::dvec2& uv, const glm::dvec2& duv_dx, const glm::dvec2& duv_dy) const {
  check_id(id);
  const Slot& slot = impl_->slots[std::size_t(id)];
  if (slot.path.empty()) throw bad_input("texture " + std::to_string(id) + " is not loaded");
  OIIO::TextureOpt opt;
  const auto wrap = impl_->options.wrap == TextureWrap::Repeat ? OIIO::TextureOpt::WrapPeriodic
                                                               : OIIO::TextureOpt::WrapClamp;
  opt.swrap = wrap;
  opt.twrap = wrap;
  float dsdx = float(duv_dx.x), dtdx = float(duv_dx.y), dsdy = float(duv_dy.x), dtdy = float(duv_dy.y);
  if (impl_->options.filter == TextureFilter::Bilinear) {
    opt.mipmode = OIIO::TextureOpt::MipModeNoMIP;
    opt.interpmode = OIIO::TextureOpt::InterpBilinear;
    dsdx = dtdx = dsdy = dtdy = 0.0f;
  } else {
    opt.mipmode = OIIO::TextureOpt::MipModeTrilinear;
    opt.interpmode = OIIO::TextureOpt::InterpBilinear;
  }
  const int colour_channels = std::min(slot.alpha_channel >= 0 ? slot.alpha_channel : slot.channels, 3);
  const int channels = slot.alpha_channel >= 0 ? std::max(colour_channels, slot.alpha_channel + 1) : colour_channels;
  float result[4] = {0, 0, 0, 1};
  if (channels > 4 || !impl_->ts->texture(slot.name, opt, float(uv.x), float(uv.y), dsdx, dtdx, dsdy, dtdy, channels, result))
    throw bad_input(slot.path + ": texture lookup failed: " + impl_->ts->geterror());
  glm::dvec3 c = colour_channels >= 3 ? glm::dvec3(result[0], result[1], result[2]) : glm::dvec3(result[0]);
  if (slot.alpha_channel >= 0) {
    const double a = std::clamp(double(result[slot.alpha_channel]), 0.0, 1.0);
    const glm::dvec3 straight = slot.straight_alpha ? c : (a > 0.0 ? c / a : c);
    glm::dvec3 background = impl_->options.background;
    if (slot.linear) background = {srgb_to_linear(background.x), srgb_to_linear(background.y), srgb_to_linear(background.z)};
    switch (impl_->options.alpha) {
    case AlphaMode::Premultiplied: c = straight * a; break;
    case AlphaMode::Ignore: c = straight; break;
    case AlphaMode::Background: c = straight * a + background * (1.0 - a); break;
    }
  }
  if (slot.linear) c = {linear_to_srgb(c.x), linear_to_srgb(c.y), linear_to_srgb(c.z)};
  return glm::clamp(c, glm::dvec3(0.0), glm::dvec3(1.0));
}

std::pair<int, std::string> parse_texture_argument(std::string_view argument) {
  const auto eq = argument.find('=');
  if (eq == std::string_view::npos || eq == 0 || eq + 1 >= argument.size())
    throw usage_error("texture '" + std::string(argument) + "': expected ID=IMAGE, e.g. 0=brick.png");
  int id = -1;
  const auto key = argument.substr(0, eq);
  const auto [ptr, ec] = std::from_chars(key.data(), key.data() + key.size(), id);
  if (ec != std::errc() || ptr != key.data() + key.size())
    throw usage_error("texture '" + std::string(argument) + "': ID must be an integer 0-7");
  if (id < 0 || id > 7) throw usage_error("texture ID " + std::to_string(id) + " outside 0-7");
  return {id, std::string(argument.substr(eq + 1))};
}

std::vector<std::string> texture_names(const TextureSet& textures) {
  std::vector<std::string> names;
  for (int id = 0; id < 8; ++id)
    if (textures.has(id)) {
      names.resize(std::size_t(id) + 1);
      names[std::size_t(id)] = std::filesystem::path(textures.path(id)).filename().string();
    }
  return names;
}

} // namespace levelset::texturemap
