#include "levelset/surfels/neighbor_query.h"
#include "levelset/base/error.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace levelset::surfels {

namespace {

/// nanoflann dataset adaptor over the borrowed points (no copy).
struct PointAdaptor {
  std::span<const Vec3> points;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points.size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t index, std::size_t dim) const {
    return points[index][static_cast<glm::length_t>(dim)];
  }
  template <class BoundingBox> bool kdtree_get_bbox(BoundingBox& /*bb*/) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointAdaptor>,
                                                 PointAdaptor, 3, std::size_t>;

} // namespace

struct NeighborQuery::Impl {
  PointAdaptor adaptor;
  Tree tree;
  Impl(std::span<const Vec3> points, std::size_t leaf_size)
      : adaptor{points}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size)) {}
};

NeighborQuery::NeighborQuery(std::span<const Vec3> points, std::size_t leaf_size)
    : points_(points) {
  if (leaf_size == 0) throw usage_error("NeighborQuery: leaf_size must be positive");
  if (!points.empty()) impl_ = std::make_unique<Impl>(points, leaf_size);
}

NeighborQuery::~NeighborQuery() = default;
NeighborQuery::NeighborQuery(NeighborQuery&&) noexcept = default;
NeighborQuery& NeighborQuery::operator=(NeighborQuery&&) noexcept = default;

std::size_t NeighborQuery::size() const { return points_.size(); }

std::size_t NeighborQuery::knn(const Vec3& query, std::size_t k, std::vector<Neighbor>& out) const {
  out.clear();
  if (!impl_ || k == 0) return 0;
  k = std::min(k, points_.size());
  // Small fixed buffers on the stack for the common k; heap for larger requests.
  constexpr std::size_t kStack = 64;
  std::size_t stack_index[kStack];
  double stack_dist[kStack];
  std::vector<std::size_t> heap_index;
  std::vector<double> heap_dist;
  std::size_t* index = stack_index;
  double* dist = stack_dist;
  if (k > kStack) {
    heap_index.resize(k);
    heap_dist.resize(k);
    index = heap_index.data();
    dist = heap_dist.data();
  }
  const double q[3] = {query.x, query.y, query.z};
  nanoflann::KNNResultSet<double, std::size_t> result(k);
  result.init(index, dist);
  impl_->tree.findNeighbors(result, q, nanoflann::SearchParams());
  const std::size_t found = result.size();
  out.reserve(found);
  for (std::size_t i = 0; i < found; ++i) out.push_back({index[i], dist[i]});
  return found;
}

std::size_t NeighborQuery::knn(const Vec3& query, std::span<Neighbor> out) const {
  if (!impl_ || out.empty()) return 0;
  const std::size_t k = std::min(out.size(), points_.size());
  constexpr std::size_t kStack = 64;
  if (k > kStack) {
    std::vector<Neighbor> found;
    knn(query, k, found);
    std::copy(found.begin(), found.end(), out.begin());
    return found.size();
  }
  std::size_t index[kStack];
  double dist[kStack];
  const double q[3] = {query.x, query.y, query.z};
  nanoflann::KNNResultSet<double, std::size_t> result(k);
  result.init(index, dist);
  impl_->tree.findNeighbors(result, q, nanoflann::SearchParams());
  const std::size_t found = result.size();
  for (std::size_t i = 0; i < found; ++i) out[i] = {index[i], dist[i]};
  return found;
}

std::vector<Neighbor> NeighborQuery::knn(const Vec3& query, std::size_t k) const {
  std::vector<Neighbor> out;
  knn(query, k, out);
  return out;
}

std::size_t NeighborQuery::radius(const Vec3& query, double radius,
                                  std::vector<Neighbor>& out) const {
  out.clear();
  if (!impl_ || !(radius > 0.0)) return 0;
  // nanoflann's L2 metrics work with squared distances, also for the search radius.
  std::vector<std::pair<std::size_t, double>> found;
  const double q[3] = {query.x, query.y, query.z};
  impl_->tree.radiusSearch(q, radius * radius, found, nanoflann::SearchParams(32, 0.0f, true));
  out.reserve(found.size());
  for (const auto& [index, dist2] : found) out.push_back({index, dist2});
  return out.size();
}

std::vector<Neighbor> NeighborQuery::radius(const Vec3& query, double r) const {
  std::vector<Neighbor> out;
  radius(query, r, out);
  return out;
}

std::size_t NeighborQuery::nearest(const Vec3& query) const {
  if (!impl_) throw internal_error("NeighborQuery::nearest: the point set is empty");
  std::size_t index = 0;
  double dist = 0.0;
  nanoflann::KNNResultSet<double, std::size_t> result(1);
  result.init(&index, &dist);
  const double q[3] = {query.x, query.y, query.z};
  impl_->tree.findNeighbors(result, q, nanoflann::SearchParams());
  return index;
}

} // namespace levelset::surfels
