// Headless surfel splatting (oriented discs, z-buffer, headlight shading) and image output.
#include "levelset/texturemap/render.h"

#include "levelset/base/atomic_file.h"
#include "levelset/base/error.h"
#include "levelset/base/parallel.h"

#include <OpenImageIO/imageio.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <charconv>
#include <exception>
#include <mutex>
#include <optional>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace levelset::texturemap {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Camera {
  Vec3 center, right, up, back; // back points from the model towards the camera
};

Camera make_camera(const View& view, const Vec3& center) {
  const double az = view.azimuth_deg * kDeg, el = view.elevation_deg * kDeg;
  Camera c;
  c.center = center;
  c.back = Vec3(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
  c.right = Vec3(std::cos(az), 0.0, -std::sin(az));
  c.up = glm::cross(c.back, c.right);
  return c;
}

/// The orthographic projection of the model's bounding box (with splat radii) fitted into the
/// image, keeping the aspect ratio.
struct Screen {
  Camera cam;
  int width = 0, height = 0;
  double scale = 1.0; ///< pixels per model unit
  double cx = 0.0, cy = 0.0;
  [[nodiscard]] double px(double x) const { return (x - cx) * scale + 0.5 * width; }
  [[nodiscard]] double py(double y) const { return 0.5 * height - (y - cy) * scale; }
};

Screen fit_screen(const SplatInput& input, const RenderOptions& options, const std::vector<double>& radii) {
  const auto& pos = *input.positions;
  Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const Vec3& p : pos) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  Screen s;
  s.cam = make_camera(options.view, 0.5 * (lo + hi));
  s.width = options.width;
  s.height = options.height;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const Vec3 d = pos[i] - s.cam.center;
    const double x = glm::dot(d, s.cam.right), y = glm::dot(d, s.cam.up);
    const double r = options.frame_padding < 0.0 ? radii[i] : options.frame_padding;
    xmin = std::min(xmin, x - r);
    xmax = std::max(xmax, x + r);
    ymin = std::min(ymin, y - r);
    ymax = std::max(ymax, y + r);
  }
  const double usable = 1.0 - 2.0 * std::clamp(options.margin, 0.0, 0.45);
  const double extent_x = std::max(xmax - xmin, 1e-300), extent_y = std::max(ymax - ymin, 1e-300);
  s.scale = std::min(usable * s.width / extent_x, usable * s.height / extent_y);
  s.cx = 0.5 * (xmin + xmax);
  s.cy = 0.5 * (ymin + ymax);
  return s;
}

/// One splat as the camera sees it.
struct ViewedSplat {
  Vec3 normal;
  double facing = 0.0; ///< cosine between the normal and the direction to the camera
  double sx = 0.0, sy = 0.0, sz = 0.0; ///< centre in camera coordinates (sz grows towards the camera)
  double r = 0.0;
};

/// Calls fragment(k, offset, depth) for every pixel k of rows [y0, y1) the splat covers:
/// the pixel's view ray meets the disc at `offset` from its centre. A splat smaller than a
/// pixel covers its centre's pixel only, at offset 0.
template <typename Fragment>
void rasterize(const Screen& screen, const ViewedSplat& s, int y0, int y1, Fragment&& fragment) {
  const double rpx = std::max(s.r * screen.scale, 0.5);
  const double px = screen.px(s.sx), py = screen.py(s.sy);
  const int ya = std::max(y0, int(std::floor(py - rpx))), yb = std::min(y1 - 1, int(std::ceil(py + rpx)));
  if (ya > yb) return;
  const int xa = std::max(0, int(std::floor(px - rpx))), xb = std::min(screen.width - 1, int(std::ceil(px + rpx)));
  const Camera& cam = screen.cam;
  for (int y = ya; y <= yb; ++y) {
    for (int x = xa; x <= xb; ++x) {
      // Pixel centre on the screen plane; intersect the view ray with the disc's plane.
      const double qx = (x + 0.5 - 0.5 * screen.width) / screen.scale + screen.cx - s.sx;
      const double qy = (0.5 * screen.height - (y + 0.5)) / screen.scale + screen.cy - s.sy;
      Vec3 q(0.0);
      double depth = s.sz;
      if (s.r * screen.scale >= 0.5) {
        const Vec3 offset = qx * cam.right + qy * cam.up; // from the centre, in the screen plane
        double t = 0.0;
        if (std::abs(s.facing) > 1e-3) t = -glm::dot(offset, s.normal) / s.facing;
        q = offset + t * cam.back;
        if (glm::dot(q, q) > s.r * s.r) continue;
        depth = s.sz + t;
      } else if (std::abs(x + 0.5 - px) > 0.5 || std::abs(y + 0.5 - py) > 0.5) {
        continue; // sub-pixel splat: only its centre pixel
      }
      fragment(std::size_t(y) * std::size_t(screen.width) + std::size_t(x), q, depth);
    }
  }
}

