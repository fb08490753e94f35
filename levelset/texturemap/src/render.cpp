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

  Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const Vec3& p : pos) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const Camera cam = make_camera(options.view, 0.5 * (lo + hi));
  auto radius_of = [&](std::size_t i) { return input.radii != nullptr ? std::max((*input.radii)[i], 0.0) : 0.0; };

  // Fit the projected extent (with splat radii) into the image, keeping the aspect ratio.
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = pos[i] - cam.center;
    const double x = glm::dot(d, cam.right), y = glm::dot(d, cam.up), r = radius_of(i);
    xmin = std::min(xmin, x - r);
    xmax = std::max(xmax, x + r);
    ymin = std::min(ymin, y - r);
    ymax = std::max(ymax, y + r);
  }
  const double usable = 1.0 - 2.0 * std::clamp(options.margin, 0.0, 0.45);
  const double extent_x = std::max(xmax - xmin, 1e-300), extent_y = std::max(ymax - ymin, 1e-300);
  const double scale = std::min(usable * img.width / extent_x, usable * img.height / extent_y); // pixels per unit
  const double cx = 0.5 * (xmin + xmax), cy = 0.5 * (ymin + ymax);
  auto to_px = [&](double x) { return (x - cx) * scale + 0.5 * img.width; };
  auto to_py = [&](double y) { return 0.5 * img.height - (y - cy) * scale; };

  const int bands = std::max(1, std::min(img.height, 4 * thread_count()));
  const int band_height = (img.height + bands - 1) / bands;
  const double ambient = std::clamp(options.ambient, 0.0, 1.0);
  parallel_for(0, bands, 1, [&](std::int64_t band) {
    const int y0 = int(band) * band_height, y1 = std::min(img.height, y0 + band_height);
    for (std::size_t i = 0; i < n; ++i) {
      if (band == 0 && (i & 0xFFFF) == 0) check_interrupt(interrupter, 100.0 * double(i) / double(n));
      const Vec3 normal = glm::normalize(nrm[i]);
      const double facing = glm::dot(normal, cam.back);
      if (facing < -0.2) continue; // clearly back-facing: hidden on a closed surface
      const Vec3 d = pos[i] - cam.center;
      const double sx = glm::dot(d, cam.right), sy = glm::dot(d, cam.up), sz = glm::dot(d, cam.back);
      const double r = radius_of(i);
      const double rpx = std::max(r * scale, 0.5);
      const double px = to_px(sx), py = to_py(sy);
      const int ya = std::max(y0, int(std::floor(py - rpx))), yb = std::min(y1 - 1, int(std::ceil(py + rpx)));
      if (ya > yb) continue;
      const int xa = std::max(0, int(std::floor(px - rpx))), xb = std::min(img.width - 1, int(std::ceil(px + rpx)));
      glm::dvec3 colour(0.8);
      if (input.colours != nullptr && !input.colours->empty()) colour = (*input.colours)[i];
      const glm::dvec3 shaded = colour * (ambient + (1.0 - ambient) * std::abs(facing));
      for (int y = ya; y <= yb; ++y) {
        for (int x = xa; x <= xb; ++x) {
          // Pixel centre on the screen plane; intersect the view ray with the disc's plane.
          const double qx = (x + 0.5 - 0.5 * img.width) / scale + cx - sx;
          const double qy = (0.5 * img.height - (y + 0.5)) / scale + cy - sy;
          double depth = sz;
          if (r * scale >= 0.5) {
            const Vec3 offset = qx * cam.right + qy * cam.up; // from the centre, in the screen plane
            double t = 0.0;
            if (std::abs(facing) > 1e-3) t = -glm::dot(offset, normal) / facing;
            const Vec3 q = offset + t * cam.back;
            if (glm::dot(q, q) > r * r) continue;
            depth = sz + t;
          } else if (std::abs(x + 0.5 - px) > 0.5 || std::abs(y + 0.5 - py) > 0.5) {
            continue; // sub-pixel splat: only its centre pixel
          }
          const std::size_t k = std::size_t(y) * std::size_t(img.width) + std::size_t(x);
          if (float(depth) <= img.depth[k]) continue;
          img.depth[k] = float(depth);
          for (int c = 0; c < 3; ++c) img.pixels[3 * k + std::size_t(c)] = float(std::clamp(shaded[c], 0.0, 1.0));
        }
      }
    }
  });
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
