// Spherical parameterization: second evolution to the sphere and spherical coordinates.
#include "levelset/spheremap/parameterization.h"

#include "levelset/base/error.h"
#include "levelset/base/parallel.h"
#include "levelset/base/spherical.h"
#include "levelset/surfels/cloud.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace levelset::spheremap {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

Vec3 unit_or_throw(const Vec3& v, const char* what) {
  const double len = glm::length(v);
  if (!(len > 1e-300) || !std::isfinite(len)) throw usage_error(std::string(what) + " is zero or not finite");
  return v / len;
}

/// Smallest t >= 0 with |x + t n - c| = R (x inside the sphere); falls back to radial if x is outside.
Vec3 ray_cast_direction(const Vec3& x, const Vec3& n, const Vec3& c, double radius) {
  const Vec3 o = x - c;
  // |o + t n|^2 = R^2  ->  t^2 + 2 (o.n) t + (|o|^2 - R^2) = 0
  const double b = glm::dot(o, n);
  const double cc = glm::dot(o, o) - radius * radius;
  const double disc = b * b - cc;
  if (cc > 0.0 || disc < 0.0) return glm::normalize(o); // outside the sphere: radial
  const double t = -b + std::sqrt(disc);
  return glm::normalize(o + t * n);
}

std::string vec3_text(const Vec3& v) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.6g, %.6g, %.6g)", v.x, v.y, v.z);
  return text;
}

/// The frame's axes as `options` set them: a surfel's direction (`surfel_direction(index, what)`),
/// else the axis given, else the automatic one of `positions` weighted by `radii`.
template <typename SurfelDirection>
SphereFrame frame_of(const ParameterizationOptions& options, const Vec3& center, double radius,
                     SurfelDirection surfel_direction, std::span<const Vec3> positions,
                     std::span<const double> radii) {
  const Vec3 pole = options.pole_surfel ? surfel_direction(*options.pole_surfel, "pole")
                    : options.pole      ? *options.pole
                                        : automatic_pole(positions, radii);
  const Vec3 zero = options.zero_surfel ? surfel_direction(*options.zero_surfel, "phi = 0")
                    : options.zero      ? *options.zero
                                        : automatic_zero(pole);
  if (options.pole_automatic() && glm::length(glm::cross(glm::normalize(pole), glm::normalize(zero))) < 1e-9)
    throw usage_error("the automatic pole axis " + vec3_text(pole) +
                      " is parallel to the phi = 0 direction; give the pole axis too");
  return SphereFrame::from_axes(center, pole, zero, radius);
}

} // namespace

std::span<const EnumName<SphereProjection>> projection_names() {
  static constexpr EnumName<SphereProjection> kNames[] = {
      {SphereProjection::Radial, "radial", "radial projection from the centre (one-to-one on star-shaped surfaces)"},
      {SphereProjection::RayCast, "raycast", "ray cast along the normal to the bounding sphere"},
      {SphereProjection::Normal, "normal", "constant-speed normal motion, the Gauss map (one-to-one on convex surfaces)"},
      {SphereProjection::Harmonic, "harmonic",
       "field lines of a harmonic field out to a sphere (any genus-0 shape, no first evolution)"},
      {SphereProjection::Tutte, "tutte",
       "Tutte embedding of the surfels' neighbour graph (any genus-0 shape, no first evolution)"},
      {SphereProjection::Hierarchical, "hierarchical",
       "coarse-to-fine embedding of that graph, which does not crowd thin parts"},
  };
  return kNames;
}

std::string_view to_string(SphereProjection p) { return enum_name(projection_names(), p); }
SphereProjection projection_from_string(std::string_view s) {
  return enum_from_name(projection_names(), s, "sphere projection");
}
std::string_view description(SphereProjection p) { return enum_description(projection_names(), p); }