/// Runs draw(y0, y1) on bands of image rows in parallel; the first exception of any band is
/// rethrown once all are done (none escapes the parallel region).
template <typename Draw>
void draw_bands(int height, Draw&& draw) {
  const int bands = std::max(1, std::min(height, 4 * thread_count()));
  const int band_height = (height + bands - 1) / bands;
  std::mutex error_mutex;
  std::exception_ptr error;
  parallel_for(0, bands, 1, [&](std::int64_t band) {
    try {
      draw(int(band), int(band) * band_height, std::min(height, (int(band) + 1) * band_height));
    } catch (...) {
      const std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  });
  if (error) std::rethrow_exception(error);
}

/// The change of the disc point under a pixel when the pixel moves by `step` (model units, in
/// the screen plane): the step carried along the view ray onto the disc's plane. Grazing discs
/// are taken at 0.1, so their footprint stays bounded.
Vec3 disc_step(const Camera& cam, const ViewedSplat& s, const Vec3& step) {
  const double facing = std::abs(s.facing) < 0.1 ? std::copysign(0.1, s.facing) : s.facing;
  return step - cam.back * (glm::dot(step, s.normal) / facing);
}

void check_written_image(const std::string& written, const OIIO::ImageSpec& expected, const std::string& target) {
  auto in = OIIO::ImageInput::open(written);
  if (!in) throw internal_error(target + ": write failed: the written image cannot be read back: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width != expected.width || spec.height != expected.height || spec.nchannels != expected.nchannels)
    throw internal_error(target + ": write failed: the written image has another size");
  std::vector<std::uint8_t> pixels(std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels));
  const bool ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, pixels.data());
  const std::string error = in->geterror();
  if (!ok || !error.empty())
    throw internal_error(target + ": write failed: the written image is incomplete" +
                         (error.empty() ? std::string() : ": " + error));
}

} // namespace

