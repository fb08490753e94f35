// The default frame of the parameter sphere (see automatic_frame.h).
#include "levelset/spheremap/automatic_frame.h"

#include "levelset/base/error.h"

#include <Eigen/Dense>
#include <glm/geometric.hpp>

#include <cmath>
#include <string>

namespace levelset::spheremap {

Vec3 automatic_pole(std::span<const Vec3> positions, std::span<const double> radii) {
  if (positions.empty()) throw usage_error("automatic pole: no surfels");
  if (!radii.empty() && radii.size() != positions.size())
    throw usage_error("automatic pole: " + std::to_string(positions.size()) + " positions but " +
                      std::to_string(radii.size()) + " radii");
  // Serial sums in surfel order: the same axis at any thread count.
  auto weight = [&](std::size_t i) { return radii.empty() ? 1.0 : radii[i] * radii[i]; };
  auto point = [&](std::size_t i) { return Eigen::Vector3d(positions[i].x, positions[i].y, positions[i].z); };
  double total = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < positions.size(); ++i) {
    total += weight(i);
    mean += weight(i) * point(i);
  }
  if (!(total > 0.0)) return {0, 0, 1}; // all radii zero: no area to weigh
  mean /= total;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Eigen::Vector3d d = point(i) - mean;
    covariance += weight(i) * d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance / total);
  const Eigen::Vector3d values = eigen.eigenvalues(); // ascending
  if (!(values[2] > kPoleAxisTie * values[1])) return {0, 0, 1};
  Vec3 axis = glm::normalize(Vec3(eigen.eigenvectors()(0, 2), eigen.eigenvectors()(1, 2), eigen.eigenvectors()(2, 2)));
  int largest = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(axis[k]) > std::abs(axis[largest])) largest = k;
  return axis[largest] < 0.0 ? -axis : axis;
}

Vec3 automatic_zero(const Vec3& pole) {
  const double length = glm::length(pole);
  if (!(length > 1e-300) || !std::isfinite(length)) throw usage_error("pole axis is zero or not finite");
  const Vec3 p = pole / length;
  const Vec3 away = std::abs(p.z) > kPoleNearZ ? Vec3(1, 0, 0) : Vec3(0, 0, -1);
  return glm::normalize(away - glm::dot(away, p) * p);
}

} // namespace levelset::spheremap