std::span<const EnumName<UvLayout>> uv_layout_names() {
  static constexpr EnumName<UvLayout> kNames[] = {
      {UvLayout::ThetaPhi, "theta-phi", "(u, v) = (theta / pi, phi / 2 pi)"},
      {UvLayout::PhiTheta, "phi-theta", "(u, v) = (phi / 2 pi, theta / pi): equirectangular images"},
  };
  return kNames;
}

std::string_view to_string(UvLayout l) { return enum_name(uv_layout_names(), l); }
UvLayout uv_layout_from_string(std::string_view s) { return enum_from_name(uv_layout_names(), s, "uv layout"); }
std::string_view description(UvLayout l) { return enum_description(uv_layout_names(), l); }

SphereFrame SphereFrame::from_axes(const Vec3& center, const Vec3& pole, const Vec3& zero, double radius) {
  SphereFrame f;
  f.center = center;
  f.radius = radius;
  f.pole = unit_or_throw(pole, "pole axis");
  const Vec3 z = unit_or_throw(zero, "phi = 0 direction");
  const Vec3 ortho = z - glm::dot(z, f.pole) * f.pole;
  if (glm::length(ortho) < 1e-9) throw usage_error("pole axis and phi = 0 direction are parallel");
  f.zero = glm::normalize(ortho);
  return f;
}

Vec2 SphereFrame::angles(const Vec3& direction) const { return spherical_angles(direction, pole, zero); }

Vec3 SphereFrame::direction(const Vec2& theta_phi) const { return spherical_direction(theta_phi, pole, zero); }

Vec2 default_uv(const Vec2& tp, UvLayout layout) {
  const Vec2 uv{tp.x / std::numbers::pi, tp.y / kTwoPi};
  return layout == UvLayout::ThetaPhi ? uv : Vec2{uv.y, uv.x};
}

Vec2 Parameterization::default_uv(std::size_t i) const { return spheremap::default_uv(angles(i), layout); }

Vec3 centroid(const std::vector<Vec3>& points) {
  if (points.empty()) throw usage_error("centroid of an empty point set");
  Vec3 sum{0.0};
  for (const Vec3& p : points) sum += p;
  return sum / double(points.size());
}

double star_shaped_fraction(const TrackedSurface& surface, const Vec3& center) {
  if (surface.positions.empty()) return 0.0;
  std::size_t good = 0;
  for (std::size_t i = 0; i < surface.positions.size(); ++i)
    if (glm::dot(surface.normals[i], surface.positions[i] - center) > 0.0) ++good;
  return double(good) / double(surface.positions.size());
}

Parameterization parameterization_from_directions(std::vector<Vec3> directions, const std::vector<Vec3>& positions,
                                                 const ParameterizationOptions& options, std::span<const double> radii) {
  if (directions.size() != positions.size())
    throw bad_input(std::to_string(directions.size()) + " directions for " + std::to_string(positions.size()) +
                    " surfels");
  Parameterization p;
  p.projection = options.projection;
  p.layout = options.layout;
  p.directions = std::move(directions);
  const Vec3 c = options.center.value_or(centroid(positions));
  auto surfel_direction = [&](std::size_t surfel, const char* what) {
    if (surfel >= p.directions.size())
      throw bad_input(std::string(what) + " surfel " + std::to_string(surfel) + " out of range");
    return p.directions[surfel];
  };
  double radius = 0.0;
  for (const Vec3& x : positions) radius = std::max(radius, glm::length(x - c));
  p.frame = frame_of(options, c, radius, surfel_direction, positions, radii);
  return p;
}

namespace {

/// The frame of a parameterization of `surface` (centre, pole, phi = 0, radius) as set by `options`.
SphereFrame sphere_frame(const TrackedSurface& surface, const ParameterizationOptions& options) {
  const std::size_t n = surface.positions.size();
  if (n == 0) throw usage_error("parameterize: no surfels");
  const Vec3 c = options.center.value_or(centroid(surface.positions));
  double radius = 0.0;
  for (const Vec3& p : surface.positions) radius = std::max(radius, glm::length(p - c));
  radius *= 1.0 + 1e-6;

  auto surfel_direction = [&](std::size_t index, const char* what) {
    if (index >= n)
      throw usage_error(std::string(what) + " surfel " + std::to_string(index) + " out of range (" +
                        std::to_string(n) + " surfels)");
    return surface.positions[index] - c;
  };
  return frame_of(options, c, radius, surfel_direction, surface.positions, surface.radii);
}

} // namespace

