#include "levelset/base/spherical.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

namespace levelset {

Vec2 spherical_angles(const Vec3& direction, const Vec3& pole, const Vec3& zero) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const Vec3 y = glm::cross(pole, zero);
  const double cz = glm::dot(direction, pole);
  const double cx = glm::dot(direction, zero);
  const double cy = glm::dot(direction, y);
  const double theta = std::atan2(std::sqrt(cx * cx + cy * cy), cz);
  double phi = std::atan2(cy, cx);
  if (phi < 0.0) phi += kTwoPi;
  if (phi >= kTwoPi) phi = 0.0;
  return {theta, phi};
}

Vec3 spherical_direction(const Vec2& theta_phi, const Vec3& pole, const Vec3& zero) {
  const Vec3 y = glm::cross(pole, zero);
  const double s = std::sin(theta_phi.x);
  return s * std::cos(theta_phi.y) * zero + s * std::sin(theta_phi.y) * y + std::cos(theta_phi.x) * pole;
}

} // namespace levelset
