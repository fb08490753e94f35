#pragma once
/// @file neighbor_query.h
/// @brief k-nearest and radius queries over a borrowed array of 3D points (a KD-tree).
///
/// The project's own interface to the KD-tree library (nanoflann 1.4.3 underneath; its
/// types never appear here, so callers do not depend on its version-specific API).
/// The points are borrowed: the array must outlive the query object and must not change
/// while it exists. All query methods are const and thread-safe.

#include "levelset/base/vec.h"

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

namespace levelset::surfels {

/// One query result: index into the borrowed point array and squared Euclidean distance.
struct Neighbor {
  std::size_t index = 0;
  double distance_squared = 0.0;
};

class NeighborQuery {
public:
  /// Builds the tree over `points` (borrowed, not copied). An empty span is allowed:
  /// every query then returns nothing.
  /// @param leaf_size maximum number of points per tree leaf (nanoflann's default is 10).
  explicit NeighborQuery(std::span<const Vec3> points, std::size_t leaf_size = 10);
  ~NeighborQuery();
  NeighborQuery(NeighborQuery&&) noexcept;
  NeighborQuery& operator=(NeighborQuery&&) noexcept;
  NeighborQuery(const NeighborQuery&) = delete;
  NeighborQuery& operator=(const NeighborQuery&) = delete;

  /// Number of indexed points.
  [[nodiscard]] std::size_t size() const;
  /// The borrowed points.
  [[nodiscard]] std::span<const Vec3> points() const { return points_; }

  /// The min(k, size()) nearest points to `query`, closest first, written to `out`
  /// (cleared first; reuse it across calls to avoid allocations). @return out.size().
  std::size_t knn(const Vec3& query, std::size_t k, std::vector<Neighbor>& out) const;
  /// Convenience overload returning a new vector.
  [[nodiscard]] std::vector<Neighbor> knn(const Vec3& query, std::size_t k) const;
  /// Allocation-free form: the min(out.size(), size()) nearest points, closest first, in
  /// the front of `out`. @return the number written.
  std::size_t knn(const Vec3& query, std::span<Neighbor> out) const;

  /// All points with |p - query| < radius, closest first, written to `out` (cleared first).
  /// @return out.size().
  std::size_t radius(const Vec3& query, double radius, std::vector<Neighbor>& out) const;
  /// Convenience overload returning a new vector.
  [[nodiscard]] std::vector<Neighbor> radius(const Vec3& query, double radius) const;

  /// Index of the nearest point. @throw Error (Internal) if the set is empty.
  [[nodiscard]] std::size_t nearest(const Vec3& query) const;

private:
  struct Impl;
  std::span<const Vec3> points_;
  std::unique_ptr<Impl> impl_;
};

} // namespace levelset::surfels