Parameterization parameterize(const TrackedSurface& surface, const ParameterizationOptions& options,
                              Interrupter* interrupter, ProjectionStats* stats, const surfelgraph::SurfaceFans* fans,
                              const surfelgraph::PlanarSurfelGraph* graph) {
  const std::size_t n = surface.positions.size();
  if (n == 0) throw usage_error("parameterize: no surfels");
  if (surface.normals.size() != n)
    throw usage_error("parameterize: " + std::to_string(n) + " positions but " +
                                std::to_string(surface.normals.size()) + " normals");
  Parameterization result;
  result.frame = sphere_frame(surface, options);
  const Vec3 c = result.frame.center;
  const double radius = result.frame.radius;
  result.projection = options.projection;
  result.layout = options.layout;
  result.directions.resize(n);
  if (options.projection == SphereProjection::Harmonic) {
    if (!surface.radii.empty() && surface.radii.size() != n)
      throw usage_error("parameterize: " + std::to_string(n) + " positions but " +
                                  std::to_string(surface.radii.size()) + " radii");
    const std::vector<double> radii = surface.radii.empty() ? surfels::estimate_radii(surface.positions) : surface.radii;
    result.directions = harmonic_directions(surface.positions, surface.normals, radii, c, options.harmonic,
                                            interrupter, stats != nullptr ? &stats->harmonic : nullptr);
    return result;
  }
  if (options.projection == SphereProjection::Tutte) {
    TutteStats* tutte = stats != nullptr ? &stats->tutte : nullptr;
    result.directions = fans != nullptr
                            ? tutte_directions(*fans, surface.positions, surface.normals, c, interrupter, tutte, graph)
                            : tutte_directions(surface.positions, surface.normals, c, interrupter, tutte);
    return result;
  }
  if (options.projection == SphereProjection::Hierarchical) {
    HierarchicalStats* hierarchical = stats != nullptr ? &stats->hierarchical : nullptr;
    result.directions =
        fans != nullptr
            ? hierarchical_directions(*fans, surface.positions, surface.normals, c, interrupter, hierarchical, graph)
            : hierarchical_directions(surface.positions, surface.normals, c, interrupter, hierarchical);
    return result;
  }

  if (interrupter != nullptr) interrupter->start("sphere projection");
  const std::int64_t chunk = 4096;
  const std::int64_t chunks = (std::int64_t(n) + chunk - 1) / chunk;
  for (std::int64_t first_chunk = 0; first_chunk < chunks; first_chunk += 16) {
    check_interrupt(interrupter, 100.0 * double(first_chunk) / double(chunks));
    const std::int64_t begin = first_chunk * chunk;
    const std::int64_t end = std::min<std::int64_t>(std::int64_t(n), (first_chunk + 16) * chunk);
    parallel_for(begin, end, 1024, [&](std::int64_t i) {
      const Vec3& x = surface.positions[std::size_t(i)];
      const Vec3 nrm = glm::normalize(surface.normals[std::size_t(i)]);
      Vec3 d(0.0);
      switch (options.projection) {
      case SphereProjection::Radial: d = x - c; break;
      case SphereProjection::RayCast: d = ray_cast_direction(x, nrm, c, radius); break;
      case SphereProjection::Normal: d = nrm; break;
      case SphereProjection::Harmonic:
      case SphereProjection::Tutte:
      case SphereProjection::Hierarchical: break; // handled above
      }
      const double len = glm::length(d);
      result.directions[std::size_t(i)] = len > 0.0 ? d / len : result.frame.pole;
    });
  }
  if (interrupter != nullptr) interrupter->end();
  return result;
}

} // namespace levelset::spheremap
