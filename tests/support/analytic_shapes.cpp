#include "support/analytic_shapes.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace levelset::testing {

AnalyticShape::AnalyticShape(double seed_spacing) : seed_spacing_(seed_spacing) {
  if (!(seed_spacing > 0.0)) throw std::invalid_argument("AnalyticShape: seed spacing must be positive");
}

const std::vector<Vec3>& AnalyticShape::seed_points() const { return seeds_; }

void AnalyticShape::compute_seeds() {
  Vec3 lo, hi;
  bounds(lo, hi);
  const double s = seed_spacing_;
  lo -= Vec3(s);
  hi += Vec3(s);
  const numerics::Index3 n = numerics::Index3(glm::ceil((hi - lo) / s)) + numerics::Index3(1);
  seeds_.clear();
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        Vec3 p = lo + s * Vec3(i, j, k);
        double d = distance(p);
        if (std::abs(d) > s) continue;
        // two Newton-like projection steps with a numerical gradient
        for (int it = 0; it < 2; ++it) {
          const double e = 1e-4 * s;
          const Vec3 g((distance(p + Vec3(e, 0, 0)) - distance(p - Vec3(e, 0, 0))) / (2 * e),
                       (distance(p + Vec3(0, e, 0)) - distance(p - Vec3(0, e, 0))) / (2 * e),
                       (distance(p + Vec3(0, 0, e)) - distance(p - Vec3(0, 0, e))) / (2 * e));
          const double len2 = glm::dot(g, g);
          if (len2 < 1e-12) break;
          p -= d * g / len2;
          d = distance(p);
        }
        seeds_.push_back(p);
      }
}

SphereShape::SphereShape(const Vec3& center, double radius, double seed_spacing)
    : AnalyticShape(seed_spacing), center_(center), radius_(radius) {
  if (!(radius > 0.0)) throw std::invalid_argument("SphereShape: radius must be positive");
  compute_seeds();
}
double SphereShape::distance(const Vec3& p) const { return glm::length(p - center_) - radius_; }
void SphereShape::bounds(Vec3& lower, Vec3& upper) const {
  lower = center_ - Vec3(radius_);
  upper = center_ + Vec3(radius_);
}
double SphereShape::volume() const { return 4.0 / 3.0 * M_PI * radius_ * radius_ * radius_; }

TorusShape::TorusShape(const Vec3& center, double major_radius, double minor_radius, double seed_spacing)
    : AnalyticShape(seed_spacing), center_(center), major_(major_radius), minor_(minor_radius) {
  if (!(minor_radius > 0.0) || !(major_radius > minor_radius))
    throw std::invalid_argument("TorusShape: need major radius > minor radius > 0");
  compute_seeds();
}
double TorusShape::distance(const Vec3& p) const {
  const Vec3 q = p - center_;
  const double rho = std::sqrt(q.x * q.x + q.y * q.y) - major_;
  return std::sqrt(rho * rho + q.z * q.z) - minor_;
}
void TorusShape::bounds(Vec3& lower, Vec3& upper) const {
  const double r = major_ + minor_;
  lower = center_ - Vec3(r, r, minor_);
  upper = center_ + Vec3(r, r, minor_);
}
double TorusShape::volume() const { return 2.0 * M_PI * M_PI * major_ * minor_ * minor_; }

double capsule_distance(const Vec3& p, const Vec3& a, const Vec3& b, double r) {
  const Vec3 ab = b - a;
  const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
  return glm::length(p - (a + t * ab)) - r;
}

DumbbellShape::DumbbellShape(const Vec3& center, double half_distance, double ball_radius, double neck_radius,
                             double seed_spacing)
    : AnalyticShape(seed_spacing), center_(center), half_distance_(half_distance), ball_radius_(ball_radius),
      neck_radius_(neck_radius) {
  if (!(ball_radius > 0.0) || !(neck_radius > 0.0) || !(neck_radius < ball_radius) ||
      !(half_distance > 0.0))
    throw std::invalid_argument("DumbbellShape: need ball radius > neck radius > 0, half distance > 0");
  compute_seeds();
}
double DumbbellShape::distance(const Vec3& p) const {
  const Vec3 a = center_ - Vec3(half_distance_, 0, 0), b = center_ + Vec3(half_distance_, 0, 0);
  const double balls = std::min(glm::length(p - a), glm::length(p - b)) - ball_radius_;
  return std::min(balls, capsule_distance(p, a, b, neck_radius_));
}
void DumbbellShape::bounds(Vec3& lower, Vec3& upper) const {
  lower = center_ - Vec3(half_distance_ + ball_radius_, ball_radius_, ball_radius_);
  upper = center_ + Vec3(half_distance_ + ball_radius_, ball_radius_, ball_radius_);
}
double DumbbellShape::volume() const {
  const double r = ball_radius_, n = neck_radius_;
  const double gap = std::max(0.0, 2.0 * half_distance_ - 2.0 * std::sqrt(r * r - n * n));
  return 2.0 * (4.0 / 3.0) * M_PI * r * r * r + M_PI * n * n * gap;
}

StarShape::StarShape(const Vec3& center, double core_radius, double arm_radius, double arm_length,
                     double seed_spacing)
    : AnalyticShape(seed_spacing), center_(center), core_(core_radius), arm_radius_(arm_radius),
      arm_length_(arm_length) {
  if (!(core_radius > 0.0) || !(arm_radius > 0.0) || !(arm_length > core_radius))
    throw std::invalid_argument("StarShape: need arm length > core radius > 0 and arm radius > 0");
  compute_seeds();
}
double StarShape::distance(const Vec3& p) const {
  double d = glm::length(p - center_) - core_;
  for (int axis = 0; axis < 3; ++axis)
    for (int s = -1; s <= 1; s += 2) {
      Vec3 tip(0.0);
      tip[axis] = s * (arm_length_ - arm_radius_);
      d = std::min(d, capsule_distance(p, center_, center_ + tip, arm_radius_));
    }
  return d;
}
void StarShape::bounds(Vec3& lower, Vec3& upper) const {
  lower = center_ - Vec3(arm_length_);
  upper = center_ + Vec3(arm_length_);
}
double StarShape::volume() const {
  const double arm = M_PI * arm_radius_ * arm_radius_ * std::max(0.0, arm_length_ - arm_radius_ - core_) +
                     2.0 / 3.0 * M_PI * arm_radius_ * arm_radius_ * arm_radius_;
  return 4.0 / 3.0 * M_PI * core_ * core_ * core_ + 6.0 * arm;
}

} // namespace levelset::testing
