#pragma once
/// @file textures.h
/// @brief Up to 8 texture images (IDs 0..7) read with OpenImageIO, with filtered lookups.
///
/// Any format OIIO reads (PNG, JPEG, BMP, TIFF, EXR, ...; 8/16-bit or float). Lookups go
/// through OIIO's TextureSystem (MIP-mapped on the fly, "automip"), so a footprint in
/// texture space selects the MIP level and a small surfel does not alias a large image.
/// Colours are returned sRGB-encoded in [0, 1]: 8/16-bit images are taken as sRGB (as
/// stored), linear float images (EXR, float TIFF: OIIO colour space "Linear") are
/// converted to sRGB. Grey images are expanded to RGB. An alpha channel is applied as the
/// options' AlphaMode says (default: premultiplied, so a texel of alpha 0 is black).
///
/// Texture coordinates: u runs left to right, v top to bottom (v = 0 is the first image
/// row), both in [0, 1] over the image (OIIO's s, t).
/// Thread-safe: sample() may be called from many threads at once.

#include "levelset/base/enum_names.h"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>
#include <string_view>

namespace levelset::texturemap {

enum class TextureWrap {
  Repeat, ///< periodic: u mod 1 (default)
  Clamp,  ///< clamp to the edge texels
};
/// "repeat", "clamp".
[[nodiscard]] std::span<const EnumName<TextureWrap>> texture_wrap_names();
[[nodiscard]] std::string_view to_string(TextureWrap w);
[[nodiscard]] TextureWrap texture_wrap_from_string(std::string_view); ///< @throw Error (Usage)
[[nodiscard]] std::string_view description(TextureWrap w);

enum class TextureFilter {
  Bilinear, ///< bilinear on the finest level, no footprint
  Mipmap,   ///< footprint-driven (OIIO trilinear/anisotropic MIP lookup; default)
};
/// "mipmap", "bilinear".
[[nodiscard]] std::span<const EnumName<TextureFilter>> texture_filter_names();
[[nodiscard]] std::string_view to_string(TextureFilter f);
[[nodiscard]] TextureFilter texture_filter_from_string(std::string_view); ///< @throw Error (Usage)
[[nodiscard]] std::string_view description(TextureFilter f);

/// Default memory budget of one texture: width x height x channels an image may declare
/// (1 Gi values, e.g. 16384 x 16384 RGBA). Checked on the header, before any pixel is read.
inline constexpr std::uint64_t kDefaultMaxTexels = std::uint64_t(1) << 30;
enum class AlphaMode {
  Premultiplied, ///< colour x alpha: alpha 0 is black (default)
  Ignore,        ///< the colour as stored, alpha dropped
  Background,    ///< composited over the background colour: colour x alpha + background x (1 - alpha)
};
/// "premultiplied", "ignore", "background".
[[nodiscard]] std::span<const EnumName<AlphaMode>> alpha_mode_names();
[[nodiscard]] std::string_view to_string(AlphaMode m);
[[nodiscard]] AlphaMode alpha_mode_from_string(std::string_view); ///< @throw Error (Usage)
[[nodiscard]] std::string_view description(AlphaMode m);

struct TextureOptions {
  TextureWrap wrap = TextureWrap::Repeat;
  TextureFilter filter = TextureFilter::Mipmap;
  std::uint64_t max_texels = kDefaultMaxTexels; ///< budget of width x height x channels per image
  AlphaMode alpha = AlphaMode::Premultiplied;
  glm::dvec3 background{1.0}; ///< sRGB in [0, 1], for AlphaMode::Background
};

/// What an image's header declares.
struct ImageHeader {
  int width = 0, height = 0, channels = 0;
  [[nodiscard]] std::uint64_t texels() const { return std::uint64_t(width) * std::uint64_t(height) * std::uint64_t(channels); }
};

/// Reads only the header of image `path` (a regular file, through the input gate) and checks
/// its size against `max_texels` (width x height x channels).
/// @throw Error (BadInput) naming the file: not a regular file, not an image, empty, or over budget
ImageHeader check_texture_file(const std::string& path, std::uint64_t max_texels = kDefaultMaxTexels);

class TextureSet {
public:
  explicit TextureSet(TextureOptions options = {});
  ~TextureSet();
  TextureSet(TextureSet&&) noexcept;
  TextureSet& operator=(TextureSet&&) noexcept;
  TextureSet(const TextureSet&) = delete;
  TextureSet& operator=(const TextureSet&) = delete;

  /// Opens image `path` as texture `id` (replacing an earlier one): check_texture_file() with
  /// the options' budget, then the whole image decoded once, so a truncated or corrupt file is
  /// refused here.
  /// @throw Error (BadInput) naming the file if id is outside 0..7 or the file is missing,
  /// not a regular file, over the budget, unreadable or does not fit in memory.
  void load(int id, const std::string& path);
  [[nodiscard]] bool has(int id) const;
  [[nodiscard]] const std::string& path(int id) const; ///< "" if not loaded
  [[nodiscard]] glm::ivec2 size(int id) const;         ///< width, height in pixels (0 if not loaded)
  [[nodiscard]] const TextureOptions& options() const;

  /// Filtered colour at (u, v) of texture `id` (sRGB, [0, 1]).
  /// @param footprint size of the surfel in texture space (du, dv) (0: point sample, bilinear)
  /// @throw Error (BadInput) if `id` is not loaded or the lookup fails.
  [[nodiscard]] glm::dvec3 sample(int id, const glm::dvec2& uv, const glm::dvec2& footprint = {0, 0}) const;
  /// Filtered colour at (u, v) of texture `id` over the footprint of a pixel: the changes of
  /// (u, v) from one pixel to the next in x and in y (the MIP level and anisotropy follow).
  /// @throw Error (BadInput) if `id` is not loaded or the lookup fails.
  [[nodiscard]] glm::dvec3 sample(int id, const glm::dvec2& uv, const glm::dvec2& duv_dx, const glm::dvec2& duv_dy) const;

private:
  void load_checked(int id, const std::string& path);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The file name (without its folder) of every loaded texture by ID, "" where none, up to the
/// highest loaded ID: what a PLY header names (surfels::LoadedModel::textures).
[[nodiscard]] std::vector<std::string> texture_names(const TextureSet& textures);

/// Parses "ID=PATH" (e.g. "1=eye.png") as given to `--texture`. @throw Error (Usage)
[[nodiscard]] std::pair<int, std::string> parse_texture_argument(std::string_view argument);

} // namespace levelset::texturemap