glm::dvec3 RgbImage::at(int x, int y) const {
  const std::size_t i = (std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3;
  return {pixels[i], pixels[i + 1], pixels[i + 2]};
}

std::size_t RgbImage::covered() const {
  return std::size_t(std::count_if(depth.begin(), depth.end(), [](float d) { return std::isfinite(d); }));
}

RgbImage render_surfels(const SplatInput& input, const RenderOptions& options, Interrupter* interrupter) {
  if (input.positions == nullptr || input.normals == nullptr)
    throw usage_error("render_surfels: positions and normals are required");
  const auto& pos = *input.positions;
  const auto& nrm = *input.normals;
  const std::size_t n = pos.size();
  if (nrm.size() != n || (input.radii != nullptr && input.radii->size() != n) ||
      (input.colours != nullptr && !input.colours->empty() && input.colours->size() != n))
    throw usage_error("render_surfels: positions, normals, radii and colours differ in size");
  if (input.texturing != nullptr) {
    const SurfelTexturing& t = *input.texturing;
    if (input.textures == nullptr) throw usage_error("render_surfels: textured splats need the textures");
    if (t.texture_ids.size() != n || t.uvs.size() != n || t.gradients.size() != n)
      throw usage_error("render_surfels: texture IDs, coordinates and Jacobians differ in size from the surfels");
  }
  if (options.width <= 0 || options.height <= 0 || options.width > 16384 || options.height > 16384)
    throw usage_error("render_surfels: image size must be 1..16384 pixels per side");
  if (interrupter != nullptr) interrupter->start("render");

  RgbImage img;
  img.width = options.width;
  img.height = options.height;
  const std::size_t pixel_count = std::size_t(img.width) * std::size_t(img.height);
  img.pixels.resize(pixel_count * 3);
  img.depth.assign(pixel_count, -std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < pixel_count; ++i)
    for (int c = 0; c < 3; ++c) img.pixels[3 * i + std::size_t(c)] = float(options.background[c]);
  if (n == 0) {
    std::fill(img.depth.begin(), img.depth.end(), std::numeric_limits<float>::infinity());
    if (interrupter != nullptr) interrupter->end();
    return img;
  }

  std::vector<double> radii(n, 0.0);
  if (input.radii != nullptr)
    for (std::size_t i = 0; i < n; ++i) radii[i] = std::max((*input.radii)[i], 0.0);
  const Screen screen = fit_screen(input, options, radii);
  const Camera& cam = screen.cam;
  const double ambient = std::clamp(options.ambient, 0.0, 1.0);
  const bool has_colours = input.colours != nullptr && !input.colours->empty();
  // The splat as seen, std::nullopt when it is clearly back-facing (hidden on a closed surface).
  auto viewed = [&](std::size_t i) -> std::optional<ViewedSplat> {
    ViewedSplat s;
    s.normal = glm::normalize(nrm[i]);
    s.facing = glm::dot(s.normal, cam.back);
    if (s.facing < -0.2) return std::nullopt;
    const Vec3 d = pos[i] - cam.center;
    s.sx = glm::dot(d, cam.right);
    s.sy = glm::dot(d, cam.up);
    s.sz = glm::dot(d, cam.back);
    s.r = radii[i];
    return s;
  };
  auto shade = [&](const glm::dvec3& colour, const ViewedSplat& s) {
    return colour * (ambient + (1.0 - ambient) * std::abs(s.facing));
  };
  auto surfel_colour = [&](std::size_t i) { return has_colours ? (*input.colours)[i] : glm::dvec3(0.8); };
  auto progress = [&](std::int64_t band, std::size_t i) {
    if (band == 0 && (i & 0xFFFF) == 0) check_interrupt(interrupter, 100.0 * double(i) / double(n));
  };

  if (input.texturing == nullptr) {
    draw_bands(img.height, [&](std::int64_t band, int y0, int y1) {
      for (std::size_t i = 0; i < n; ++i) {
        progress(band, i);
        const auto s = viewed(i);
        if (!s) continue;
        const glm::dvec3 shaded = glm::clamp(shade(surfel_colour(i), *s), 0.0, 1.0);
        rasterize(screen, *s, y0, y1, [&](std::size_t k, const Vec3&, double depth) {
          if (float(depth) <= img.depth[k]) return;
          img.depth[k] = float(depth);
          for (int c = 0; c < 3; ++c) img.pixels[3 * k + std::size_t(c)] = float(shaded[c]);
        });
      }
    });
  } else {
    // Visibility: the front surface's depth per pixel.
    draw_bands(img.height, [&](std::int64_t band, int y0, int y1) {
      for (std::size_t i = 0; i < n; ++i) {
        progress(band, i);
        if (const auto s = viewed(i))
          rasterize(screen, *s, y0, y1, [&](std::size_t k, const Vec3&, double depth) {
            img.depth[k] = std::max(img.depth[k], float(depth));
          });
      }
    });
    // Accumulation: every fragment near the front surface adds its weighted texel.
    const SurfelTexturing& tex = *input.texturing;
    const TextureSet& textures = *input.textures;
    std::vector<float> weights(pixel_count, 0.0f), sums(pixel_count * 3, 0.0f);
    const Vec3 step_x = cam.right / screen.scale, step_y = -cam.up / screen.scale; // one pixel right, down
    const double tolerance = std::max(options.depth_tolerance, 0.0);
    draw_bands(img.height, [&](std::int64_t band, int y0, int y1) {
      for (std::size_t i = 0; i < n; ++i) {
        progress(band, i);
        const auto s = viewed(i);
        if (!s) continue;
        const int id = tex.texture_ids[i];
        const bool textured = textures.has(id);
        const UvGradient& g = tex.gradients[i];
        const Vec2 duv_dx = g.apply(disc_step(cam, *s, step_x)), duv_dy = g.apply(disc_step(cam, *s, step_y));
        const glm::dvec3 flat = surfel_colour(i);
        const double falloff = s->r > 0.0 ? 4.0 / (s->r * s->r) : 0.0;
        const float near_front = float(tolerance * s->r);
        rasterize(screen, *s, y0, y1, [&](std::size_t k, const Vec3& q, double depth) {
          if (float(depth) < img.depth[k] - near_front) return; // behind the front surface
          const double w = std::exp(-falloff * glm::dot(q, q));
          const glm::dvec3 colour =
              shade(textured ? textures.sample(id, tex.uvs[i] + g.apply(q), duv_dx, duv_dy) : flat, *s);
          weights[k] += float(w);
          for (int c = 0; c < 3; ++c) sums[3 * k + std::size_t(c)] += float(w * colour[c]);
        });
      }
    });
    for (std::size_t k = 0; k < pixel_count; ++k)
      if (weights[k] > 0.0f)
        for (int c = 0; c < 3; ++c)
          img.pixels[3 * k + std::size_t(c)] = std::clamp(sums[3 * k + std::size_t(c)] / weights[k], 0.0f, 1.0f);
  }
  for (float& dep : img.depth)
    if (!std::isfinite(dep)) dep = std::numeric_limits<float>::infinity();
  if (interrupter != nullptr) interrupter->end();
  return img;
}

void write_image(const RgbImage& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != std::size_t(image.width) * std::size_t(image.height) * 3)
    throw usage_error(path + ": image has no pixels");
  AtomicFile file(path); // keeps the extension, which selects the format
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw internal_error(path + ": cannot write this image format: " + OIIO::geterror());
  const OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  if (!out->open(file.temporary_path().string(), spec))
    throw internal_error(path + ": cannot open for writing: " + out->geterror());
  if (!out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data()) || !out->close())
    throw internal_error(path + ": write failed: " + out->geterror());
  // Not every image writer reports a short write (a full disk, a file size limit): the image
  // is read back whole before it replaces the target.
  check_written_image(file.temporary_path().string(), spec, path);
  file.commit();
}

} // namespace levelset::texturemap
