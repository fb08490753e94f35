#include "picking.h"

#include <cmath>
#include <limits>

namespace surfeltex {

int pickSurfel(const SurfelData& data, const Ray& ray) {
  struct Hit {
    float t;
    float radius;
  };
  constexpr float inf = std::numeric_limits<float>::infinity();
  const std::size_t n = data.size();
  std::vector<Hit> hits(n, Hit{inf, 0.0f});
  float nearest = inf;
  for (std::size_t i = 0; i < n; ++i) {
    const QVector3D& c = data.positions[i];
    const QVector3D& normal = data.normals[i];
    const float r = data.radii[i];
    const float denom = QVector3D::dotProduct(ray.direction, normal);
    float t;
    if (std::fabs(denom) > 1e-6f) {
      t = QVector3D::dotProduct(c - ray.origin, normal) / denom;
      if ((ray.origin + t * ray.direction - c).lengthSquared() > r * r) continue;
    } else { // edge-on: hit if the ray passes within the radius of the centre
      t = QVector3D::dotProduct(c - ray.origin, ray.direction);
      if ((ray.origin + t * ray.direction - c).lengthSquared() > r * r) continue;
    }
    if (t <= 0.0f) continue;
    hits[i] = {t, r};
    nearest = std::min(nearest, t);
  }
  if (nearest == inf) return -1;
  int best = -1;
  float bestDistance = inf;
  for (std::size_t i = 0; i < n; ++i) {
    if (hits[i].t > nearest + 2.0f * hits[i].radius) continue;
    const QVector3D& c = data.positions[i];
    const float along = QVector3D::dotProduct(c - ray.origin, ray.direction);
    const float distance = (ray.origin + along * ray.direction - c).lengthSquared();
    if (distance < bestDistance) {
      bestDistance = distance;
      best = static_cast<int>(i);
    }
  }
  return best;
}

} // namespace surfeltex
