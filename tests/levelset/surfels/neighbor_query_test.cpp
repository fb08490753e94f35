// NeighborQuery against a brute-force oracle on random points.
#include "levelset/surfels/neighbor_query.h"

#include "levelset/base/error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace levelset::surfels {
namespace {

std::vector<Vec3> random_points(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> points(n);
  for (Vec3& p : points) p = Vec3(u(rng), u(rng), u(rng));
  return points;
}

std::vector<Neighbor> brute_force(const std::vector<Vec3>& points, const Vec3& q) {
  std::vector<Neighbor> all;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 d = points[i] - q;
    all.push_back({i, d.x * d.x + d.y * d.y + d.z * d.z});
  }
  std::sort(all.begin(), all.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.distance_squared < b.distance_squared;
  });
  return all;
}

TEST(NeighborQuery, KnnMatchesBruteForce) {
  const auto points = random_points(2000, 1);
  const NeighborQuery query(points);
  EXPECT_EQ(query.size(), points.size());
  const auto queries = random_points(200, 2);
  for (const Vec3& q : queries) {
    const auto expected = brute_force(points, q);
    for (std::size_t k : {std::size_t(1), std::size_t(8), std::size_t(100)}) {
      const auto found = query.knn(q, k);
      ASSERT_EQ(found.size(), k);
      for (std::size_t i = 0; i < k; ++i) {
        EXPECT_EQ(found[i].index, expected[i].index);
        EXPECT_DOUBLE_EQ(found[i].distance_squared, expected[i].distance_squared);
      }
    }
    EXPECT_EQ(query.nearest(q), expected[0].index);
  }
}

TEST(NeighborQuery, SpanFormMatchesVectorForm) {
  const auto points = random_points(500, 3);
  const NeighborQuery query(points);
  Neighbor buffer[12];
  const Vec3 q(0.1, -0.2, 0.3);
  const std::size_t n = query.knn(q, std::span<Neighbor>(buffer, 12));
  const auto expected = query.knn(q, 12);
  ASSERT_EQ(n, expected.size());
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(buffer[i].index, expected[i].index);
}

TEST(NeighborQuery, RadiusMatchesBruteForceAndIsSorted) {
  const auto points = random_points(3000, 4);
  const NeighborQuery query(points);
  std::vector<Neighbor> found;
  for (const Vec3& q : random_points(100, 5)) {
    const double r = 0.2;
    query.radius(q, r, found);
    std::vector<std::size_t> expected;
    for (const Neighbor& nb : brute_force(points, q))
      if (nb.distance_squared < r * r) expected.push_back(nb.index);
    ASSERT_EQ(found.size(), expected.size());
    for (std::size_t i = 0; i < found.size(); ++i) {
      EXPECT_EQ(found[i].index, expected[i]); // both sorted by distance
      EXPECT_LT(found[i].distance_squared, r * r);
    }
  }
}

TEST(NeighborQuery, KLargerThanSetReturnsAll) {
  const std::vector<Vec3> points{{0, 0, 0}, {1, 0, 0}, {0, 2, 0}};
  const NeighborQuery query(points);
  const auto found = query.knn(Vec3(0.9, 0, 0), 10);
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0].index, 1u);
  EXPECT_EQ(found[1].index, 0u);
  EXPECT_EQ(found[2].index, 2u);
  EXPECT_DOUBLE_EQ(found[2].distance_squared, 0.81 + 4.0);
}

TEST(NeighborQuery, EmptySet) {
  const std::vector<Vec3> points;
  const NeighborQuery query(points);
  EXPECT_EQ(query.size(), 0u);
  EXPECT_TRUE(query.knn(Vec3(0.0), 4).empty());
  EXPECT_TRUE(query.radius(Vec3(0.0), 1.0).empty());
  EXPECT_THROW((void)query.nearest(Vec3(0.0)), levelset::Error);
}

TEST(NeighborQuery, MovedQueryStillWorks) {
  const auto points = random_points(100, 6);
  NeighborQuery a(points);
  NeighborQuery b(std::move(a));
  EXPECT_EQ(b.knn(points[17], 1).at(0).index, 17u);
}

} // namespace
} // namespace levelset::surfels
