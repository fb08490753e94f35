#pragma once
/// @file render.h
/// @brief Headless surfel splatting: every surfel is an oriented disc (centre, normal,
/// radius) rasterised with a z-buffer under an orthographic camera, shaded with a
/// headlight (ambient + Lambert), written with OpenImageIO. The camera looks at the centre
/// of the bounding box from the View (levelset/base/view.h).
///
/// Two ways to colour a splat:
///  - per surfel (the default): each splat in its surfel's colour, the nearest splat wins;
///  - textured (SplatInput::texturing): each fragment looks its texture up at the surfel's
///    (u, v) plus its Jacobian (texture_jacobian.h) times the fragment's offset from the
///    centre on the disc, filtered over the pixel's footprint in texture space (the MIP level
///    follows), and the splats within a depth tolerance of the front surface are blended with
///    Gaussian weights (a visibility pass, then an accumulation pass, then a division by the
///    summed weights), so texture detail finer than a surfel shows. Texture coordinates that
///    leave [0, 1] across the seam wrap as the textures' wrap mode says.

#include "levelset/base/vec.h"
#include "levelset/base/interrupter.h"
#include "levelset/base/view.h"
#include "levelset/texturemap/texture_jacobian.h"
#include "levelset/texturemap/textures.h"

#include <glm/vec3.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace levelset::texturemap {

struct RenderOptions {
  int width = 800;
  int height = 800;
  View view;
  glm::dvec3 background{1.0, 1.0, 1.0}; ///< sRGB
  double ambient = 0.35;                 ///< ambient share of the shading
  double margin = 0.05;                  ///< free border, fraction of the image size
  /// What the framing adds around every surfel centre (model units); negative: its splat
  /// radius. A fixed value frames models of other splat sizes alike.
  double frame_padding = -1.0;
  /// Textured splats: fragments behind the front surface by less than this many splat radii
  /// blend with it.
  double depth_tolerance = 1.0;
};

/// An RGB float image, row-major, row 0 at the top, values sRGB in [0, 1].
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<float> pixels; ///< width * height * 3
  std::vector<float> depth;  ///< width * height, +inf where no surfel
  [[nodiscard]] glm::dvec3 at(int x, int y) const;
  [[nodiscard]] std::size_t covered() const; ///< pixels hit by a surfel
};

/// Surfels to draw: #S positions, unit normals, radii and sRGB colours in [0,1]
/// (empty colours: light grey).
struct SplatInput {
  const std::vector<Vec3>* positions = nullptr;
  const std::vector<Vec3>* normals = nullptr;
  const std::vector<double>* radii = nullptr;
  const std::vector<glm::dvec3>* colours = nullptr;
  /// Textured splats: every surfel's texture ID, (u, v) and Jacobian (#S each) and the
  /// textures. A surfel whose texture is not loaded keeps its colour. Null: per-surfel colours.
  const SurfelTexturing* texturing = nullptr;
  const TextureSet* textures = nullptr;
};

/// Renders the surfels. @throw Error (Usage) on bad sizes or image size, (BadInput) from a
/// texture lookup; Cancelled
[[nodiscard]] RgbImage render_surfels(const SplatInput& input, const RenderOptions& options = {},
                                      Interrupter* interrupter = nullptr);

/// Writes an 8-bit image (format from the extension: .png, .jpg, .tif, ...) via a
/// temporary file + rename. @throw Error (Internal) naming the file
void write_image(const RgbImage& image, const std::string& path);

} // namespace levelset::texturemap
