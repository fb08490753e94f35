// The radius policy: given radii kept, missing or non-positive ones estimated from the spacing.
#include "levelset/surfels/cloud.h"

#include "levelset/base/error.h"
#include "support/test_models.h"

#include <gtest/gtest.h>

using namespace levelset;
using namespace levelset::surfels;

TEST(SurfelCloud, CompleteRadiiKeepsGivenRadiiAndEstimatesTheRest) {
  SurfelCloud m = mapping_test::fibonacci_sphere(400);
  const std::vector<double> given = m.radii;
  const std::vector<double> estimated = estimate_radii(m.positions);
  m.radii[3] = 0.0;
  m.radii[7] = -1.0;
  complete_radii(m);
  EXPECT_EQ(m.radii[0], given[0]);
  EXPECT_EQ(m.radii[3], estimated[3]);
  EXPECT_EQ(m.radii[7], estimated[7]);
  m.radii.resize(10);
  complete_radii(m);
  ASSERT_EQ(m.radii.size(), m.size());
  EXPECT_EQ(m.radii[200], estimated[200]);
}

TEST(SurfelCloud, SurfelsOnOneSpotGetTheSmallestPositiveRadius) {
  SurfelCloud m;
  m.positions.assign(12, Vec3(0.0)); // every neighbour at distance 0
  m.positions.push_back(Vec3(1, 0, 0));
  m.normals.assign(13, Vec3(0, 0, 1));
  m.radii.assign(13, 0.0);
  m.radii[12] = 0.3;
  complete_radii(m);
  for (double r : m.radii) EXPECT_EQ(r, 0.3);
  m.colours.resize(2);
  EXPECT_THROW(m.validate(), levelset::Error);
}
